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

__all__ = ["UnknownQosProfileError", "UnknownTopicError", "UserError"]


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
