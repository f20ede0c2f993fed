"""The graph's live view without rclpy: what the bridge node does with each message.

The bridge node (:mod:`lar_sim_node.nodes.foxglove_node`) subscribes to
:data:`BRIDGE_TOPICS` and hands every message's serialized bytes to
:meth:`BridgeCore.on_message`, which forwards them unchanged (CDR, the topic's
``ros2msg`` schema) — except the truth: the bridge takes the one ``/lar/truth/batch``
per lockstep window (20 poses) and emits the per-sample ``/lar/truth/platform`` and
``/lar/truth/aerostat`` channels itself (:func:`poses_from_batch_cdr`: the very bytes the
plant would publish, stamped ``t0 + i · period``). Subscribing to the per-sample topics
would cost the bridge ~100 µs of DDS receive path per message and make the plant publish
them (200 a sim second each). Log time: the message's
``header.stamp`` (the sample's sim time; in lockstep ``/clock`` only ticks per 0.1 s
window, and plots would show steps), the latest ``/clock`` for header-less types. Every
``scene_period`` of sim time (10 Hz) it draws the scene from the truth poses: ``/tf``,
``/lar/scene`` (tethers as straight chords winch → platform: the node positions are on
no topic) and the location fixes.

Malformed input (the bridge never deserialises, so it checks what its decoders read): a
negative stamp or ``/clock``, a truth batch of an odd number of poses or with a
non-finite platform position is dropped and counted in :attr:`BridgeCore.dropped`
(:class:`lar_msgs.validate.DropCounter`), never forwarded and never fatal.
"""

from __future__ import annotations

import struct

import numpy as np

from lar_msgs import topics as tp
from lar_msgs.validate import DropCounter, MalformedMessageError
from lar_sim_node.io import scene as sc
from lar_sim_node.io.bag.storage import default_typestore
from lar_sim_node.io.live.server import LIVE_TOPICS, LiveServer
from lar_sim_node.io.recorder import has_header, header_stamp_ns
from lar_sim_node.io.recording import clock_cdr_ns
from lar_sim_node.io.scene_msgs import read_truth_batch

__all__ = ["BRIDGE_TOPICS", "BridgeCore", "pose_from_cdr", "poses_from_batch_cdr"]

#: Per-sample truth channels the bridge rebuilds from ``/lar/truth/batch``.
FROM_BATCH = (tp.TRUTH_PLATFORM, tp.TRUTH_AEROSTAT)

#: Graph topics the bridge subscribes to: the live channels, the truth as its batch.
BRIDGE_TOPICS: dict[str, str] = {
    **{t: m for t, m in LIVE_TOPICS.items() if t not in FROM_BATCH},
    tp.TRUTH_BATCH: tp.TOPIC_BY_NAME[tp.TRUTH_BATCH].msg_type}


def pose_from_cdr(data: bytes) -> tuple[int, np.ndarray, np.ndarray]:
    """``(stamp [ns], position (3,) [m], quaternion (4,) x y z w)`` of a PoseStamped.

    Read straight from the bytes (200 a second on the bridge's path): after the 4-byte
    encapsulation, int32 sec, uint32 nanosec, the frame id (uint32 length + bytes), then
    seven float64 aligned to 8 from the start of the payload; big-endian payloads go
    through the rosbags typestore.
    """
    if not data[1] & 1:
        m = default_typestore().deserialize_cdr(data, "geometry_msgs/msg/PoseStamped")
        p, q = m.pose.position, m.pose.orientation
        return (m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec,
                np.array([p.x, p.y, p.z]), np.array([q.x, q.y, q.z, q.w]))
    sec, nsec, n = struct.unpack_from("<iII", data, 4)
    off = 8 + 4 + n
    off += -off % 8
    v = struct.unpack_from("<7d", data, 4 + off)
    return sec * 1_000_000_000 + nsec, np.array(v[:3]), np.array(v[3:])


def poses_from_batch_cdr(data: bytes, period_ns: int
                         ) -> list[tuple[int, bytes, bytes, np.ndarray]]:
    """A truth batch (``geometry_msgs/PoseArray``, :func:`lar_msgs.convert.truth_batch_to_msg`)
    → per sample ``(stamp [ns], platform PoseStamped CDR, aerostat PoseStamped CDR,
    seven floats of the aerostat pose)``.

    The PoseStamped bytes are those :func:`lar_msgs.convert.pose_to_msg` serializes for
    the sample (same frame id, stamp ``t0 + i · period_ns``, the batch's positions and
    quaternions copied bit for bit): header (int32 sec, uint32 nanosec, frame id), then
    seven float64 aligned to 8 from the payload start. Little-endian CDR only (what the
    graph's Fast DDS publishes; a big-endian batch is read through the rosbags typestore).
    """
    t0, frame, poses = read_truth_batch(data)
    n = len(frame)
    pad = b"\0" * (-(12 + n) % 8)
    out = []
    for i in range(len(poses) // 2):
        t = t0 + i * int(period_ns)
        prefix = (b"\x00\x01\x00\x00"
                  + struct.pack("<iII", t // 1_000_000_000, t % 1_000_000_000, n) + frame + pad)
        out.append((t, prefix + poses[2 * i].tobytes(), prefix + poses[2 * i + 1].tobytes(),
                    poses[2 * i + 1]))
    return out


def _euler(q: np.ndarray) -> np.ndarray:
    """Quaternion (x, y, z, w) → roll, pitch, yaw [rad] (z-y-x), NaN stays NaN."""
    x, y, z, w = (float(a) for a in q)
    return np.array([np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y)),
                     np.arcsin(np.clip(2 * (w * y - z * x), -1.0, 1.0)),
                     np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))])


class BridgeCore:
    """Forward graph messages to ``server`` and draw the scene at ``scene_period`` [s]."""

    def __init__(self, server: LiveServer, winches: np.ndarray, *,
                 scene_period: float = 0.1, truth_period: float = 0.01) -> None:
        self.server = server
        self.winches = np.asarray(winches, dtype=float)
        self.period_ns = round(scene_period * 1e9)
        self.truth_period_ns = round(truth_period * 1e9)
        self.t_ns = 0
        self.next_scene_ns = 0
        self.platform: np.ndarray | None = None
        self.counts: dict[str, int] = {}
        self.stamped = {t for t, m in LIVE_TOPICS.items() if has_header(m)}
        #: malformed messages dropped, per topic (see the module docstring)
        self.dropped = DropCounter()

    def on_message(self, topic: str, data: bytes) -> bool:
        """One serialized message of ``topic`` as the graph carried it; False if it
        was malformed (dropped and counted)."""
        self.counts[topic] = self.counts.get(topic, 0) + 1
        try:
            self._forward(topic, data)
        except MalformedMessageError as exc:
            self.dropped.drop(topic, str(exc))
            return False
        return True

    def _forward(self, topic: str, data: bytes) -> None:
        if topic == tp.CLOCK:
            t_ns = clock_cdr_ns(data)
            if t_ns < 0:
                raise MalformedMessageError(f"clock: negative ({t_ns} ns)")
            self.t_ns = t_ns
            self.server.broadcast_time(self.t_ns)
        if topic == tp.TRUTH_BATCH:
            self.on_batch(data)
            return
        t_ns = header_stamp_ns(data) if topic in self.stamped else self.t_ns
        if t_ns < 0:
            raise MalformedMessageError(f"stamp: negative ({t_ns} ns)")
        self.server.log_cdr(topic, data, t_ns)

    def on_batch(self, data: bytes) -> None:
        """A window's truth: each sample's two pose channels (log time = its stamp), and
        the scene at the samples that cross a ``scene_period`` boundary (as the per-sample
        topics did: platform first, then the aerostat)."""
        log = self.server.log_cdr
        try:
            samples = poses_from_batch_cdr(data, self.truth_period_ns)
        except ValueError as exc:  # odd pose count
            raise MalformedMessageError(str(exc)) from None
        if not samples:
            raise MalformedMessageError("truth batch: no poses")
        if samples[0][0] < 0:
            raise MalformedMessageError(f"truth batch: negative stamp ({samples[0][0]} ns)")
        for _t, platform, _a, _q in samples:
            if not np.all(np.isfinite(np.frombuffer(platform, "<f8", 3, len(platform) - 56))):
                raise MalformedMessageError("truth batch: platform position not finite")
        for t, platform, aerostat, a in samples:
            log(tp.TRUTH_PLATFORM, platform, t)
            log(tp.TRUTH_AEROSTAT, aerostat, t)
            if t >= self.next_scene_ns:
                self.next_scene_ns = t + self.period_ns - t % self.period_ns
                self.platform = np.frombuffer(platform, "<f8", 3, len(platform) - 56).copy()
                self.scene(t, self.platform, a[:3].copy(), _euler(a[3:]))

    def scene(self, t_ns: int, platform: np.ndarray, aerostat: np.ndarray,
              euler: np.ndarray) -> None:
        """Log the frames, the scene and the fixes of one instant."""
        a = aerostat if np.all(np.isfinite(aerostat)) else None
        tethers, leash = sc.chord_polylines(self.winches, platform, a)
        self.server.log_scene(t_ns, platform, tethers=tethers, leash=leash, aerostat=a,
                              aerostat_euler=euler if np.all(np.isfinite(euler)) else None)
