"""The topic table: every topic of the LAR graph, written once.

Each row is an immutable :class:`Topic` record (after rosbags' ``Connection``): the name,
the standard message type (``"pkg/msg/Type"``), the QoS profile name (see
:mod:`lar_msgs.qos`), the frame id, the units on the wire and who publishes and who
subscribes. Nodes, the launcher, the recorder and the tests import names from here and
never spell a topic twice.

Frames: ``lar_world`` is the thesis' inertial frame (origin at the winch-circle centre,
X north, Y west, Z up, right-handed); ``lar_aerostat`` is the aerostat body frame
(X forward, Y port, Z up). SI units everywhere on the wire.

Batching (measured on loopback: a lockstep round trip costs ≈ 1.2 ms): ``/lar/winch/state``
carries a *batch* of consecutive 500 Hz drive samples in one ``JointState``. The drive
model (eq. 6.3) does not depend on the load, so the drive node integrates a whole
controller period ahead and sends it at once; see :func:`lar_msgs.convert.winch_state_to_msg`.
Likewise the plant sends the GPS the truth of a whole window as one ``PoseArray`` on
``/lar/truth/batch`` (:func:`lar_msgs.convert.truth_batch_to_msg`) instead of 20
``PoseStamped``; the per-sample truth topics are published only while someone (the
recorder, a viewer, ``lar topic echo``) subscribes to them.
"""

from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType

from lar_msgs.errors import UnknownTopicError
from lar_msgs.qos import PROFILES

__all__ = [
    "AEROSTAT_FRAME",
    "CALLBACK_ERROR_CHECK",
    "CLOCK",
    "COMMANDS",
    "DIAGNOSTICS",
    "GPS_AEROSTAT",
    "GPS_PLATFORM",
    "GRAPH_READY",
    "GRAPH_START",
    "HEARTBEAT_CHECK",
    "INPUT_CHECK",
    "JOINT_STATES",
    "LEASH_FORCE",
    "LOAD_CELLS",
    "NODES",
    "TOPICS",
    "TOPIC_BY_NAME",
    "TRUTH_AEROSTAT",
    "TRUTH_AEROSTAT_TWIST",
    "TRUTH_BATCH",
    "TRUTH_PLATFORM",
    "TRUTH_PLATFORM_TWIST",
    "WINCH_STATE",
    "WIND_PLATFORM",
    "WORLD_FRAME",
    "Topic",
    "published_by",
    "subscribed_by",
    "topic",
]

WORLD_FRAME = "lar_world"
AEROSTAT_FRAME = "lar_aerostat"

#: Node names of the graph (ROS node name = ``"lar_" + role``).
NODES: tuple[str, ...] = ("plant", "gps", "winch", "controller", "recorder", "launcher")

CLOCK = "/clock"
TRUTH_PLATFORM = "/lar/truth/platform"
TRUTH_AEROSTAT = "/lar/truth/aerostat"
TRUTH_PLATFORM_TWIST = "/lar/truth/platform_twist"
TRUTH_AEROSTAT_TWIST = "/lar/truth/aerostat_twist"
TRUTH_BATCH = "/lar/truth/batch"
GPS_PLATFORM = "/lar/gps/platform"
GPS_AEROSTAT = "/lar/gps/aerostat"
LOAD_CELLS = "/lar/load_cells"
LEASH_FORCE = "/lar/leash_force"
WIND_PLATFORM = "/lar/wind/platform"
COMMANDS = "/lar/winch/commands"
WINCH_STATE = "/lar/winch/state"
JOINT_STATES = "/lar/winch/joint_states"
DIAGNOSTICS = "/diagnostics"
GRAPH_READY = "/lar/graph/ready"
GRAPH_START = "/lar/graph/start"

#: Check name of every node's 1 Hz heartbeat on ``/diagnostics`` (``"<role>: status"``):
#: OK, or WARN once the node dropped malformed input (the counts in its values).
HEARTBEAT_CHECK = "status"
#: Check name of a node's report of dropped malformed input (``"<role>: input"``, WARN;
#: values ``topic``, ``dropped`` (count so far), ``reason``; :mod:`lar_msgs.validate`).
INPUT_CHECK = "input"
#: Check name of a node's report of an exception out of one of its callbacks (a bug;
#: ERROR, then the node ends): ``"<role>: callback error"``.
CALLBACK_ERROR_CHECK = "callback error"


@dataclass(frozen=True)
class Topic:
    """One row of the wire contract.

    Attributes
    ----------
    name : str  Topic name, e.g. ``"/lar/gps/platform"``.
    msg_type : str  Standard message type, ``"pkg/msg/Type"``.
    qos : str  Name of a profile in :data:`lar_msgs.qos.PROFILES`.
    frame_id : str  ``header.frame_id`` on the wire ("" for header-less types).
    units : str  Units of the payload fields.
    publisher : str  Role of the publishing node (see :data:`NODES`).
    subscribers : tuple[str, ...]  Roles of the subscribing nodes.
    rate_hz : float | None  Nominal rate in sim time [Hz] (None: on event).
    description : str  What the payload means (field mapping).
    """

    name: str
    msg_type: str
    qos: str
    frame_id: str
    units: str
    publisher: str
    subscribers: tuple[str, ...]
    rate_hz: float | None
    description: str

    def __post_init__(self) -> None:
        if self.qos not in PROFILES:
            raise ValueError(f"topic {self.name}: unknown QoS profile {self.qos!r}")
        if self.msg_type.count("/") != 2 or "/msg/" not in self.msg_type:
            raise ValueError(f"topic {self.name}: type must be 'pkg/msg/Type', "
                             f"got {self.msg_type!r}")



TOPICS: tuple[Topic, ...] = (
    Topic(CLOCK, "rosgraph_msgs/msg/Clock", "clock", "", "s", "plant",
          ("winch", "controller", "recorder", "launcher"), None,
          "sim time; published at every plant window boundary and truth sample"),
    Topic(TRUTH_PLATFORM, "geometry_msgs/msg/PoseStamped", "lockstep", WORLD_FRAME, "m",
          "plant", ("recorder",), 100.0,
          "platform position (orientation identity: point mass, section 3.4); published "
          "while subscribed"),
    Topic(TRUTH_AEROSTAT, "geometry_msgs/msg/PoseStamped", "lockstep", WORLD_FRAME, "m, -",
          "plant", ("recorder",), 100.0,
          "aerostat confluence-point position and attitude quaternion (NaN without aerostat); "
          "published while subscribed"),
    Topic(TRUTH_BATCH, "geometry_msgs/msg/PoseArray", "lockstep", WORLD_FRAME, "m, -",
          "plant", ("gps",), None,
          "the truth samples of one plant window (10 in lockstep, one per realtime window): "
          "poses = platform_0, aerostat_0, platform_1, …; stamp = time of the first sample, "
          "sample i at stamp + i · 10 ms"),
    Topic(TRUTH_PLATFORM_TWIST, "geometry_msgs/msg/TwistStamped", "lockstep", WORLD_FRAME,
          "m/s", "plant", ("recorder",), 100.0, "platform velocity (linear)"),
    Topic(TRUTH_AEROSTAT_TWIST, "geometry_msgs/msg/TwistStamped", "lockstep", WORLD_FRAME,
          "m/s", "plant", ("recorder",), 100.0, "aerostat velocity (linear; NaN without)"),
    Topic(GPS_PLATFORM, "geometry_msgs/msg/PointStamped", "lockstep", WORLD_FRAME, "m",
          "gps", ("controller", "recorder"), 10.0,
          "platform antenna fix, Gaussian noise (section 6.3.5); stamp = measurement time"),
    Topic(GPS_AEROSTAT, "geometry_msgs/msg/PointStamped", "lockstep", WORLD_FRAME, "m",
          "gps", ("controller", "recorder"), 10.0, "aerostat antenna fix (NaN without aerostat)"),
    Topic(LOAD_CELLS, "sensor_msgs/msg/JointState", "lockstep", "", "N", "plant",
          ("controller", "recorder"), 10.0,
          "name = tether_1..tether_n, leash; effort = tension at the platform end / leash "
          "attachment [N]"),
    Topic(LEASH_FORCE, "geometry_msgs/msg/Vector3Stamped", "lockstep", WORLD_FRAME, "N",
          "plant", ("controller", "recorder"), 10.0,
          "leash force on the platform, eq. 4.2 estimate T_L (r_a - r_p)/|r_a - r_p|"),
    Topic(WIND_PLATFORM, "geometry_msgs/msg/Vector3Stamped", "lockstep", WORLD_FRAME, "m/s",
          "plant", ("recorder",), 10.0, "anemometer on the platform: wind velocity"),
    Topic(COMMANDS, "std_msgs/msg/Float64MultiArray", "lockstep", "", "m/s", "controller",
          ("winch", "recorder"), 10.0,
          "payout-velocity command per winch (u̇_c > 0 pays out); applies from the next "
          "drive tick; lockstep: a layout dimension 'tick=m' names the tick it answers"),
    Topic(WINCH_STATE, "sensor_msgs/msg/JointState", "lockstep", "", "m, m/s", "winch",
          ("plant", "controller", "recorder"), 500.0,
          "batch of k consecutive 500 Hz drive samples: name = winch_1..winch_n repeated k "
          "times, position = payout u [m], velocity = u̇ [m/s], row-major (k, n); "
          "stamp = time of the first sample"),
    Topic(JOINT_STATES, "sensor_msgs/msg/JointState", "lockstep", "", "m, m/s", "winch",
          ("recorder",), 100.0,
          "the usual single-instant joint state of the winches (for rviz/Foxglove/plot "
          "tools): the last sample of each drive batch; name = winch_1..winch_n, position "
          "= payout u [m], velocity = u̇ [m/s]; stamp = that sample's time"),
    Topic(DIAGNOSTICS, "diagnostic_msgs/msg/DiagnosticArray", "diagnostics", "", "-",
          "plant", ("launcher", "recorder"), None,
          "health of every node (slack tether, late step, tripped watchdog) and each "
          "node's 1 Hz OK heartbeat '<role>: status'; every node publishes here, 'plant' "
          "is listed as the primary publisher"),
    Topic(GRAPH_READY, "std_msgs/msg/String", "latched", "", "-", "plant", ("launcher",),
          None, "readiness handshake: each node publishes its role once its endpoints match"),
    Topic(GRAPH_START, "std_msgs/msg/String", "latched", "", "-", "launcher",
          ("plant", "gps", "winch", "controller"), None,
          "the launcher's go: data = run id; the plant starts stepping on it"),
)

TOPIC_BY_NAME: MappingProxyType[str, Topic] = MappingProxyType({t.name: t for t in TOPICS})

#: Topics that every node publishes in addition to its own rows.
SHARED_PUBLISHED: tuple[str, ...] = (DIAGNOSTICS, GRAPH_READY)
__all__.append("SHARED_PUBLISHED")


def topic(name: str) -> Topic:
    """Return the row of ``name``; raise
    ``UnknownTopicError`` (a ``KeyError``) listing the known topics."""
    try:
        return TOPIC_BY_NAME[name]
    except KeyError:
        known = ", ".join(TOPIC_BY_NAME)
        msg = f"unknown topic {name!r}; known: {known}"
        raise UnknownTopicError(msg) from None


def published_by(role: str) -> tuple[Topic, ...]:
    """Rows whose primary publisher is ``role``."""
    return tuple(t for t in TOPICS if t.publisher == role)


def subscribed_by(role: str) -> tuple[Topic, ...]:
    """Rows that ``role`` subscribes to."""
    return tuple(t for t in TOPICS if role in t.subscribers)
