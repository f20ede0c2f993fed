"""The one root of user errors, shared by every package, and the errors of ``lar_msgs``.

:class:`UserError` marks an error caused by what the user gave: a scenario or part file,
a ``--set`` override, a command-line value, a controller or topic name, an input record.
Front ends report it as one line and exit status 2 (``lar``: :mod:`lar_sim_node.cli`).
It lives here because ``lar_msgs`` is the one package that ``lar_wind``,
``lar_controller`` and ``lar_sim_node`` may all import; each package's own error classes
subclass it together with the builtin that fits (``LarConfigError(LarError, UserError,
ValueError)``, ``ControllerConfigError``, ``WindError``).
"""

from __future__ import annotations

import reprlib

__all__ = ["SHOWN_CHARS", "UnknownQosProfileError", "UnknownTopicError", "UserError", "shown"]

#: Longest echo of a user's value in an error message [characters], ellipsis included
SHOWN_CHARS = 80

_REPR = reprlib.Repr()
_REPR.maxlevel, _REPR.maxlist, _REPR.maxtuple, _REPR.maxdict = 3, 8, 8, 6
_REPR.maxstring, _REPR.maxother = SHOWN_CHARS + 2, SHOWN_CHARS


def shown(value: object, limit: int = SHOWN_CHARS) -> str:
    """``repr(value)`` for an error message, cut to ``limit`` characters with ``...``.

    Bounded in work as in length: a string is cut before it is quoted and a container
    is walked only 3 levels deep and 8 items wide (:mod:`reprlib`), so a 2 GB value or
    a YAML alias bomb costs nothing to report. Control characters come out escaped, so
    the message stays on one line.
    """
    try:
        if isinstance(value, str | bytes):
            text = repr(value[: limit + 1])
        else:
            text = _REPR.repr(value)
    except Exception:  # a repr that fails (an int past Python's 4300 digits, a broken object)
        text = f"<{type(value).__name__}>"
    return text if len(text) <= limit else text[: limit - 3] + "..."


class UserError(Exception):
    """Base (mixin) of every error caused by the user's input; reported in one line."""


class UnknownTopicError(UserError, KeyError):
    """A topic name is not a row of :data:`lar_msgs.topics.TOPICS`."""

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0]) if self.args else ""


class UnknownQosProfileError(UserError, KeyError):
    """A QoS profile name is not one of :data:`lar_msgs.qos.PROFILES`."""

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0]) if self.args else ""
