"""Errors of the controller package, each subclassing the builtin that fits.

Messages name the object and both values involved, e.g.
``"pid: parameter 'kp' must be >= 0 [1/s], got -0.3"``. This package must not import
:mod:`lar_sim_node`, so these classes do not derive from its ``LarError``. A
:class:`ControllerConfigError` (bad parameter, unknown controller name, gain set for
another geometry) is a :class:`lar_msgs.errors.UserError`, which the CLI reports in one
line with exit status 2; a :class:`DesignError` is not (the design itself failed).
"""

from __future__ import annotations

from lar_msgs.errors import UserError

__all__ = [
    "ControllerConfigError",
    "ControllerError",
    "ControllerPluginError",
    "DesignError",
    "GainCompatibilityError",
    "UnknownControllerError",
]


class ControllerError(Exception):
    """Base class of every error this package raises on purpose."""


class ControllerConfigError(ControllerError, UserError, ValueError):
    """A controller parameter or context is invalid (wrong type, out of range, missing)."""


class UnknownControllerError(ControllerConfigError, KeyError):
    """``make_controller`` was asked for a name that is not registered."""

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0]) if self.args else ""


class ControllerPluginError(ControllerConfigError):
    """A controller registered through the ``lar.controllers`` entry-point group cannot be
    used: its module does not import, its target is not a controller class, or creating
    it failed. The message names the plugin (entry point and distribution)."""


class DesignError(ControllerError, ValueError):
    """Inconsistent matrices were given to a design function, or the design failed."""


class GainCompatibilityError(ControllerConfigError):
    """A gain set was designed for another geometry or control rate than the one in use."""
