"""QoS profiles of the wire contract, as plain data.

The profiles are frozen records so that the contract can be read, compared and tested
without ROS 2; :func:`lar_msgs.ros.qos.to_rclpy` builds the ``rclpy.qos.QoSProfile`` (the
``lar_msgs.ros`` subpackage is the only part of the contract that imports rclpy).

Profiles
--------
``lockstep``
    Reliable, volatile, keep-last 1000: every data topic of the rig. The lockstep plant
    waits on these messages, so none may be dropped (a loopback measurement lost the first
    ~100 messages with best-effort delivery while matching).
``clock``
    Reliable, volatile, keep-last 100: ``/clock``.
``diagnostics``
    Reliable, volatile, keep-last 100: ``/diagnostics``.
``latched``
    Reliable, transient-local, keep-last 100: the graph handshake (``/lar/graph/*``), so a
    late joiner still sees every node's "ready".
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum
from types import MappingProxyType

from lar_msgs.errors import UnknownQosProfileError

__all__ = ["PROFILES", "Durability", "History", "QosSpec", "Reliability", "profile"]


class Reliability(Enum):
    """Delivery guarantee (DDS RELIABILITY)."""

    RELIABLE = "reliable"
    BEST_EFFORT = "best_effort"


class Durability(Enum):
    """Whether late joiners receive past samples (DDS DURABILITY)."""

    VOLATILE = "volatile"
    TRANSIENT_LOCAL = "transient_local"


class History(Enum):
    """How many samples the middleware keeps (DDS HISTORY)."""

    KEEP_LAST = "keep_last"
    KEEP_ALL = "keep_all"


@dataclass(frozen=True)
class QosSpec:
    """A QoS profile as data.

    Attributes
    ----------
    name : str  Profile name used in the topic table.
    reliability : Reliability
    durability : Durability
    history : History
    depth : int  History depth [messages] (ignored for KEEP_ALL).
    """

    name: str
    reliability: Reliability
    durability: Durability
    history: History
    depth: int


PROFILES: MappingProxyType[str, QosSpec] = MappingProxyType({
    spec.name: spec
    for spec in (
        QosSpec("lockstep", Reliability.RELIABLE, Durability.VOLATILE, History.KEEP_LAST, 1000),
        QosSpec("clock", Reliability.RELIABLE, Durability.VOLATILE, History.KEEP_LAST, 100),
        QosSpec("diagnostics", Reliability.RELIABLE, Durability.VOLATILE, History.KEEP_LAST, 100),
        QosSpec("latched", Reliability.RELIABLE, Durability.TRANSIENT_LOCAL,
                History.KEEP_LAST, 100),
    )
})


def profile(name: str) -> QosSpec:
    """Return the profile called ``name``; raise
    ``UnknownQosProfileError`` (a ``KeyError``) naming the known ones."""
    try:
        return PROFILES[name]
    except KeyError:
        known = ", ".join(sorted(PROFILES))
        msg = f"unknown QoS profile {name!r}; known: {known}"
        raise UnknownQosProfileError(msg) from None
