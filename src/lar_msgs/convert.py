"""Typed, pure numpy ⇄ message converters for every row of :mod:`lar_msgs.topics`.

Each ``*_to_msg`` builds a standard ROS 2 message from SI numpy values and each
``*_from_msg`` returns the values; a round trip is exact for float64 payloads and exact
to 1 ns for stamps (stamps travel as integer nanoseconds, see :func:`time_to_ns`).
The message modules are plain Python (no rclpy import). Message classes for a type
string are resolved with :func:`msg_class` (importlib; there is no rosidl_runtime_py).
"""

from __future__ import annotations

import importlib
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from enum import IntEnum
from typing import Any

import numpy as np
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import (
    PointStamped,
    Pose,
    PoseArray,
    PoseStamped,
    TwistStamped,
    Vector3Stamped,
)
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray, MultiArrayDimension, String

from lar_msgs.msg_types import check_msg_type
from lar_msgs.topics import WORLD_FRAME

__all__ = [
    "TICK_LABEL",
    "DiagLevel",
    "DiagStatus",
    "WinchBatch",
    "clock_from_msg",
    "clock_to_msg",
    "command_tick",
    "commands_from_msg",
    "commands_to_msg",
    "diagnostics_from_msg",
    "diagnostics_to_msg",
    "euler_to_quaternion",
    "joint_states_of_batch",
    "load_cells_from_msg",
    "load_cells_to_msg",
    "msg_class",
    "ns_to_time",
    "point_from_msg",
    "point_to_msg",
    "pose_from_msg",
    "pose_to_msg",
    "quaternion_to_euler",
    "string_from_msg",
    "string_to_msg",
    "time_from_msg",
    "time_to_msg",
    "time_to_ns",
    "truth_batch_from_msg",
    "truth_batch_to_msg",
    "twist_from_msg",
    "twist_to_msg",
    "vector3_from_msg",
    "vector3_to_msg",
    "winch_state_from_msg",
    "winch_state_to_msg",
]


def msg_class(msg_type: str) -> Any:
    """Return the message class of ``"pkg/msg/Type"`` (importlib, no rosidl_runtime_py).

    Only types of the allowed ROS message packages are imported
    (:func:`lar_msgs.msg_types.check_msg_type`); any other name, e.g. one read from a
    bag or seen over DDS, raises :class:`~lar_msgs.msg_types.UntrustedTypeError` (a
    ``ValueError``) before anything is imported.
    """
    pkg, name = check_msg_type(msg_type)
    module = importlib.import_module(f"{pkg}.msg")
    return getattr(module, name)


# ---------------------------------------------------------------- time
def time_to_ns(t: float) -> int:
    """Sim time ``t`` [s] → integer nanoseconds (round half to even)."""
    return round(t * 1e9)


def ns_to_time(ns: int) -> float:
    """Integer nanoseconds → sim time [s]."""
    return ns * 1e-9


def time_to_msg(t: float) -> Time:
    """Sim time ``t`` [s] (≥ 0) → ``builtin_interfaces/Time``."""
    ns = time_to_ns(t)
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def time_from_msg(stamp: Time) -> float:
    """``builtin_interfaces/Time`` → sim time [s]."""
    return ns_to_time(stamp.sec * 1_000_000_000 + stamp.nanosec)


def clock_to_msg(t: float) -> Clock:
    """Sim time [s] → ``rosgraph_msgs/Clock``."""
    return Clock(clock=time_to_msg(t))


def clock_from_msg(msg: Clock) -> float:
    """``rosgraph_msgs/Clock`` → sim time [s]."""
    return time_from_msg(msg.clock)


def _vec3(v: np.ndarray | Sequence[float], what: str) -> np.ndarray:
    a = np.asarray(v, dtype=float)
    if a.shape != (3,):
        raise ValueError(f"{what}: expected shape (3,), got {a.shape}")
    return a


# ---------------------------------------------------------------- geometry
def point_to_msg(t: float, p: np.ndarray, frame_id: str = WORLD_FRAME) -> PointStamped:
    """A position ``p`` [m] at time ``t`` [s] → ``geometry_msgs/PointStamped``."""
    p = _vec3(p, "point")
    msg = PointStamped()
    msg.header.stamp = time_to_msg(t)
    msg.header.frame_id = frame_id
    msg.point.x, msg.point.y, msg.point.z = float(p[0]), float(p[1]), float(p[2])
    return msg


def point_from_msg(msg: PointStamped) -> tuple[float, np.ndarray]:
    """``PointStamped`` → ``(t [s], p (3,) [m])``."""
    return time_from_msg(msg.header.stamp), np.array([msg.point.x, msg.point.y, msg.point.z])


def vector3_to_msg(t: float, v: np.ndarray, frame_id: str = WORLD_FRAME) -> Vector3Stamped:
    """A vector ``v`` (force [N] or velocity [m/s]) → ``geometry_msgs/Vector3Stamped``."""
    v = _vec3(v, "vector")
    msg = Vector3Stamped()
    msg.header.stamp = time_to_msg(t)
    msg.header.frame_id = frame_id
    msg.vector.x, msg.vector.y, msg.vector.z = float(v[0]), float(v[1]), float(v[2])
    return msg


def vector3_from_msg(msg: Vector3Stamped) -> tuple[float, np.ndarray]:
    """``Vector3Stamped`` → ``(t [s], v (3,))``."""
    v = msg.vector
    return time_from_msg(msg.header.stamp), np.array([v.x, v.y, v.z])


def euler_to_quaternion(euler: np.ndarray) -> np.ndarray:
    """Roll, pitch, yaw [rad] (z-y-x sequence) → quaternion ``(x, y, z, w)``."""
    r, p, y = (0.5 * float(a) for a in _vec3(euler, "euler"))
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), \
        math.cos(y), math.sin(y)
    return np.array([sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
                     cr * cp * sy - sr * sp * cy, cr * cp * cy + sr * sp * sy])


def quaternion_to_euler(q: np.ndarray) -> np.ndarray:
    """Quaternion ``(x, y, z, w)`` → roll, pitch, yaw [rad] (z-y-x sequence)."""
    x, y, z, w = (float(a) for a in np.asarray(q, dtype=float))
    roll = math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    pitch = math.asin(max(-1.0, min(1.0, 2.0 * (w * y - z * x))))
    yaw = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return np.array([roll, pitch, yaw])


def pose_to_msg(t: float, position: np.ndarray, euler: np.ndarray | None = None,
                frame_id: str = WORLD_FRAME) -> PoseStamped:
    """Position [m] and optional roll/pitch/yaw [rad] → ``geometry_msgs/PoseStamped``.

    ``euler=None`` gives the identity orientation (a point mass).
    """
    p = _vec3(position, "position")
    q = np.array([0.0, 0.0, 0.0, 1.0]) if euler is None else euler_to_quaternion(euler)
    msg = PoseStamped()
    msg.header.stamp = time_to_msg(t)
    msg.header.frame_id = frame_id
    pos, ori = msg.pose.position, msg.pose.orientation
    pos.x, pos.y, pos.z = float(p[0]), float(p[1]), float(p[2])
    ori.x, ori.y, ori.z, ori.w = (float(a) for a in q)
    return msg


def pose_from_msg(msg: PoseStamped) -> tuple[float, np.ndarray, np.ndarray]:
    """``PoseStamped`` → ``(t [s], position (3,) [m], euler (3,) [rad])``."""
    pos, o = msg.pose.position, msg.pose.orientation
    return (time_from_msg(msg.header.stamp), np.array([pos.x, pos.y, pos.z]),
            quaternion_to_euler(np.array([o.x, o.y, o.z, o.w])))


def truth_batch_to_msg(t0: float, platform: np.ndarray, aerostat: np.ndarray,
                       aerostat_euler: np.ndarray, frame_id: str = WORLD_FRAME) -> PoseArray:
    """The truth samples of one window → one ``geometry_msgs/PoseArray``.

    ``platform``, ``aerostat`` [m] and ``aerostat_euler`` [rad] have shape ``(k, 3)``;
    the poses alternate platform (identity orientation), aerostat: ``2 k`` poses, stamp =
    ``t0`` [s], the time of the first sample. One message instead of ``2 k`` ``PoseStamped``
    (the lockstep graph's GPS input, see :mod:`lar_msgs.topics`).
    """
    P, A, E = (np.atleast_2d(np.asarray(x, dtype=float)) for x in
               (platform, aerostat, aerostat_euler))
    if not (P.shape == A.shape == E.shape and P.shape[1:] == (3,)):
        raise ValueError(f"truth batch: platform {P.shape}, aerostat {A.shape} and attitude "
                         f"{E.shape} must all be (k, 3)")
    msg = PoseArray()
    msg.header.stamp = time_to_msg(t0)
    msg.header.frame_id = frame_id
    poses: list[Pose] = []
    for p, a, e in zip(P.tolist(), A.tolist(), E, strict=True):
        pp, pa = Pose(), Pose()
        pp.position.x, pp.position.y, pp.position.z = p
        pp.orientation.w = 1.0
        pa.position.x, pa.position.y, pa.position.z = a
        o = pa.orientation
        o.x, o.y, o.z, o.w = euler_to_quaternion(e).tolist()
        poses += (pp, pa)
    msg.poses = poses
    return msg


def truth_batch_from_msg(msg: PoseArray, period_ns: int) -> tuple[list[int], np.ndarray,
                                                                  np.ndarray]:
    """``PoseArray`` truth batch → ``(stamps [ns], platform (k, 3) [m], aerostat (k, 3) [m])``.

    Sample i is stamped ``t0 + i · period_ns`` in integer ns (exactly the stamps the
    per-sample ``PoseStamped`` carry). The attitude is not decoded (the GPS needs positions).
    """
    if len(msg.poses) % 2:
        raise ValueError(f"truth batch: {len(msg.poses)} poses are not platform/aerostat pairs")
    xyz = np.array([(q.position.x, q.position.y, q.position.z) for q in msg.poses],
                   dtype=float).reshape(-1, 2, 3)
    t0 = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
    return [t0 + i * int(period_ns) for i in range(len(xyz))], xyz[:, 0], xyz[:, 1]


def twist_to_msg(t: float, linear: np.ndarray, angular: np.ndarray | None = None,
                 frame_id: str = WORLD_FRAME) -> TwistStamped:
    """Velocity [m/s] and optional angular rate [rad/s] → ``geometry_msgs/TwistStamped``."""
    v = _vec3(linear, "linear velocity")
    w = np.zeros(3) if angular is None else _vec3(angular, "angular velocity")
    msg = TwistStamped()
    msg.header.stamp = time_to_msg(t)
    msg.header.frame_id = frame_id
    lin, ang = msg.twist.linear, msg.twist.angular
    lin.x, lin.y, lin.z = float(v[0]), float(v[1]), float(v[2])
    ang.x, ang.y, ang.z = float(w[0]), float(w[1]), float(w[2])
    return msg


def twist_from_msg(msg: TwistStamped) -> tuple[float, np.ndarray, np.ndarray]:
    """``TwistStamped`` → ``(t [s], linear (3,) [m/s], angular (3,) [rad/s])``."""
    lin, ang = msg.twist.linear, msg.twist.angular
    return (time_from_msg(msg.header.stamp), np.array([lin.x, lin.y, lin.z]),
            np.array([ang.x, ang.y, ang.z]))


# ---------------------------------------------------------------- load cells, winches
def load_cells_to_msg(t: float, tether_tension: np.ndarray, leash_tension: float) -> JointState:
    """Load cells → ``sensor_msgs/JointState``: names ``tether_1..n, leash``, effort [N]."""
    T = np.asarray(tether_tension, dtype=float).ravel()
    msg = JointState()
    msg.header.stamp = time_to_msg(t)
    msg.name = [f"tether_{i + 1}" for i in range(T.size)] + ["leash"]
    msg.effort = np.append(T, float(leash_tension)).tolist()
    return msg


def load_cells_from_msg(msg: JointState) -> tuple[float, np.ndarray, float]:
    """``JointState`` load cells → ``(t [s], tether tensions (n,) [N], leash tension [N])``."""
    effort = np.asarray(msg.effort, dtype=float)
    names = list(msg.name)
    if len(names) != effort.size or not names or names[-1] != "leash":
        raise ValueError(f"load cells: expected names tether_1..tether_n, leash with one "
                         f"effort each, got {len(names)} names and {effort.size} efforts")
    return time_from_msg(msg.header.stamp), effort[:-1].copy(), float(effort[-1])


@dataclass(frozen=True)
class WinchBatch:
    """A batch of consecutive drive samples (eq. 6.3 integrated to payout).

    Attributes
    ----------
    t0 : float  Time of the first sample [s]; sample j is at ``t0 + j * period``.
    payout : numpy.ndarray, shape (k, n)  Payout u [m].
    payout_rate : numpy.ndarray, shape (k, n)  Payout speed u̇ [m/s].
    """

    t0: float
    payout: np.ndarray
    payout_rate: np.ndarray = field(repr=False)

    @property
    def n_samples(self) -> int:
        """Number of samples k in the batch."""
        return int(self.payout.shape[0])


def winch_state_to_msg(t0: float, payout: np.ndarray, payout_rate: np.ndarray) -> JointState:
    """Drive samples ``(k, n)`` → one ``JointState`` (names repeated k times, row-major)."""
    u = np.atleast_2d(np.asarray(payout, dtype=float))
    ud = np.atleast_2d(np.asarray(payout_rate, dtype=float))
    if u.shape != ud.shape:
        raise ValueError(f"winch state: payout {u.shape} and rate {ud.shape} differ in shape")
    k, n = u.shape
    msg = JointState()
    msg.header.stamp = time_to_msg(t0)
    msg.name = [f"winch_{i + 1}" for i in range(n)] * k
    msg.position = u.ravel().tolist()
    msg.velocity = ud.ravel().tolist()
    return msg


def joint_states_of_batch(t0: float, payout: np.ndarray, payout_rate: np.ndarray,
                          drive_rate_hz: float, out_rate_hz: float) -> list[JointState]:
    """Single-instant ``JointState`` messages of a drive batch ``(k, n)`` whose first
    sample is at ``t0`` [s]: the samples on the ``out_rate_hz`` grid of sim time (sample
    j is at ``t0 + j / drive_rate_hz``; 100 Hz of a 500 Hz bank = every 5th tick)."""
    every = max(1, round(drive_rate_hz / out_rate_hz))
    out = []
    for j in range(len(payout)):
        tick = round((t0 + j / drive_rate_hz) * drive_rate_hz)
        if tick % every == 0:
            out.append(winch_state_to_msg(tick / drive_rate_hz, payout[j], payout_rate[j]))
    return out


def winch_state_from_msg(msg: JointState) -> WinchBatch:
    """``JointState`` winch batch → :class:`WinchBatch`."""
    names = list(msg.name)
    n = len(set(names))
    pos = np.asarray(msg.position, dtype=float)
    vel = np.asarray(msg.velocity, dtype=float)
    if n == 0 or len(names) % n or pos.size != len(names) or vel.size != len(names):
        raise ValueError(f"winch state: {len(names)} names, {pos.size} positions and "
                         f"{vel.size} velocities do not form a (k, n) batch")
    k = len(names) // n
    return WinchBatch(time_from_msg(msg.header.stamp), pos.reshape(k, n), vel.reshape(k, n))


#: Label prefix of the layout dimension that names the control tick a command answers.
TICK_LABEL = "tick="


def commands_to_msg(commands: np.ndarray, tick: int | None = None) -> Float64MultiArray:
    """Payout-velocity commands ``(n,)`` [m/s] → ``std_msgs/Float64MultiArray``.

    ``tick`` (lockstep): the control tick ``m`` the command answers (``t_m = m /
    rate_hz``). It travels as a second layout dimension of size 1 labelled ``tick=m``
    (shape ``(n, 1)``, strides ``n, 1``: still a valid layout of the same ``n`` values),
    so the drives can pair it by tick instead of by arrival order.
    """
    c = np.asarray(commands, dtype=float).ravel()
    msg = Float64MultiArray()
    msg.layout.dim = [MultiArrayDimension(label="winch", size=c.size, stride=c.size)]
    if tick is not None:
        msg.layout.dim.append(MultiArrayDimension(label=f"{TICK_LABEL}{int(tick)}", size=1,
                                                  stride=1))
    msg.data = c.tolist()
    return msg


def commands_from_msg(msg: Float64MultiArray) -> np.ndarray:
    """``Float64MultiArray`` → commands ``(n,)`` [m/s]."""
    return np.asarray(msg.data, dtype=float).copy()


def command_tick(msg: Float64MultiArray) -> int | None:
    """The control tick a command answers (:func:`commands_to_msg`), None when unstamped
    (or when the label is not a non-negative integer)."""
    for d in msg.layout.dim[1:]:
        label = str(d.label)
        if label.startswith(TICK_LABEL) and label[len(TICK_LABEL):].isdigit():
            return int(label[len(TICK_LABEL):])
    return None


# ---------------------------------------------------------------- diagnostics, strings
class DiagLevel(IntEnum):
    """``diagnostic_msgs/DiagnosticStatus`` levels."""

    OK = 0
    WARN = 1
    ERROR = 2
    STALE = 3


@dataclass(frozen=True)
class DiagStatus:
    """One diagnostic status: ``name`` is ``"<node>: <check>"``, values are key/value text."""

    level: DiagLevel
    name: str
    message: str
    hardware_id: str = ""
    values: tuple[tuple[str, str], ...] = ()


def diagnostics_to_msg(t: float, statuses: Sequence[DiagStatus]) -> DiagnosticArray:
    """Statuses at time ``t`` [s] → ``diagnostic_msgs/DiagnosticArray``."""
    msg = DiagnosticArray()
    msg.header.stamp = time_to_msg(t)
    msg.status = [
        DiagnosticStatus(level=bytes([int(s.level)]), name=s.name, message=s.message,
                         hardware_id=s.hardware_id,
                         values=[KeyValue(key=k, value=v) for k, v in s.values])
        for s in statuses
    ]
    return msg


def diagnostics_from_msg(msg: DiagnosticArray) -> tuple[float, list[DiagStatus]]:
    """``DiagnosticArray`` → ``(t [s], statuses)``."""
    out = []
    for s in msg.status:
        level = s.level[0] if isinstance(s.level, bytes | bytearray) else int(s.level)
        out.append(DiagStatus(DiagLevel(level), s.name, s.message, s.hardware_id,
                              tuple((kv.key, kv.value) for kv in s.values)))
    return time_from_msg(msg.header.stamp), out


def string_to_msg(text: str) -> String:
    """Text → ``std_msgs/String``."""
    return String(data=text)


def string_from_msg(msg: String) -> str:
    """``std_msgs/String`` → text."""
    return str(msg.data)
