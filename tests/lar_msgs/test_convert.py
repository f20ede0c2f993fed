"""Round trip of every row of the topic table through its converter (after rosbags'
``test_roundtrip.py``), plus the contract's invariants."""

from __future__ import annotations

import subprocess
import sys
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

from lar_msgs import convert as cv
from lar_msgs.qos import PROFILES, Durability, Reliability, profile
from lar_msgs.ros.qos import to_rclpy
from lar_msgs.topics import TOPICS, WORLD_FRAME, topic

RNG = np.random.default_rng(12345)
T = 12.345678901  # [s], not a multiple of the 1 ns quantum in float: checks rounding


def _v3() -> np.ndarray:
    return RNG.normal(size=3) * 100.0


# topic -> (encode() -> msg, decode(msg) -> value, expected value)
def _case(name: str) -> tuple[Callable[[], Any], Callable[[Any], Any], Any]:
    p, e, v = _v3(), np.array([0.1, -0.2, 0.3]), _v3()
    tens, leash = RNG.uniform(500, 3000, 3), 2178.2
    u, ud = RNG.normal(size=(50, 3)), RNG.normal(size=(50, 3))
    cases: dict[str, tuple[Callable[[], Any], Callable[[Any], Any], Any]] = {
        "/clock": (lambda: cv.clock_to_msg(T), cv.clock_from_msg, T),
        "/lar/truth/platform": (lambda: cv.pose_to_msg(T, p), lambda m: cv.pose_from_msg(m)[:2],
                                (T, p)),
        "/lar/truth/aerostat": (lambda: cv.pose_to_msg(T, p, e), cv.pose_from_msg, (T, p, e)),
        "/lar/truth/platform_twist": (lambda: cv.twist_to_msg(T, v), cv.twist_from_msg,
                                      (T, v, np.zeros(3))),
        "/lar/truth/aerostat_twist": (lambda: cv.twist_to_msg(T, v, e), cv.twist_from_msg,
                                      (T, v, e)),
        "/lar/truth/batch": (
            lambda: cv.truth_batch_to_msg(T, np.stack([p, v]), np.stack([v, p]),
                                          np.stack([e, -e])),
            lambda m: cv.truth_batch_from_msg(m, 10_000_000),
            ([cv.time_to_ns(T), cv.time_to_ns(T) + 10_000_000], np.stack([p, v]),
             np.stack([v, p]))),
        "/lar/gps/platform": (lambda: cv.point_to_msg(T, p), cv.point_from_msg, (T, p)),
        "/lar/gps/aerostat": (lambda: cv.point_to_msg(T, p), cv.point_from_msg, (T, p)),
        "/lar/load_cells": (lambda: cv.load_cells_to_msg(T, tens, leash), cv.load_cells_from_msg,
                            (T, tens, leash)),
        "/lar/leash_force": (lambda: cv.vector3_to_msg(T, v), cv.vector3_from_msg, (T, v)),
        "/lar/wind/platform": (lambda: cv.vector3_to_msg(T, v), cv.vector3_from_msg, (T, v)),
        "/lar/winch/commands": (lambda: cv.commands_to_msg(tens / 1e4), cv.commands_from_msg,
                                tens / 1e4),
        "/lar/winch/state": (lambda: cv.winch_state_to_msg(T, u, ud),
                             lambda m: (lambda b: (b.t0, b.payout, b.payout_rate))(
                                 cv.winch_state_from_msg(m)), (T, u, ud)),
        "/lar/winch/joint_states": (lambda: cv.winch_state_to_msg(T, u[0], ud[0]),
                                    lambda m: (lambda b: (b.t0, b.payout, b.payout_rate))(
                                        cv.winch_state_from_msg(m)), (T, u[:1], ud[:1])),
        "/diagnostics": (
            lambda: cv.diagnostics_to_msg(T, [cv.DiagStatus(cv.DiagLevel.WARN, "winch: watchdog",
                                                            "tripped", "winch_2",
                                                            (("since_s", "0.5"),))]),
            cv.diagnostics_from_msg,
            (T, [cv.DiagStatus(cv.DiagLevel.WARN, "winch: watchdog", "tripped", "winch_2",
                               (("since_s", "0.5"),))])),
        "/lar/graph/ready": (lambda: cv.string_to_msg("plant"), cv.string_from_msg, "plant"),
        "/lar/graph/start": (lambda: cv.string_to_msg("run-1"), cv.string_from_msg, "run-1"),
    }
    return cases[name]


def _assert_same(got: Any, want: Any) -> None:
    if isinstance(want, tuple | list):
        assert len(got) == len(want)
        for g, w in zip(got, want, strict=True):
            _assert_same(g, w)
    elif isinstance(want, float):
        assert got == pytest.approx(want, abs=1e-9, rel=0)
    elif isinstance(want, np.ndarray):
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)
    else:
        assert got == want


@pytest.mark.parametrize("row", TOPICS, ids=[t.name for t in TOPICS])
def test_roundtrip_every_row(row: Any) -> None:
    encode, decode, expected = _case(row.name)
    msg = encode()
    assert f"{type(msg).__module__.split('.')[0]}/msg/{type(msg).__name__}" == row.msg_type
    assert isinstance(msg, cv.msg_class(row.msg_type))
    if hasattr(msg, "header"):
        assert msg.header.frame_id == row.frame_id
    _assert_same(decode(msg), expected)


def test_table_invariants() -> None:
    names = [t.name for t in TOPICS]
    assert len(names) == len(set(names))
    assert all(t.qos in PROFILES for t in TOPICS)
    assert topic("/lar/gps/platform").frame_id == WORLD_FRAME == "lar_world"
    assert all(t.qos == "lockstep" for t in TOPICS if t.name.startswith("/lar/")
               and "graph" not in t.name)


def test_unknown_topic_and_profile() -> None:
    with pytest.raises(KeyError, match="unknown topic '/lar/gps/platfrom'"):
        topic("/lar/gps/platfrom")
    with pytest.raises(KeyError, match="unknown QoS profile 'fast'"):
        profile("fast")


def test_stamp_is_exact_nanoseconds() -> None:
    for t in (0.0, 0.001, 0.1, 59.999, 1234.567891234):
        ns = cv.time_to_ns(t)
        msg = cv.time_to_msg(t)
        assert msg.sec * 1_000_000_000 + msg.nanosec == ns
        assert abs(cv.time_from_msg(msg) - t) <= 1e-9 * max(1.0, t)


def test_quaternion_roundtrip_and_identity() -> None:
    np.testing.assert_allclose(cv.euler_to_quaternion(np.zeros(3)), [0, 0, 0, 1])
    e = np.array([0.3, -0.4, 2.5])
    np.testing.assert_allclose(cv.quaternion_to_euler(cv.euler_to_quaternion(e)), e, atol=1e-12)


def test_bad_shapes_are_named() -> None:
    with pytest.raises(ValueError, match=r"point: expected shape \(3,\), got \(2,\)"):
        cv.point_to_msg(0.0, np.zeros(2))
    with pytest.raises(ValueError, match=r"winch state: payout .* and rate .* differ"):
        cv.winch_state_to_msg(0.0, np.zeros((2, 3)), np.zeros((3, 3)))
    bad = cv.load_cells_to_msg(0.0, np.ones(3), 1.0)
    bad.name = bad.name[:-1]
    with pytest.raises(ValueError, match="load cells: expected names"):
        cv.load_cells_from_msg(bad)


def test_qos_to_rclpy() -> None:
    from rclpy.qos import DurabilityPolicy, ReliabilityPolicy

    q = to_rclpy("latched")
    assert q.durability == DurabilityPolicy.TRANSIENT_LOCAL
    assert q.reliability == ReliabilityPolicy.RELIABLE
    assert profile("lockstep").reliability is Reliability.RELIABLE
    assert profile("lockstep").durability is Durability.VOLATILE


def test_lar_msgs_does_not_import_rclpy() -> None:
    code = "import sys, lar_msgs, lar_msgs.convert; print('rclpy' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_truth_batch_carries_the_attitude_and_refuses_bad_shapes() -> None:
    P, A = RNG.normal(size=(3, 3)), RNG.normal(size=(3, 3))
    E = np.array([[0.1, -0.2, 0.3], [0.0, 0.0, 0.0], [-0.4, 0.2, 1.5]])
    msg = cv.truth_batch_to_msg(T, P, A, E)
    assert len(msg.poses) == 6
    for i in range(3):
        po, ao = msg.poses[2 * i].orientation, msg.poses[2 * i + 1].orientation
        assert (po.x, po.y, po.z, po.w) == (0.0, 0.0, 0.0, 1.0)  # platform: a point mass
        np.testing.assert_allclose(cv.quaternion_to_euler(np.array([ao.x, ao.y, ao.z, ao.w])),
                                   E[i], atol=1e-12)
    with pytest.raises(ValueError, match="must all be"):
        cv.truth_batch_to_msg(T, P, A[:2], E)
    msg.poses = msg.poses[:5]
    with pytest.raises(ValueError, match="pairs"):
        cv.truth_batch_from_msg(msg, 10_000_000)
