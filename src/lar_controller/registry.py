"""The swappable controllers: one record per controller, and a factory by name.

Each :class:`ControllerInfo` holds what the rest of the code needs to know about a
controller (where its class lives, which gain design it needs), so that adding a
controller is its module under :mod:`lar_controller.laws` plus one line of
:data:`CONTROLLERS`. Classes are ``"module:Class"`` strings imported on first use, so
the registry can be read without importing every controller (and SciPy/python-control)
up front.

Examples
--------
>>> from lar_controller.registry import available_controllers, controller_info
>>> "none" in available_controllers()
True
>>> controller_info("ff_lqg").design, controller_info("pid").needs_gains
('ff_lqg', False)
"""

from __future__ import annotations

import importlib
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import TYPE_CHECKING, cast

from lar_controller.errors import UnknownControllerError

if TYPE_CHECKING:  # NumPy: not needed to list or check controller names (lar --help)
    from lar_controller.interface import Controller

__all__ = ["CONTROLLERS", "ControllerInfo", "available_controllers", "controller_info",
           "make_controller"]


@dataclass(frozen=True)
class ControllerInfo:
    """What the simulator needs to know about one controller.

    Attributes
    ----------
    name : str
        Registry name (``controller.name`` in a scenario, ``--controller``).
    target : str
        ``"module:Class"`` of its implementation.
    design : str | None
        Design kind of its gain set (``lar design --controller KIND``), None when it
        needs no gain set.
    extends : str | None
        Controller whose scenario parameters it takes over when the scenario names that
        one (FF+PID adds the feedforward to the field PID, section 6.4.2).
    """

    name: str
    target: str
    design: str | None = None
    extends: str | None = None

    @property
    def needs_gains(self) -> bool:
        """True for a model-based controller (it runs from a designed gain set)."""
        return self.design is not None

    def load(self) -> type:
        """Import and return the controller class."""
        module_name, class_name = self.target.split(":")
        return cast(type, getattr(importlib.import_module(module_name), class_name))


CONTROLLERS: Mapping[str, ControllerInfo] = MappingProxyType({c.name: c for c in (
    ControllerInfo("none", "lar_controller.laws.null:NullController"),
    ControllerInfo("pid", "lar_controller.laws.pid:PidController"),
    ControllerInfo("lqg", "lar_controller.laws.lqg:LqgController", design="lqg"),
    ControllerInfo("ff_lqg", "lar_controller.laws.feedforward:FfLqgController",
                   design="ff_lqg"),
    ControllerInfo("ff_pid", "lar_controller.laws.feedforward:FfPidController",
                   design="ff_pid", extends="pid"),
)})
"""Every registered controller by name."""


def available_controllers() -> tuple[str, ...]:
    """Names accepted by :func:`make_controller`, sorted."""
    return tuple(sorted(CONTROLLERS))


def controller_info(name: str) -> ControllerInfo:
    """The record of controller ``name``.

    Raises
    ------
    UnknownControllerError
        If ``name`` is not registered (a ``ValueError`` and a ``KeyError``); the message
        lists the registered names.
    """
    try:
        return CONTROLLERS[name]
    except KeyError:
        msg = f"unknown controller {name!r}; available: {', '.join(available_controllers())}"
        raise UnknownControllerError(msg) from None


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
    return cast("Controller", controller_info(name).load()())
