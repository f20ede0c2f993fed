"""The graph's live view without rclpy: what the bridge node does with each message.

The bridge node (:mod:`lar_sim_node.nodes.foxglove_node`) takes every forwarded topic's
serialized bytes and hands them to :meth:`BridgeCore.on_message`, which forwards them
unchanged (CDR, the topic's ``ros2msg`` schema). Log time: the message's
``header.stamp`` (the sample's sim time; in lockstep ``/clock`` only ticks per 0.1 s
window, and plots would show steps), the latest ``/clock`` for header-less types. Every
``scene_period`` of sim time (10 Hz) it draws the scene from the truth poses: ``/tf``,
``/lar/scene`` (tethers as straight chords winch → platform: the node positions are on
no topic) and the location fixes.
"""

from __future__ import annotations

import struct

import numpy as np

from lar_msgs import topics as tp
from lar_sim_node.io import scene as sc
from lar_sim_node.io.bag.storage import default_typestore
from lar_sim_node.io.live.server import LIVE_TOPICS, LiveServer
from lar_sim_node.io.recorder import has_header, header_stamp_ns
from lar_sim_node.io.recording import clock_cdr_ns

__all__ = ["BridgeCore", "pose_from_cdr"]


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


def _euler(q: np.ndarray) -> np.ndarray:
    """Quaternion (x, y, z, w) → roll, pitch, yaw [rad] (z-y-x), NaN stays NaN."""
    x, y, z, w = (float(a) for a in q)
    return np.array([np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y)),
                     np.arcsin(np.clip(2 * (w * y - z * x), -1.0, 1.0)),
                     np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))])


class BridgeCore:
    """Forward graph messages to ``server`` and draw the scene at ``scene_period`` [s]."""

    def __init__(self, server: LiveServer, winches: np.ndarray, *,
                 scene_period: float = 0.1) -> None:
        self.server = server
        self.winches = np.asarray(winches, dtype=float)
        self.period_ns = round(scene_period * 1e9)
        self.t_ns = 0
        self.next_scene_ns = 0
        self.platform: np.ndarray | None = None
        self.counts: dict[str, int] = {}
        self.stamped = {t for t, m in LIVE_TOPICS.items() if has_header(m)}

    def on_message(self, topic: str, data: bytes) -> None:
        """One serialized message of ``topic`` as the graph carried it."""
        self.counts[topic] = self.counts.get(topic, 0) + 1
        if topic == tp.CLOCK:
            self.t_ns = clock_cdr_ns(data)
            self.server.broadcast_time(self.t_ns)
        self.server.log_cdr(topic, data,
                            header_stamp_ns(data) if topic in self.stamped else self.t_ns)
        if topic == tp.TRUTH_PLATFORM:
            self.platform = pose_from_cdr(data)[1]
        elif topic == tp.TRUTH_AEROSTAT and self.platform is not None:
            t, a, q = pose_from_cdr(data)
            if t >= self.next_scene_ns:
                self.next_scene_ns = t + self.period_ns - t % self.period_ns
                self.scene(t, self.platform, a, _euler(q))

    def scene(self, t_ns: int, platform: np.ndarray, aerostat: np.ndarray,
              euler: np.ndarray) -> None:
        """Log the frames, the scene and the fixes of one instant."""
        a = aerostat if np.all(np.isfinite(aerostat)) else None
        tethers, leash = sc.chord_polylines(self.winches, platform, a)
        self.server.log_scene(t_ns, platform, tethers=tethers, leash=leash, aerostat=a,
                              aerostat_euler=euler if np.all(np.isfinite(euler)) else None)
