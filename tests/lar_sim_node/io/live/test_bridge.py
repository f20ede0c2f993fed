"""The bridge core's reading of truth poses straight from CDR bytes, the per-sample pose
channels it rebuilds from a truth batch, and the live view's bad input (a busy port) as
a one-line user error."""

from __future__ import annotations

import os
import socket
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from lar_msgs import topics as tp
from lar_sim_node.io.bag.storage import default_typestore, serialize
from lar_sim_node.io.live import ros2msg as rm
from lar_sim_node.io.live.bridge import (
    BRIDGE_TOPICS,
    BridgeCore,
    pose_from_cdr,
    poses_from_batch_cdr,
)
from lar_sim_node.io.live.server import LIVE_TOPICS

SRC = Path(__file__).resolve().parents[4] / "src"


@pytest.mark.parametrize("frame_id", ["lar_world", "", "abc", "a" * 8])
def test_pose_read_from_bytes_matches_the_typestore(frame_id: str) -> None:
    data = rm.pose_cdr(12.345, np.array([1.5, -2.0, 175.25]), np.array([0.1, 0.2, 0.3]),
                       frame_id=frame_id)
    t, p, q = pose_from_cdr(data)
    m = default_typestore().deserialize_cdr(data, "geometry_msgs/msg/PoseStamped")
    assert t == m.header.stamp.sec * 10**9 + m.header.stamp.nanosec == 12_345_000_000
    assert list(p) == [1.5, -2.0, 175.25]
    o = m.pose.orientation
    assert list(q) == [o.x, o.y, o.z, o.w]


def _T(name: str):
    return default_typestore().types[name]


def _pose(p, q):
    return _T("geometry_msgs/msg/Pose")(
        position=_T("geometry_msgs/msg/Point")(x=p[0], y=p[1], z=p[2]),
        orientation=_T("geometry_msgs/msg/Quaternion")(x=q[0], y=q[1], z=q[2], w=q[3]))


def _header(ns: int, frame: str):
    return _T("std_msgs/msg/Header")(stamp=_T("builtin_interfaces/msg/Time")(
        sec=ns // 10**9, nanosec=ns % 10**9), frame_id=frame)


def _batch(t0: int, frame: str, k: int) -> tuple[bytes, list]:
    rng = np.random.default_rng(7)
    pairs = []
    for _ in range(k):
        q = rng.normal(size=4)
        q = q / np.linalg.norm(q)
        pairs.append((rng.normal(size=3) * 100, [0.0, 0.0, 0.0, 1.0],
                      rng.normal(size=3) * 100, list(q)))
    pairs[-1] = (*pairs[-1][:3], [float("nan")] * 4)  # no aerostat body
    poses = [x for p, qp, a, qa in pairs for x in (_pose(p, qp), _pose(a, qa))]
    msg = _T("geometry_msgs/msg/PoseArray")(header=_header(t0, frame), poses=poses)
    return serialize(msg, "geometry_msgs/msg/PoseArray"), pairs


@pytest.mark.parametrize("frame_id", ["lar_world", "", "abc", "a" * 8])
def test_batch_gives_the_per_sample_pose_bytes(frame_id: str) -> None:
    t0, period = 1_999_999_990_000_000, 10_000_000  # crosses a whole second
    data, pairs = _batch(t0, frame_id, 10)
    got = poses_from_batch_cdr(data, period)
    assert len(got) == 10
    for i, ((t, bp, ba, a), (p, qp, ap, qa)) in enumerate(zip(got, pairs, strict=True)):
        assert t == t0 + i * period
        for b, pos, q in ((bp, p, qp), (ba, ap, qa)):
            want = serialize(_T("geometry_msgs/msg/PoseStamped")(
                header=_header(t, frame_id), pose=_pose(pos, q)),
                "geometry_msgs/msg/PoseStamped")
            assert b == want
        assert np.array_equal(a, [*ap, *qa], equal_nan=True)


class _Sink:
    """What the core hands to the server (a recording stand-in for the WebSocket)."""

    def __init__(self) -> None:
        self.logged: list[tuple[str, bytes, int]] = []
        self.scenes: list[tuple[int, np.ndarray, np.ndarray]] = []

    def log_cdr(self, topic: str, data: bytes, t_ns: int) -> None:
        self.logged.append((topic, data, t_ns))

    def log_scene(self, t_ns: int, platform: np.ndarray, **kw: object) -> None:
        self.scenes.append((t_ns, platform, kw["aerostat"]))  # type: ignore[arg-type]

    def broadcast_time(self, t_ns: int) -> None:
        pass


def test_core_emits_truth_channels_and_10_hz_scene_from_batches() -> None:
    sink = _Sink()
    core = BridgeCore(sink, np.zeros((3, 3)), truth_period=0.01)  # type: ignore[arg-type]
    for w in range(3):  # three 0.1 s windows of 10 samples
        data, _ = _batch(w * 100_000_000 + 10_000_000, "lar_world", 10)
        core.on_message(tp.TRUTH_BATCH, data)
    topics = [x[0] for x in sink.logged]
    assert topics == [tp.TRUTH_PLATFORM, tp.TRUTH_AEROSTAT] * 30
    assert [x[2] for x in sink.logged[::2]] == [10_000_000 * (i + 1) for i in range(30)]
    assert [s[0] for s in sink.scenes] == [10_000_000, 100_000_000, 200_000_000, 300_000_000]
    t, p, _q = pose_from_cdr(sink.logged[-2][1])
    assert t == 300_000_000 and list(sink.scenes[-1][1]) == list(p)
    assert tp.TRUTH_BATCH in BRIDGE_TOPICS and tp.TRUTH_PLATFORM not in BRIDGE_TOPICS
    assert tp.TRUTH_PLATFORM in LIVE_TOPICS and tp.TRUTH_PLATFORM_TWIST not in LIVE_TOPICS


def test_core_drops_malformed_input_and_goes_on() -> None:
    sink = _Sink()
    core = BridgeCore(sink, np.zeros((3, 3)), truth_period=0.01)  # type: ignore[arg-type]
    good, _ = _batch(10_000_000, "lar_world", 2)
    nan = _T("geometry_msgs/msg/PoseArray")(header=_header(0, "lar_world"), poses=[
        _pose([float("nan"), 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]), _pose([0.0] * 3, [0.0] * 4)])
    odd = _T("geometry_msgs/msg/PoseArray")(header=_header(0, "lar_world"),
                                            poses=[_pose([0.0] * 3, [0.0, 0.0, 0.0, 1.0])])
    empty = _T("geometry_msgs/msg/PoseArray")(header=_header(0, "lar_world"), poses=[])
    neg = _T("geometry_msgs/msg/PointStamped")(
        header=_T("std_msgs/msg/Header")(stamp=_T("builtin_interfaces/msg/Time")(
            sec=-3, nanosec=0), frame_id="lar_world"),
        point=_T("geometry_msgs/msg/Point")(x=0.0, y=0.0, z=0.0))
    clock = _T("rosgraph_msgs/msg/Clock")(clock=_T("builtin_interfaces/msg/Time")(
        sec=-1, nanosec=0))
    for msg, why in ((nan, "not finite"), (odd, "pairs"), (empty, "")):
        assert not core.on_message(tp.TRUTH_BATCH, serialize(msg, "geometry_msgs/msg/PoseArray"))
        assert why in core.dropped.line(tp.TRUTH_BATCH)
    assert not core.on_message(tp.GPS_PLATFORM, serialize(neg, "geometry_msgs/msg/PointStamped"))
    assert not core.on_message(tp.CLOCK, serialize(clock, "rosgraph_msgs/msg/Clock"))
    assert sink.logged == [] and core.t_ns == 0
    assert core.dropped.counts() == {tp.TRUTH_BATCH: 3, tp.GPS_PLATFORM: 1, tp.CLOCK: 1}
    assert core.on_message(tp.TRUTH_BATCH, good)  # and the good ones still go through
    assert [x[0] for x in sink.logged] == [tp.TRUTH_PLATFORM, tp.TRUTH_AEROSTAT] * 2


def test_busy_port_is_a_user_error() -> None:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        port = s.getsockname()[1]
        r = subprocess.run([sys.executable, "-m", "lar_sim_node.cli", "simulate", "calm",
                            "--duration", "1", "--foxglove", "--foxglove-port", str(port)],
                           capture_output=True, text=True, timeout=120,
                           env=dict(os.environ, PYTHONPATH=str(SRC)))
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and f"cannot listen on 127.0.0.1:{port}" in lines[0]
