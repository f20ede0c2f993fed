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

Thinning (:meth:`BridgeCore.on_poll`). The node does not wake for every message: it
takes what is queued on all its subscriptions ``poll_hz`` times a wall second (30) and
forwards at most ``max_rate_hz`` (100; 0: no thinning) messages per channel and wall
second (a token bucket holding 0.2 s of them), evenly spaced over the poll's messages
with the newest always among them, and the scene at most once per poll (unthinned: at
every ``scene_period``). A real-time run (100 Hz truth at most) is forwarded whole; a
lockstep run at 20x real time is thinned to about a twentieth, which is what a screen
can show (the bag keeps every sample). Forwarding everything, woken per lockstep window,
cost the lockstep graph about a fifth of its speed on two cores (docs/foxglove.md).
Header-less messages (the commands) are logged at the ``/clock`` they followed: the k-th
newest of a poll at the k-th newest clock.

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

__all__ = ["BRIDGE_TOPICS", "BridgeCore", "pose_from_cdr", "poses_from_batch_cdr", "thin"]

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


def thin(n: int, k: int) -> list[int]:
    """Indices of ``k`` of ``n`` items, evenly spaced, the last always kept (all if
    ``n <= k``): which of a poll's messages of one channel are forwarded.

    >>> thin(3, 4), thin(10, 4), thin(5, 1)
    ([0, 1, 2], [1, 4, 7, 9], [4])
    """
    if n <= k:
        return list(range(n))
    return [n - 1 - round(j * n / k) for j in range(k - 1, -1, -1)] if k > 0 else []


def _euler(q: np.ndarray) -> np.ndarray:
    """Quaternion (x, y, z, w) → roll, pitch, yaw [rad] (z-y-x), NaN stays NaN."""
    x, y, z, w = (float(a) for a in q)
    return np.array([np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y)),
                     np.arcsin(np.clip(2 * (w * y - z * x), -1.0, 1.0)),
                     np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))])


class BridgeCore:
    """Forward graph messages to ``server`` and draw the scene at ``scene_period`` [s]."""

    def __init__(self, server: LiveServer, winches: np.ndarray, *,
                 scene_period: float = 0.1, truth_period: float = 0.01,
                 max_rate_hz: float = 100.0) -> None:
        self.server = server
        self.max_rate = float(max_rate_hz)  # messages per channel and wall second (on_poll)
        self.burst = max(1.0, 0.2 * self.max_rate)  # a bucket holds 0.2 s of them
        self.tokens: dict[str, float] = {}
        self.last_poll: float | None = None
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

    def on_poll(self, polled: dict[str, list[bytes]], now: float) -> None:
        """What one poll took at wall time ``now`` [s], per topic in arrival order: each
        channel forwards what its token bucket allows (``max_rate_hz`` per wall second, at
        most 0.2 s of it at once), evenly spaced (:func:`thin`); the scene once, from the
        newest truth sample."""
        dt = 0.2 if self.last_poll is None else now - self.last_poll
        self.last_poll = now
        for topic in self.tokens:
            self.tokens[topic] = min(self.burst, self.tokens[topic] + self.max_rate * dt)
        log = self.server.log_cdr
        for topic, msgs in polled.items():
            self.counts[topic] = self.counts.get(topic, 0) + len(msgs)
        good_clocks = self._stamped(tp.CLOCK, polled.get(tp.CLOCK, []))
        clocks = [t for t, _d in good_clocks]
        for topic, msgs in polled.items():
            if topic == tp.TRUTH_BATCH:
                self._poll_batches(msgs)
                continue
            good = good_clocks if topic == tp.CLOCK else self._stamped(topic, msgs, clocks)
            for i in thin(len(good), self._allow(topic, len(good))):
                log(topic, good[i][1], good[i][0])
        if clocks:
            self.t_ns = clocks[-1]
            self.server.broadcast_time(self.t_ns)

    def _allow(self, channel: str, n: int) -> int:
        """How many of ``n`` messages ``channel``'s bucket lets through (spent)."""
        if self.max_rate <= 0.0:  # no thinning
            return n
        have = self.tokens.setdefault(channel, self.burst)
        k = min(n, int(have + 1e-9))
        self.tokens[channel] = have - k
        return k

    def _stamped(self, topic: str, msgs: list[bytes], clocks: list[int] | None = None
                 ) -> list[tuple[int, bytes]]:
        """``(log time [ns], message)`` of the well-formed ``msgs`` (the others dropped
        and counted); header-less ones at the clock they followed, the k-th newest at the
        k-th newest of ``clocks``."""
        out = []
        for i, data in enumerate(msgs):
            try:
                if topic == tp.CLOCK:
                    t = clock_cdr_ns(data)
                elif topic in self.stamped:
                    t = header_stamp_ns(data)
                else:
                    j = len(clocks or ()) - len(msgs) + i
                    t = clocks[j] if clocks and 0 <= j < len(clocks) else self.t_ns
                if t < 0:
                    raise MalformedMessageError(f"stamp: negative ({t} ns)")
            except (MalformedMessageError, ValueError, IndexError, struct.error) as exc:
                self.dropped.drop(topic, str(exc))
                continue
            out.append((t, data))
        return out

    def _poll_batches(self, batches: list[bytes]) -> None:
        samples = []
        for b in batches:
            try:
                samples.extend(self._samples(b))
            except MalformedMessageError as exc:
                self.dropped.drop(tp.TRUTH_BATCH, str(exc))
        log = self.server.log_cdr
        keep = thin(len(samples), self._allow(tp.TRUTH_PLATFORM, len(samples)))
        # thinned: the scene once, from the newest sample; unthinned: at every boundary
        scenes = range(len(samples)) if self.max_rate <= 0.0 else keep[-1:]
        for i in keep:
            t, platform, aerostat, _a = samples[i]
            log(tp.TRUTH_PLATFORM, platform, t)
            log(tp.TRUTH_AEROSTAT, aerostat, t)
        for i in scenes:
            t, platform, _b, a = samples[i]
            if t >= self.next_scene_ns:
                self.next_scene_ns = t + self.period_ns - t % self.period_ns
                self.platform = np.frombuffer(platform, "<f8", 3, len(platform) - 56).copy()
                self.scene(t, self.platform, a[:3].copy(), _euler(a[3:]))

    def _samples(self, data: bytes) -> list[tuple[int, bytes, bytes, np.ndarray]]:
        """A truth batch's samples (:func:`poses_from_batch_cdr`), checked: an odd or empty
        batch, a negative stamp or a non-finite platform position is malformed."""
        try:
            samples = poses_from_batch_cdr(data, self.truth_period_ns)
        except (ValueError, struct.error) as exc:  # odd pose count, short message
            raise MalformedMessageError(str(exc)) from None
        if not samples:
            raise MalformedMessageError("truth batch: no poses")
        if samples[0][0] < 0:
            raise MalformedMessageError(f"truth batch: negative stamp ({samples[0][0]} ns)")
        for _t, platform, _a, _q in samples:
            if not np.all(np.isfinite(np.frombuffer(platform, "<f8", 3, len(platform) - 56))):
                raise MalformedMessageError("truth batch: platform position not finite")
        return samples

    def on_batch(self, data: bytes) -> None:
        """A window's truth: each sample's two pose channels (log time = its stamp), and
        the scene at the samples that cross a ``scene_period`` boundary (as the per-sample
        topics did: platform first, then the aerostat)."""
        log = self.server.log_cdr
        for t, platform, aerostat, a in self._samples(data):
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
