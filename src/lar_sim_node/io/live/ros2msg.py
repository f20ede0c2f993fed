"""The graph's messages as CDR bytes and ``ros2msg`` schemas, without rclpy.

A Foxglove client decodes a channel of encoding ``cdr`` with the schema of encoding
``ros2msg``: the message's ``.msg`` text followed by every type it uses (the rosbag2 /
MCAP convention, which the rosbags typestore of ROS 2 Kilted generates). The live view of
``lar simulate`` builds the very messages the graph's nodes publish
(:mod:`lar_msgs.convert` field mapping: stamps in sim time, ``lar_world`` frame, SI) as
rosbags objects and serializes them here, so both live views show the same channels and
fields and one layout serves both.
"""

from __future__ import annotations

import functools

import numpy as np

from lar_msgs.topics import WORLD_FRAME
from lar_sim_node.io.bag.storage import default_typestore, serialize
from lar_sim_node.io.scene import euler_to_quaternion

__all__ = ["clock_cdr", "commands_cdr", "joint_state_cdr", "point_cdr", "pose_cdr",
           "ros2msg_schema", "time_ns", "twist_cdr", "vector3_cdr"]


@functools.cache
def ros2msg_schema(msgtype: str) -> bytes:
    """``ros2msg`` schema text of ``"pkg/msg/Type"`` (with its dependencies), UTF-8."""
    text, _md5 = default_typestore().generate_msgdef(msgtype, ros_version=2)
    return text.encode()


def time_ns(t: float) -> int:
    """Sim time [s] → integer nanoseconds (as :func:`lar_msgs.convert.time_to_ns`)."""
    return round(t * 1e9)


def _T(name: str):
    return default_typestore().types[name]


def _header(t: float, frame_id: str):
    ns = time_ns(t)
    return _T("std_msgs/msg/Header")(
        stamp=_T("builtin_interfaces/msg/Time")(sec=ns // 1_000_000_000,
                                                nanosec=ns % 1_000_000_000),
        frame_id=frame_id)


def _vec(v: np.ndarray, cls: str):
    a = np.asarray(v, dtype=float)
    return _T(cls)(x=float(a[0]), y=float(a[1]), z=float(a[2]))


def pose_cdr(t: float, position: np.ndarray, euler: np.ndarray | None = None,
             frame_id: str = WORLD_FRAME) -> bytes:
    """``geometry_msgs/PoseStamped`` (identity orientation when ``euler`` is None)."""
    if euler is None:
        q = (0.0, 0.0, 0.0, 1.0)
    else:
        q = euler_to_quaternion(euler) if np.all(np.isfinite(euler)) \
            else (float("nan"),) * 4
    pose = _T("geometry_msgs/msg/Pose")(
        position=_vec(position, "geometry_msgs/msg/Point"),
        orientation=_T("geometry_msgs/msg/Quaternion")(x=q[0], y=q[1], z=q[2], w=q[3]))
    msg = _T("geometry_msgs/msg/PoseStamped")(header=_header(t, frame_id), pose=pose)
    return serialize(msg, "geometry_msgs/msg/PoseStamped")


def twist_cdr(t: float, linear: np.ndarray, frame_id: str = WORLD_FRAME) -> bytes:
    """``geometry_msgs/TwistStamped`` (linear velocity [m/s], zero angular)."""
    tw = _T("geometry_msgs/msg/Twist")(linear=_vec(linear, "geometry_msgs/msg/Vector3"),
                                       angular=_vec(np.zeros(3), "geometry_msgs/msg/Vector3"))
    msg = _T("geometry_msgs/msg/TwistStamped")(header=_header(t, frame_id), twist=tw)
    return serialize(msg, "geometry_msgs/msg/TwistStamped")


def point_cdr(t: float, p: np.ndarray, frame_id: str = WORLD_FRAME) -> bytes:
    """``geometry_msgs/PointStamped`` [m]."""
    msg = _T("geometry_msgs/msg/PointStamped")(header=_header(t, frame_id),
                                               point=_vec(p, "geometry_msgs/msg/Point"))
    return serialize(msg, "geometry_msgs/msg/PointStamped")


def vector3_cdr(t: float, v: np.ndarray, frame_id: str = WORLD_FRAME) -> bytes:
    """``geometry_msgs/Vector3Stamped``."""
    msg = _T("geometry_msgs/msg/Vector3Stamped")(header=_header(t, frame_id),
                                                 vector=_vec(v, "geometry_msgs/msg/Vector3"))
    return serialize(msg, "geometry_msgs/msg/Vector3Stamped")


def joint_state_cdr(t: float, names: list[str], *, position: np.ndarray | None = None,
                    velocity: np.ndarray | None = None,
                    effort: np.ndarray | None = None) -> bytes:
    """``sensor_msgs/JointState`` (empty arrays for fields not given)."""
    def arr(a: np.ndarray | None) -> np.ndarray:
        return np.zeros(0) if a is None else np.ascontiguousarray(a, dtype=np.float64).ravel()

    msg = _T("sensor_msgs/msg/JointState")(header=_header(t, ""), name=list(names),
                                           position=arr(position), velocity=arr(velocity),
                                           effort=arr(effort))
    return serialize(msg, "sensor_msgs/msg/JointState")


def commands_cdr(commands: np.ndarray) -> bytes:
    """``std_msgs/Float64MultiArray`` of the payout-velocity commands [m/s]."""
    c = np.ascontiguousarray(commands, dtype=np.float64).ravel()
    dim = _T("std_msgs/msg/MultiArrayDimension")(label="winch", size=c.size, stride=c.size)
    layout = _T("std_msgs/msg/MultiArrayLayout")(dim=[dim], data_offset=0)
    msg = _T("std_msgs/msg/Float64MultiArray")(layout=layout, data=c)
    return serialize(msg, "std_msgs/msg/Float64MultiArray")


def clock_cdr(t: float) -> bytes:
    """``rosgraph_msgs/Clock``."""
    ns = time_ns(t)
    stamp = _T("builtin_interfaces/msg/Time")(sec=ns // 1_000_000_000,
                                              nanosec=ns % 1_000_000_000)
    return serialize(_T("rosgraph_msgs/msg/Clock")(clock=stamp), "rosgraph_msgs/msg/Clock")
