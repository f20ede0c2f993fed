"""The rig's ``/tf`` and markers the recorder core derives from the truth: frames,
positions equal to the truth, one marker per tether, leash, winch, platform, aerostat, at
10 Hz; the same from the batch as from the per-sample poses; written into a real bag."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from lar_msgs import topics as tp
from lar_sim_node.io.bag import BagWriter, read_messages
from lar_sim_node.io.bag.storage import default_typestore, serialize
from lar_sim_node.io.recorder import StampPolicy, TopicFilter
from lar_sim_node.io.recording import Recording
from lar_sim_node.io.scene import euler_to_quaternion
from lar_sim_node.io.scene_msgs import MARKER_TYPE, MARKERS_TOPIC, TF_TOPIC, TF_TYPE, SceneDeriver

TS = default_typestore()
W = np.array([[100.0, 0.0, 0.0], [-50.0, 86.6, 0.0], [-50.0, -86.6, 0.0]])
EULER = np.array([0.05, -0.1, 0.7])


def _T(name: str):
    return TS.types[name]


def _header(ns: int):
    return _T("std_msgs/msg/Header")(stamp=_T("builtin_interfaces/msg/Time")(
        sec=ns // 10**9, nanosec=ns % 10**9), frame_id="lar_world")


def _pose(p, q):
    return _T("geometry_msgs/msg/Pose")(
        position=_T("geometry_msgs/msg/Point")(x=p[0], y=p[1], z=p[2]),
        orientation=_T("geometry_msgs/msg/Quaternion")(x=q[0], y=q[1], z=q[2], w=q[3]))


def _truth(k: int, t0: int) -> tuple[list[int], np.ndarray, np.ndarray]:
    stamps = [t0 + i * 10_000_000 for i in range(k)]
    P = np.array([[0.1 * i, -0.2 * i, 175.0 + 0.01 * i] for i in range(k)])
    A = P + np.array([3.0, 1.0, 40.0])
    return stamps, P, A


def _batch(t0: int, P: np.ndarray, A: np.ndarray) -> bytes:
    q = euler_to_quaternion(EULER)
    poses = [x for p, a in zip(P, A, strict=True)
             for x in (_pose(p, (0.0, 0.0, 0.0, 1.0)), _pose(a, q))]
    msg = _T("geometry_msgs/msg/PoseArray")(header=_header(t0), poses=poses)
    return serialize(msg, "geometry_msgs/msg/PoseArray")


def _stamped(t: int, p, q) -> bytes:
    return serialize(_T("geometry_msgs/msg/PoseStamped")(header=_header(t), pose=_pose(p, q)),
                     "geometry_msgs/msg/PoseStamped")


def test_tf_and_markers_of_a_batch_carry_the_truth() -> None:
    d = SceneDeriver(W)
    out = []
    for w in range(2):  # two 0.1 s windows of 10 samples
        stamps, P, A = _truth(10, w * 100_000_000 + 10_000_000)
        out += d.on_message(tp.TRUTH_BATCH, _batch(stamps[0], P, A))
    tf = [o for o in out if o[0] == TF_TOPIC]
    mk = [o for o in out if o[0] == MARKERS_TOPIC]
    assert len(tf) == 20 and [o[2] for o in tf] == [10_000_000 * (i + 1) for i in range(20)]
    assert [o[2] for o in mk] == [10_000_000, 100_000_000, 200_000_000]  # 10 Hz
    assert d.on_message(tp.LOAD_CELLS, b"\0\1\0\0") == []
    _topic, _ty, t, data = tf[-1]
    m = TS.deserialize_cdr(data, TF_TYPE)
    frames = [(x.header.frame_id, x.child_frame_id) for x in m.transforms]
    assert frames == [("map", "lar_world"), ("lar_world", "lar_platform"),
                      ("lar_world", "lar_aerostat")]
    assert all(x.header.stamp.sec * 10**9 + x.header.stamp.nanosec == t for x in m.transforms)
    _, P, A = _truth(10, 110_000_000)
    tr = [x.transform.translation for x in m.transforms]
    assert [tr[1].x, tr[1].y, tr[1].z] == list(P[-1])
    assert [tr[2].x, tr[2].y, tr[2].z] == list(A[-1])
    r = m.transforms[2].transform.rotation
    assert [r.x, r.y, r.z, r.w] == pytest.approx(list(euler_to_quaternion(EULER)), abs=1e-12)
    arr = TS.deserialize_cdr(mk[-1][3], MARKER_TYPE)
    M = _T("visualization_msgs/msg/Marker")
    by_ns = {x.ns: x for x in arr.markers}
    assert len(arr.markers) == 3 + 1 + 3 + 2  # tethers, leash, winches, platform, aerostat
    for i in range(3):
        line = by_ns[f"tether_{i + 1}"]
        assert line.type == M.LINE_STRIP and line.header.frame_id == "lar_world"
        pts = [[p.x, p.y, p.z] for p in line.points]
        assert pts == [list(W[i]), list(P[-1])]  # winch → platform of the marker's sample
        assert by_ns[f"winch_{i + 1}"].type == M.CUBE
    leash = [[p.x, p.y, p.z] for p in by_ns["leash"].points]
    assert leash == [list(P[-1]), list(A[-1])]
    ae = by_ns["aerostat"].pose.position
    assert by_ns["aerostat"].type == M.SPHERE and [ae.x, ae.y, ae.z] == list(A[-1])


def test_per_sample_poses_give_the_same_as_the_batch() -> None:
    stamps, P, A = _truth(10, 10_000_000)
    from_batch = SceneDeriver(W).on_message(tp.TRUTH_BATCH, _batch(stamps[0], P, A))
    d = SceneDeriver(W, from_batch=False)
    q = euler_to_quaternion(EULER)
    got = []
    for t, p, a in zip(stamps[::-1], P[::-1], A[::-1], strict=True):  # any order
        got += d.on_message(tp.TRUTH_AEROSTAT, _stamped(t, a, q))
        got += d.on_message(tp.TRUTH_PLATFORM, _stamped(t, p, (0.0, 0.0, 0.0, 1.0)))
    tf_b = sorted(o for o in from_batch if o[0] == TF_TOPIC)
    assert sorted(o for o in got if o[0] == TF_TOPIC) == tf_b


def test_recording_writes_tf_and_markers_into_the_bag(tmp_path: Path) -> None:
    w = BagWriter(tmp_path / "bag").open()
    rec = Recording(w, TopicFilter(), StampPolicy.HEADER, winches=W.ravel().tolist())
    stamps, P, A = _truth(10, 10_000_000)
    rec.add_topic(tp.TRUTH_BATCH, "geometry_msgs/msg/PoseArray", [])
    rec.on_message(tp.TRUTH_BATCH, "geometry_msgs/msg/PoseArray", _batch(stamps[0], P, A), 0, 1)
    rec.finish()
    got = {}
    for m in read_messages(tmp_path / "bag"):
        got.setdefault(m.topic, []).append((m.t_ns, m.msgtype))
    assert got[TF_TOPIC] == [(t, TF_TYPE) for t in stamps]
    assert got[MARKERS_TOPIC] == [(10_000_000, MARKER_TYPE), (100_000_000, MARKER_TYPE)]
