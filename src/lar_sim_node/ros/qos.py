"""QoS of the recorder's subscriptions and the player's publishers, and their bag form.

The table topics have their profiles in :mod:`lar_msgs.qos`; a recorder or player sees
arbitrary topics and matches what their publishers offered (or what the bag says they
offered).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

__all__ = ["DEPTH", "recording_qos", "replay_qos", "to_rosbags"]

DEPTH = 1000
"""History depth of recorder subscriptions and player publishers [messages]."""


def recording_qos(offered: Sequence[QoSProfile]) -> QoSProfile:
    """Subscription profile that matches every ``offered`` publisher profile.

    Reliable (best effort only if every publisher is best effort), volatile, keep-all
    with a 1000-deep reader cache (it must not drop the oldest).
    """
    best_effort = bool(offered) and all(
        q.reliability == ReliabilityPolicy.BEST_EFFORT for q in offered)
    return QoSProfile(
        history=HistoryPolicy.KEEP_ALL, depth=DEPTH,
        reliability=ReliabilityPolicy.BEST_EFFORT if best_effort
        else ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.VOLATILE)


def replay_qos(latched: bool) -> QoSProfile:
    """Publisher profile of a replayed topic: reliable, keep-last 1000, transient-local
    if ``latched`` (every recorded publisher offered it), else volatile."""
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=DEPTH, reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)


def to_rosbags(profile: QoSProfile) -> Any:
    """rclpy QoS profile → rosbags ``Qos`` (for the bag's ``offered_qos_profiles``)."""
    from rosbags.interfaces import (
        Qos,
        QosDurability,
        QosHistory,
        QosLiveliness,
        QosReliability,
        QosTime,
    )

    def t(d: Any) -> QosTime:
        ns = int(d.nanoseconds)
        if ns >= 2**63 - 1 or ns < 0:  # infinite
            return QosTime(0x7FFFFFFF, 0xFFFFFFFF)
        return QosTime(ns // 1_000_000_000, ns % 1_000_000_000)

    return Qos(
        QosHistory(int(profile.history)),
        int(profile.depth),
        QosReliability(int(profile.reliability)),
        QosDurability(int(profile.durability)),
        t(profile.deadline),
        t(profile.lifespan),
        QosLiveliness(int(profile.liveliness)),
        t(profile.liveliness_lease_duration),
        bool(profile.avoid_ros_namespace_conventions),
    )
