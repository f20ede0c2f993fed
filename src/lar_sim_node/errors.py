"""Errors of the plant simulator, each subclassing the builtin that fits.

Messages name the object and the values involved, e.g.
``"tether 2: unstretched length must be > 0 m, got -3.0"``. The CLI turns every
:class:`LarError` into one line on stderr and a non-zero exit status: 2 for user errors
(:class:`lar_msgs.errors.UserError`: :class:`LarConfigError`, a scenario whose platform
target is outside the workspace or would need a slack tether, and the user errors of
``lar_controller``, ``lar_wind`` and ``lar_msgs``), 1 for the others.
"""

from __future__ import annotations

from lar_msgs.errors import UserError

__all__ = [
    "LarConfigError",
    "LarError",
    "NumericalInstabilityError",
    "SlackTetherError",
    "StaticSolveError",
    "UnreachableGeometryError",
]


class LarError(Exception):
    """Base class of every error this project raises on purpose."""


class LarConfigError(LarError, UserError, ValueError):
    """A scenario or part file is invalid: unknown key, wrong type, missing field, bad range."""


class StaticSolveError(LarError, RuntimeError):
    """The static equilibrium solver did not converge."""


class UnreachableGeometryError(StaticSolveError, UserError):
    """The commanded platform position cannot be held by the tethers (outside the workspace).

    A user error (exit status 2): the scenario's geometry asks for it."""


class SlackTetherError(StaticSolveError, UserError):
    """Holding the commanded position would need a slack (zero or compressive) tether.

    A user error (exit status 2): the scenario's geometry, wind or leash force asks for it."""


class NumericalInstabilityError(LarError, FloatingPointError):
    """The integrator produced a non-finite state; the message carries a node dump."""
