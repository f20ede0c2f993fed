"""The rig's ``/tf`` and 3D markers as ROS 2 messages for bags, derived from the truth.

A bag of a run carries the truth poses but no frames nor scene, so a viewer replaying
it (Foxglove's 3D panel) would show nothing. :class:`SceneDeriver` is what the
recorder's core (:class:`lar_sim_node.io.recording.Recording`) does with every truth
sample it records: one ``/tf`` (``tf2_msgs/msg/TFMessage``: ``map → lar_world``,
``lar_world → lar_platform``, ``lar_world → lar_aerostat``,
:func:`lar_sim_node.io.scene.rig_transforms`) per sample and, every ``scene_period``
(10 Hz), one :data:`MARKERS_TOPIC` (``visualization_msgs/msg/MarkerArray``: tethers as
straight ``LINE_STRIP`` chords winch → platform, the leash platform → aerostat, cubes for
the winches, spheres for the platform and the aerostat envelope,
:func:`lar_sim_node.io.scene.rig_scene`), each logged at the sample's stamp. The truth
comes from ``/lar/truth/batch`` (one PoseArray per lockstep window, sample i stamped
``t0 + i · truth_period``) or, when the batch is not recorded, from pairs of
``/lar/truth/platform`` and ``/lar/truth/aerostat`` with equal stamps. The messages are
built as ``rosbags`` objects (no rclpy wheel of tf2_msgs or visualization_msgs is
needed) and serialized like every recorded message, so the graph's recorder and ``lar
simulate --record`` write the same bytes.
"""

from __future__ import annotations

import struct
from collections.abc import Iterator

import numpy as np

from lar_msgs import topics as tp
from lar_sim_node.io import scene as sc
from lar_sim_node.io.bag.storage import default_typestore, serialize

__all__ = ["MARKERS_TOPIC", "MARKER_TYPE", "TF_TOPIC", "TF_TYPE", "SceneDeriver",
           "markers_msg", "read_truth_batch", "tf_msg"]

TF_TOPIC = "/tf"
TF_TYPE = "tf2_msgs/msg/TFMessage"
MARKERS_TOPIC = "/lar/scene/markers"
MARKER_TYPE = "visualization_msgs/msg/MarkerArray"

Derived = tuple[str, str, int, bytes]
"""``(topic, msgtype, log time [ns], CDR bytes)``."""


def read_truth_batch(data: bytes) -> tuple[int, bytes, np.ndarray]:
    """A serialized truth batch (``geometry_msgs/PoseArray``,
    :func:`lar_msgs.convert.truth_batch_to_msg`) → ``(t0 [ns], frame id (UTF-8, with its
    NUL), poses (2k, 7): x y z qx qy qz qw)``, platform and aerostat alternating.

    Read from the bytes (after the 4-byte encapsulation: int32 sec, uint32 nanosec, the
    frame id as uint32 length + bytes, uint32 pose count, then float64s aligned to 8 from
    the payload start); a big-endian batch is re-serialized little-endian first.
    """
    if not data[1] & 1:
        ts = default_typestore()
        m = ts.deserialize_cdr(data, "geometry_msgs/msg/PoseArray")
        data = bytes(ts.serialize_cdr(m, "geometry_msgs/msg/PoseArray", little_endian=True))
    sec, nsec, n = struct.unpack_from("<iII", data, 4)
    off = 12 + n
    off += -off % 4
    (k,) = struct.unpack_from("<I", data, 4 + off)
    off += 4
    off += -off % 8
    if k % 2:
        raise ValueError(f"truth batch: {k} poses are not platform/aerostat pairs")
    poses = np.frombuffer(data, "<f8", 7 * k, 4 + off).reshape(k, 7)
    return sec * 1_000_000_000 + nsec, bytes(data[16:16 + n]), poses


def _T(name: str):
    return default_typestore().types[name]


def _header(t_ns: int, frame: str):
    return _T("std_msgs/msg/Header")(
        stamp=_T("builtin_interfaces/msg/Time")(sec=t_ns // 1_000_000_000,
                                                nanosec=t_ns % 1_000_000_000),
        frame_id=frame)


def _vec(v, cls: str = "geometry_msgs/msg/Vector3"):
    return _T(cls)(x=float(v[0]), y=float(v[1]), z=float(v[2]))


def _quat(q):
    return _T("geometry_msgs/msg/Quaternion")(x=float(q[0]), y=float(q[1]), z=float(q[2]),
                                              w=float(q[3]))


def tf_msg(t_ns: int, transforms: tuple[sc.Transform, ...]) -> object:
    """``tf2_msgs/msg/TFMessage`` (rosbags object) of ``transforms`` stamped ``t_ns``."""
    ts = [_T("geometry_msgs/msg/TransformStamped")(
        header=_header(t_ns, x.parent), child_frame_id=x.child,
        transform=_T("geometry_msgs/msg/Transform")(translation=_vec(x.translation),
                                                    rotation=_quat(x.rotation)))
        for x in transforms]
    return _T(TF_TYPE)(transforms=ts)


def _marker(t_ns: int, frame: str, ns: str, kind: int, position, rotation, scale, color,
            points=()) -> object:
    M = _T("visualization_msgs/msg/Marker")
    empty = np.zeros(0, dtype=np.uint8)
    return M(header=_header(t_ns, frame), ns=ns, id=0, type=kind, action=M.ADD,
             pose=_T("geometry_msgs/msg/Pose")(
                 position=_vec(position, "geometry_msgs/msg/Point"), orientation=_quat(rotation)),
             scale=_vec(scale), color=_T("std_msgs/msg/ColorRGBA")(*(float(c) for c in color)),
             lifetime=_T("builtin_interfaces/msg/Duration")(sec=0, nanosec=0),
             frame_locked=False,
             points=[_vec(p, "geometry_msgs/msg/Point") for p in points], colors=[],
             texture_resource="",
             texture=_T("sensor_msgs/msg/CompressedImage")(header=_header(0, ""), format="",
                                                           data=empty),
             uv_coordinates=[], text="", mesh_resource="",
             mesh_file=_T("visualization_msgs/msg/MeshFile")(filename="", data=empty),
             mesh_use_embedded_materials=False)


def markers_msg(t_ns: int, rig: sc.RigScene) -> object:
    """``visualization_msgs/msg/MarkerArray`` (rosbags object) of a :class:`RigScene`:
    one marker per line (``LINE_STRIP``, width = thickness [m]) and per body (``CUBE`` or
    ``SPHERE``, scale = its size [m]); namespace = the record's id, marker id 0, so a
    viewer replaces each one in place."""
    M = _T("visualization_msgs/msg/Marker")
    ident = (0.0, 0.0, 0.0, 1.0)
    out = [_marker(t_ns, rig.frame_id, ln.id, M.LINE_STRIP, (0.0, 0.0, 0.0), ident,
                   (ln.thickness, 0.0, 0.0), ln.color, ln.points) for ln in rig.lines]
    out += [_marker(t_ns, rig.frame_id, b.id, M.CUBE if b.kind == "cube" else M.SPHERE,
                    b.position, b.rotation, b.size, b.color) for b in rig.bodies]
    return _T(MARKER_TYPE)(markers=out)


def _euler(q: np.ndarray) -> np.ndarray:
    """Quaternion (x, y, z, w) → roll, pitch, yaw [rad] (z-y-x); NaN stays NaN."""
    x, y, z, w = (float(a) for a in q)
    return np.array([np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y)),
                     np.arcsin(np.clip(2 * (w * y - z * x), -1.0, 1.0)),
                     np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))])


def _pose7(data: bytes) -> tuple[int, np.ndarray]:
    """``(stamp [ns], the seven pose floats)`` of a little-endian PoseStamped."""
    sec, nsec, n = struct.unpack_from("<iII", data, 4)
    off = 12 + n
    off += -off % 8
    return sec * 1_000_000_000 + nsec, np.frombuffer(data, "<f8", 7, 4 + off)


class SceneDeriver:
    """``/tf`` and markers of the truth samples a recorder sees (module docstring).

    Parameters
    ----------
    winches : (n, 3) [m], optional  Winch positions (no tethers nor winches drawn without).
    from_batch : bool  Take the truth from ``/lar/truth/batch`` (else from the per-sample
        pose topics); the recorder sets it when it records the batch.
    truth_period : float  Spacing of a batch's samples [s] (100 Hz, the topic table's rate).
    scene_period : float  Spacing of the marker arrays [s] (10 Hz).
    """

    def __init__(self, winches: np.ndarray | None = None, *, from_batch: bool = True,
                 truth_period: float | None = None, scene_period: float = 0.1) -> None:
        self.winches = np.zeros((0, 3)) if winches is None \
            else np.asarray(winches, dtype=float).reshape(-1, 3)
        self.from_batch = from_batch
        rate = tp.TOPIC_BY_NAME[tp.TRUTH_PLATFORM].rate_hz or 100.0
        self.truth_period_ns = round((1.0 / rate if truth_period is None else truth_period)
                                     * 1e9)
        self.scene_period_ns = round(scene_period * 1e9)
        self.next_scene_ns = 0
        self._platform: dict[int, np.ndarray] = {}
        self._aerostat: dict[int, np.ndarray] = {}

    def on_message(self, topic: str, data: bytes) -> list[Derived]:
        """The derived messages of one recorded message (none for other topics)."""
        if self.from_batch:
            if topic != tp.TRUTH_BATCH:
                return []
            t0, _frame, poses = read_truth_batch(data)
            return [d for i in range(len(poses) // 2)
                    for d in self.sample(t0 + i * self.truth_period_ns, poses[2 * i, :3],
                                         poses[2 * i + 1])]
        if topic not in (tp.TRUTH_PLATFORM, tp.TRUTH_AEROSTAT):
            return []
        data = data if data[1] & 1 else _little(data)
        t, pose = _pose7(data)
        waiting = self._platform if topic == tp.TRUTH_PLATFORM else self._aerostat
        waiting[t] = pose
        if len(waiting) > 1000:  # the other topic is not recorded: keep the newest only
            for old in sorted(waiting)[:-100]:
                del waiting[old]
        if t in self._platform and t in self._aerostat:
            return list(self.sample(t, self._platform.pop(t)[:3], self._aerostat.pop(t)))
        return []

    def sample(self, t_ns: int, platform: np.ndarray, aerostat: np.ndarray
               ) -> Iterator[Derived]:
        """``/tf`` of one sample (platform position (3,), aerostat pose (7,)) and, when it
        starts a new ``scene_period``, the markers."""
        a = np.array(aerostat[:3], dtype=float)
        a_ok = bool(np.all(np.isfinite(a)))
        eul = _euler(aerostat[3:])
        eul = eul if np.all(np.isfinite(eul)) else None
        p = np.array(platform, dtype=float)
        yield (TF_TOPIC, TF_TYPE, t_ns,
               serialize(tf_msg(t_ns, sc.rig_transforms(p, a if a_ok else None, eul)), TF_TYPE))
        if t_ns >= self.next_scene_ns:
            self.next_scene_ns = t_ns + self.scene_period_ns - t_ns % self.scene_period_ns
            tethers, leash = sc.chord_polylines(self.winches, p, a if a_ok else None)
            rig = sc.rig_scene(self.winches, tethers, p, leash=leash,
                               aerostat=a if a_ok else None, aerostat_euler=eul)
            yield MARKERS_TOPIC, MARKER_TYPE, t_ns, serialize(markers_msg(t_ns, rig), MARKER_TYPE)


def _little(data: bytes) -> bytes:
    ts = default_typestore()
    m = ts.deserialize_cdr(data, "geometry_msgs/msg/PoseStamped")
    return bytes(ts.serialize_cdr(m, "geometry_msgs/msg/PoseStamped", little_endian=True))
