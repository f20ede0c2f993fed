"""Factory of the swappable controllers, by name.

Entries are ``"module:Class"`` strings imported on first use, so that the registry can be
read without importing every controller (and SciPy/python-control) up front.

Examples
--------
>>> from lar_controller.registry import available_controllers, make_controller
>>> "none" in available_controllers()
True
>>> make_controller("none").name
'none'
"""

from __future__ import annotations

import importlib
from typing import cast

from lar_controller.errors import UnknownControllerError
from lar_controller.interface import Controller

__all__ = ["available_controllers", "make_controller"]

_REGISTRY: dict[str, str] = {
    "none": "lar_controller.laws.null:NullController",
    "pid": "lar_controller.laws.pid:PidController",
    "lqg": "lar_controller.laws.lqg:LqgController",
    "ff_lqg": "lar_controller.laws.feedforward:FfLqgController",
    "ff_pid": "lar_controller.laws.feedforward:FfPidController",
}


def available_controllers() -> tuple[str, ...]:
    """Names accepted by :func:`make_controller`, sorted."""
    return tuple(sorted(_REGISTRY))


def make_controller(name: str) -> Controller:
    """Return a new, unconfigured controller called ``name``.

    Parameters
    ----------
    name : str
        One of :func:`available_controllers` (``"none"``, ``"pid"``, ``"lqg"``,
        ``"ff_pid"``, ``"ff_lqg"``).

    Raises
    ------
    UnknownControllerError
        If ``name`` is not registered (a ``ValueError`` and a ``KeyError``).
    """
    try:
        target = _REGISTRY[name]
    except KeyError:
        msg = f"unknown controller {name!r}; available: {', '.join(available_controllers())}"
        raise UnknownControllerError(msg) from None
    module_name, class_name = target.split(":")
    cls = getattr(importlib.import_module(module_name), class_name)
    return cast(Controller, cls())
