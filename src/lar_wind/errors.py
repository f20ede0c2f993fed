"""Errors of the wind library, each subclassing the builtin that fits.

Messages name the parameter and the offending value, e.g.
``"wind: reference_height must be > 0 m, got -5.0"``. ``lar_wind`` does not import
``lar_sim_node``; every error here is a :class:`lar_msgs.errors.UserError` (the wind is
what the user asked for), which the CLI reports in one line with exit status 2.
"""

from __future__ import annotations

from lar_msgs.errors import UserError

__all__ = [
    "UnknownSpectrumError",
    "WindError",
    "WindParameterError",
    "WindRecordError",
]


class WindError(UserError, ValueError):
    """Base class of every error ``lar_wind`` raises on purpose."""


class WindParameterError(WindError):
    """A wind parameter is out of range or not finite (height, speed, intensity, ...).

    Attributes
    ----------
    parameter : str or None
        The :class:`~lar_wind.spec.WindSpec` field at fault, or None for a setting that
        is not one (``dz``, ``duration``, query points, ...).
    reason : str
        The message without its ``"wind: <parameter> "`` prefix, e.g.
        ``"must be > 0 m, got -5.0"`` (the config loader puts it after the YAML key).
    """

    def __init__(self, message: str, *, parameter: str | None = None,
                 reason: str | None = None) -> None:
        super().__init__(message)
        self.parameter = parameter
        self.reason = message if reason is None else reason

    @classmethod
    def of(cls, parameter: str, reason: str) -> WindParameterError:
        """The error ``"wind: <parameter> <reason>"`` about one named parameter."""
        return cls(f"wind: {parameter} {reason}", parameter=parameter, reason=reason)


class UnknownSpectrumError(WindError):
    """A spectrum or component name is not one of the known von Kármán forms."""


class WindRecordError(WindError):
    """A measured wind record (CSV) is missing columns, too short or not finite."""
