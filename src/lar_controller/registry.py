"""The swappable controllers: one record per controller, and a factory by name.

Each :class:`ControllerInfo` holds what the rest of the code needs to know about a
controller (where its class lives, which gain design it needs), so that adding a
controller is its module under :mod:`lar_controller.laws` plus one line of
:data:`CONTROLLERS`. Classes are ``"module:Class"`` strings imported on first use, so
the registry can be read without importing every controller (and SciPy/python-control)
up front.

Plugins (the pluginlib way, without editing this file): an installed distribution that
declares an entry point in the group :data:`ENTRY_POINT_GROUP` (``lar.controllers``),
``NAME = "package.module:Class"``, adds controller ``NAME``; it is then accepted by
``lar simulate``, ``lar run``, the studies and the controller node alike. Entry points
are read once per process, their modules imported only when the controller is made, so
a plugin that fails to import breaks nothing but itself: asking for it raises
:class:`~lar_controller.errors.ControllerPluginError` naming the plugin. A plugin cannot
take a built-in name (nor ``external``, the word of ``lar run`` for a node of your own):
it is skipped with a warning.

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
import logging
from collections.abc import Mapping
from dataclasses import dataclass
from functools import cache
from types import MappingProxyType
from typing import TYPE_CHECKING, cast

from lar_controller.errors import ControllerPluginError, UnknownControllerError
from lar_msgs.errors import shown

if TYPE_CHECKING:  # NumPy: not needed to list or check controller names (lar --help)
    from lar_controller.interface import Controller

__all__ = ["CONTROLLERS", "ENTRY_POINT_GROUP", "RESERVED_NAMES", "ControllerInfo",
           "all_controllers", "available_controllers", "controller_info", "make_controller",
           "plugin_controllers"]

ENTRY_POINT_GROUP = "lar.controllers"
"""Entry-point group of controller plugins (``NAME = "module:Class"``)."""

RESERVED_NAMES = ("external",)
"""Names no controller may take (``lar run --controller external``: a node of your own)."""

_METHODS = ("configure", "activate", "update", "deactivate")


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
    plugin : str | None
        For a plugin: ``"<distribution> <version>"`` that declares its entry point; None
        for a built-in.
    """

    name: str
    target: str
    design: str | None = None
    extends: str | None = None
    plugin: str | None = None

    @property
    def needs_gains(self) -> bool:
        """True for a model-based controller (it runs from a designed gain set)."""
        return self.design is not None

    @property
    def origin(self) -> str:
        """``"built-in"`` or ``"plugin <distribution> <version>"``."""
        return "built-in" if self.plugin is None else f"plugin {self.plugin}"

    def load(self) -> type:
        """Import and return the controller class.

        Raises
        ------
        ControllerPluginError
            For a plugin whose module does not import or whose target is not a class
            with ``configure``, ``activate``, ``update`` and ``deactivate``.
        """
        if self.plugin is None:
            module_name, class_name = self.target.split(":")
            return cast(type, getattr(importlib.import_module(module_name), class_name))
        try:
            module_name, _, attr = self.target.partition(":")
            obj: object = importlib.import_module(module_name.strip())
            for part in attr.strip().split(".") if attr.strip() else ():
                obj = getattr(obj, part)
        except Exception as exc:  # any failure of the plugin's own code is the plugin's
            raise self._plugin_error(f"failed to load: {type(exc).__name__}: "
                                     f"{' '.join(str(exc).split())}") from None
        missing = [m for m in _METHODS if not callable(getattr(obj, m, None))]
        if not isinstance(obj, type) or missing:
            raise self._plugin_error(f"is not a controller class (a class with "
                                     f"{', '.join(_METHODS)}; missing: "
                                     f"{', '.join(missing) or 'a class'})")
        return obj

    def _plugin_error(self, what: str) -> ControllerPluginError:
        return ControllerPluginError(
            f"controller plugin {shown(self.name)} ({ENTRY_POINT_GROUP} entry point "
            f"'{self.name} = {self.target}' of {self.plugin}) {what}")


CONTROLLERS: Mapping[str, ControllerInfo] = MappingProxyType({c.name: c for c in (
    ControllerInfo("none", "lar_controller.laws.null:NullController"),
    ControllerInfo("pid", "lar_controller.laws.pid:PidController"),
    ControllerInfo("lqg", "lar_controller.laws.lqg:LqgController", design="lqg"),
    ControllerInfo("ff_lqg", "lar_controller.laws.feedforward:FfLqgController",
                   design="ff_lqg"),
    ControllerInfo("ff_pid", "lar_controller.laws.feedforward:FfPidController",
                   design="ff_pid", extends="pid"),
)})
"""Every built-in controller by name."""


@cache
def plugin_controllers() -> Mapping[str, ControllerInfo]:
    """Controllers of the installed ``lar.controllers`` entry points, by name (read once
    per process; nothing is imported). A name taken by a built-in or reserved is skipped
    with a warning."""
    from importlib.metadata import entry_points

    out: dict[str, ControllerInfo] = {}
    for ep in sorted(entry_points(group=ENTRY_POINT_GROUP), key=lambda e: e.name):
        dist = getattr(ep, "dist", None)
        origin = f"{dist.name} {dist.version}" if dist is not None else "an unknown distribution"
        if ep.name in CONTROLLERS or ep.name in RESERVED_NAMES or ep.name in out:
            logging.getLogger(__name__).warning(
                "controller plugin %r (%s entry point of %s) skipped: the name is taken",
                ep.name, ENTRY_POINT_GROUP, origin)
            continue
        out[ep.name] = ControllerInfo(ep.name, ep.value, plugin=origin)
    return MappingProxyType(out)


def all_controllers() -> Mapping[str, ControllerInfo]:
    """Built-in and plugin controllers by name (built-ins first)."""
    return MappingProxyType({**CONTROLLERS, **plugin_controllers()})


def available_controllers() -> tuple[str, ...]:
    """Names accepted by :func:`make_controller` (built-ins and plugins), sorted."""
    return tuple(sorted(all_controllers()))


def controller_info(name: str) -> ControllerInfo:
    """The record of controller ``name``.

    Raises
    ------
    UnknownControllerError
        If ``name`` is not registered (a ``ValueError`` and a ``KeyError``); the message
        lists the registered names.
    """
    try:
        return all_controllers()[name]
    except KeyError:
        msg = f"unknown controller {shown(name)}; available: {', '.join(available_controllers())}"
        raise UnknownControllerError(msg) from None


def make_controller(name: str) -> Controller:
    """Return a new, unconfigured controller called ``name``.

    Parameters
    ----------
    name : str
        One of :func:`available_controllers` (``"none"``, ``"pid"``, ``"lqg"``,
        ``"ff_pid"``, ``"ff_lqg"`` and the plugins').

    Raises
    ------
    UnknownControllerError
        If ``name`` is not registered (a ``ValueError`` and a ``KeyError``).
    ControllerPluginError
        A plugin that cannot be loaded or created (the message names it).
    """
    info = controller_info(name)
    cls = info.load()
    if info.plugin is None:
        return cast("Controller", cls())
    try:
        return cast("Controller", cls())
    except Exception as exc:
        raise info._plugin_error(f"could not be created: {type(exc).__name__}: "
                                 f"{' '.join(str(exc).split())}") from None
