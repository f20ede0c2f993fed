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


def _malformed() -> dict[str, list[bytes]]:
    """Malformed messages, per topic: three truth batches, a fix, a clock."""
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
    return {tp.TRUTH_BATCH: [serialize(m, "geometry_msgs/msg/PoseArray")
                             for m in (nan, odd, empty)],
            tp.GPS_PLATFORM: [serialize(neg, "geometry_msgs/msg/PointStamped")],
            tp.CLOCK: [serialize(clock, "rosgraph_msgs/msg/Clock")]}


def test_poll_drops_malformed_input_and_forwards_the_rest() -> None:
    """The node's path (a poll): the same malformed messages dropped and counted, the
    good batch of the same poll forwarded."""
    sink = _Sink()
    core = BridgeCore(sink, np.zeros((3, 3)), truth_period=0.01)  # type: ignore[arg-type]
    polled = _malformed()
    good, _ = _batch(10_000_000, "lar_world", 2)
    polled[tp.TRUTH_BATCH].insert(1, good)
    core.on_poll(polled, 0.0)
    assert core.dropped.counts() == {tp.TRUTH_BATCH: 3, tp.GPS_PLATFORM: 1, tp.CLOCK: 1}
    assert [x[0] for x in sink.logged] == [tp.TRUTH_PLATFORM, tp.TRUTH_AEROSTAT] * 2
    assert core.t_ns == 0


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


class _TimedSink(_Sink):
    def __init__(self) -> None:
        super().__init__()
        self.times: list[int] = []

    def broadcast_time(self, t_ns: int) -> None:
        self.times.append(t_ns)


def _clock(ns: int) -> bytes:
    msg = _T("rosgraph_msgs/msg/Clock")(clock=_T("builtin_interfaces/msg/Time")(
        sec=ns // 10**9, nanosec=ns % 10**9))
    return serialize(msg, "rosgraph_msgs/msg/Clock")


def _commands(v: float) -> bytes:
    msg = _T("std_msgs/msg/Float64MultiArray")(
        layout=_T("std_msgs/msg/MultiArrayLayout")(dim=[], data_offset=0),
        data=np.array([v, v, v]))
    return serialize(msg, "std_msgs/msg/Float64MultiArray")


def test_poll_thins_each_channel_keeps_the_newest_and_draws_one_scene() -> None:
    """Seven lockstep windows per poll (a 20x run polled at 30 Hz): once the first poll
    has spent the buckets (0.2 s of 100 Hz), a poll 40 ms later forwards 4 evenly spaced
    truth samples with the newest; the scene once, at the newest sample; the commands
    (a bucket not yet spent) at the clock they followed; sim time broadcast once."""
    sink = _TimedSink()
    core = BridgeCore(sink, np.zeros((3, 3)), truth_period=0.01,  # type: ignore[arg-type]
                      max_rate_hz=100.0)

    def poll(first: int) -> dict[str, list[bytes]]:
        windows = range(first, first + 7)
        return {tp.TRUTH_BATCH: [_batch(w * 100_000_000 + 10_000_000, "lar_world", 10)[0]
                                 for w in windows],
                tp.CLOCK: [_clock(w * 100_000_000) for w in windows],
                tp.COMMANDS: [_commands(float(w)) for w in windows]}

    core.on_poll(poll(0), 0.0)
    first = len(sink.logged)
    assert len([1 for t, _d, _n in sink.logged if t == tp.TRUTH_PLATFORM]) == 20
    polled = poll(7)
    core.on_poll(polled, 0.04)
    logged = sink.logged[first:]
    poses = [ns for t, _d, ns in logged if t == tp.TRUTH_PLATFORM]
    assert len(poses) == 4 and poses[-1] == 1_400_000_000  # of 70 samples, the newest kept
    steps = np.diff(poses)
    assert steps.min() >= 160_000_000 and steps.max() <= 180_000_000  # evenly: 17.5 apart
    assert [s[0] for s in sink.scenes] == [700_000_000, 1_400_000_000]
    cmds = [(d, ns) for t, d, ns in logged if t == tp.COMMANDS]
    # their bucket had 13 + 4 left: all seven, each at the clock it followed
    assert [ns for _d, ns in cmds] == [w * 100_000_000 for w in range(7, 14)]
    assert [d for d, _ns in cmds] == polled[tp.COMMANDS]
    assert sink.times == [600_000_000, 1_300_000_000]
    assert core.counts[tp.TRUTH_BATCH] == 14 and core.counts[tp.COMMANDS] == 14


def test_poll_forwards_a_real_time_trickle_whole() -> None:
    """At real time a 30 Hz poll takes a 10-sample truth batch every third poll and at
    most one 10 Hz message per channel: nothing is dropped (100 Hz of truth), and the
    scene keeps its 10 Hz of sim time."""
    sink = _TimedSink()
    core = BridgeCore(sink, np.zeros((3, 3)), truth_period=0.01,  # type: ignore[arg-type]
                      max_rate_hz=100.0)
    for k in range(30):  # one second of 30 Hz polls
        w, now = k // 3, k / 30.0
        core.on_poll({} if k % 3 else
                     {tp.TRUTH_BATCH: [_batch(w * 100_000_000 + 10_000_000, "lar_world",
                                              10)[0]],
                      tp.CLOCK: [_clock(w * 100_000_000)]}, now)
    assert len([1 for t, _d, _n in sink.logged if t == tp.TRUTH_PLATFORM]) == 100
    assert len([1 for t, _d, _n in sink.logged if t == tp.CLOCK]) == 10
    assert len(sink.scenes) == 10


def test_unthinned_poll_forwards_every_sample_and_the_10_hz_scene() -> None:
    """``max_rate_hz`` 0: seven windows in one poll give all 70 samples per channel and
    a scene at each of the seven 0.1 s boundaries."""
    sink = _TimedSink()
    core = BridgeCore(sink, np.zeros((3, 3)), truth_period=0.01,  # type: ignore[arg-type]
                      max_rate_hz=0.0)
    core.on_poll({tp.TRUTH_BATCH: [_batch(w * 100_000_000 + 10_000_000, "lar_world", 10)[0]
                                   for w in range(7)]}, 0.0)
    assert len([1 for t, _d, _n in sink.logged if t == tp.TRUTH_PLATFORM]) == 70
    assert [s[0] for s in sink.scenes] == [10_000_000] + [w * 100_000_000
                                                          for w in range(1, 7)] + [700_000_000]
