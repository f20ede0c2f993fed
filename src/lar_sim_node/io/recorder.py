"""The recorder's logic without rclpy: what to record, how to stamp it, how to start it.

The recorder node (:mod:`lar_sim_node.nodes.recorder_node`, console script
``lar-recorder-node``) is a thin rclpy shell over this module and
:class:`lar_sim_node.io.bag.BagWriter`: raw (CDR) subscriptions, one bag connection per
topic and type, the publishers' QoS profiles in the metadata.

Time stamps (bag log time)
--------------------------
``StampPolicy.HEADER`` (what ``lar run --record`` uses): every message with a
``std_msgs/Header`` is logged at its own ``header.stamp`` (in a graph run the exact sim
time of the sample, a whole number of 1 ms plant steps: the 100 Hz truth gets ten
distinct times per 100 ms window) and ``/clock`` at the sim time it carries (also on the
1 ms grid). Stamps are taken as they are, to the nanosecond, so a foreign publisher's
stamps are not distorted. Any other message without a
header (commands, strings) is logged at the latest sim time known when it was *sent*:
the value of the last ``/clock`` whose DDS source timestamp precedes the message's
(the recorder holds it until a later ``/clock`` arrived, so the stamp does not depend
on the order in which the recorder takes its topics; the command of tick t_m is logged
at t_m); a message without a send time gets the largest ``/clock`` value or header stamp
received so far. Messages sent before the first ``/clock`` (the graph handshake) get the
first one. This policy never falls back to the wall clock: a cold first run, whose
plant spends 10-20 s compiling before it creates ``/clock``, is in sim time from the
first message. Log times are then not monotonic across topics (a GPS fix is stamped at
its measurement time), which indexed MCAP files (and ``lar bag repair``) handle.

``StampPolicy.AUTO`` (``lar record``'s default): if ``/clock`` is recorded, every
message is stamped with the latest sim time received on ``/clock``; messages that
arrive before the first ``/clock`` are held and stamped with the first sim time. The
recorder keeps waiting as long as the graph has a ``/clock`` publisher; if there is none
for ``hold_s`` (10 s) after the first held message, it falls back to wall-clock receive
times for the rest of the bag. ``StampPolicy.SIM`` always waits for ``/clock``;
``StampPolicy.RECEIVE`` uses the wall clock (ns since the epoch) at reception, like
``ros2 bag record``.
"""

from __future__ import annotations

import fnmatch
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from enum import Enum
from pathlib import Path

from lar_msgs.topics import CLOCK, DIAGNOSTICS, TOPICS
from lar_sim_node.io.bag import StorageFormat, default_typestore

__all__ = [
    "DEFAULT_PATTERNS",
    "StampPolicy",
    "Stamper",
    "TopicFilter",
    "bag_gaps",
    "has_header",
    "header_stamp_ns",
    "recorder_command",
]

#: What ``lar record`` records without ``--topics``: every ``/lar`` topic, the clock
#: and the diagnostics.
DEFAULT_PATTERNS: tuple[str, ...] = ("/lar/*", CLOCK, DIAGNOSTICS)


class StampPolicy(Enum):
    """Where a recorded message's log time comes from (see the module docstring)."""

    AUTO = "auto"
    SIM = "sim"
    RECEIVE = "receive"
    HEADER = "header"


def has_header(msgtype: str) -> bool:
    """True if ``msgtype`` starts with a ``std_msgs/Header`` field named ``header``."""
    ts = default_typestore()
    try:
        fields = ts.fielddefs[msgtype][1]
    except KeyError:
        return False
    return bool(fields) and fields[0][0] == "header" and fields[0][1][1] == "std_msgs/msg/Header"


def header_stamp_ns(data: bytes) -> int:
    """``header.stamp`` [ns] of a CDR message whose first field is a ``std_msgs/Header``.

    Reads the stamp straight from the bytes (after the 4-byte encapsulation header:
    int32 sec, uint32 nanosec, little or big endian as the encapsulation says).
    """
    order = "little" if data[1] & 1 else "big"
    sec = int.from_bytes(data[4:8], order, signed=True)
    return sec * 1_000_000_000 + int.from_bytes(data[8:12], order)


@dataclass(frozen=True)
class TopicFilter:
    """Topic selection: exact names, shell-style patterns (``/lar/gps/*``) or ``NAME:TYPE``.

    Attributes
    ----------
    patterns : tuple of str
        ``fnmatch`` patterns; a topic is recorded if it matches any of them.
    typed : tuple of (str, str)
        ``NAME:TYPE`` items (e.g. ``/lar/x:std_msgs/msg/String``): subscribed at start-up,
        before discovery shows the topic, so nothing published after the recorder's
        readiness is missed. Rows of the ``lar_msgs`` table are typed implicitly.
    """

    patterns: tuple[str, ...] = DEFAULT_PATTERNS
    typed: tuple[tuple[str, str], ...] = ()

    @classmethod
    def from_args(cls, topics: Sequence[str] | None) -> TopicFilter:
        """``--topics`` list (None or empty = defaults); each item may hold commas."""
        if not topics:
            return cls()
        items = tuple(t.strip() for arg in topics for t in arg.split(",") if t.strip())
        bad = [t for t in items if not t.startswith("/")]
        typed = tuple((n, ty) for n, _, ty in (t.partition(":") for t in items) if ty)
        bad += [f"{n}:{ty}" for n, ty in typed if ty.count("/") != 2 or "/msg/" not in ty]
        if bad:
            from lar_sim_node.errors import LarConfigError

            raise LarConfigError(
                f"--topics: names must start with '/' and types be pkg/msg/Type, "
                f"got {', '.join(bad)}"
            )
        return cls(tuple(t.partition(":")[0] for t in items), typed)

    def matches(self, topic: str) -> bool:
        """True if ``topic`` is selected."""
        return any(fnmatch.fnmatchcase(topic, p) for p in self.patterns)

    def known_topics(self) -> list[tuple[str, str]]:
        """(name, type) to subscribe before discovery: typed items and matching table rows."""
        rows = [(t.name, t.msg_type) for t in TOPICS if self.matches(t.name)]
        return list(dict.fromkeys([*self.typed, *rows]))


@dataclass
class Stamper:
    """Log-time policy of the recorder (pure state machine, no ROS).

    Parameters
    ----------
    policy : StampPolicy
    clock_recorded : bool
        Whether ``/clock`` is among the recorded topics (AUTO needs it for sim time).
    hold_s : float
        AUTO: how long after the first held message to wait for ``/clock`` [s].

    Notes
    -----
    Feed :meth:`on_clock` with every ``/clock`` value [ns]; :meth:`stamp` returns the
    log time for a message received at wall time ``receive_ns`` or ``None`` to hold it;
    :meth:`release` returns the stamp for held messages once it is known.
    """

    policy: StampPolicy = StampPolicy.AUTO
    clock_recorded: bool = True
    hold_s: float = 10.0
    sim_ns: int | None = None
    mode: StampPolicy | None = None  # resolved policy (SIM or RECEIVE), None while undecided
    _first_held: float | None = None  # wall time [s] of the first held message

    def __post_init__(self) -> None:
        if self.policy is StampPolicy.HEADER:  # header-less types: latest sim time, 1 ms
            self.mode = StampPolicy.SIM
            return
        if self.policy is StampPolicy.RECEIVE or (
            self.policy is StampPolicy.AUTO and not self.clock_recorded
        ):
            self.mode = StampPolicy.RECEIVE
        elif self.policy is StampPolicy.SIM:
            self.mode = StampPolicy.SIM

    def on_clock(self, t_ns: int) -> None:
        """A ``/clock`` message carried sim time ``t_ns`` [ns] (kept monotonic)."""
        self.sim_ns = t_ns if self.sim_ns is None else max(self.sim_ns, t_ns)
        if self.mode is None:
            self.mode = StampPolicy.SIM

    def stamp(self, receive_ns: int) -> int | None:
        """Log time [ns] of a message received now, or ``None`` to hold it."""
        if self.mode is StampPolicy.RECEIVE:
            return receive_ns
        if self.sim_ns is not None:
            return self.sim_ns
        if self.mode is None:
            now = time.monotonic()
            if self._first_held is None:
                self._first_held = now
            if now - self._first_held > self.hold_s:
                self.mode = StampPolicy.RECEIVE
                return receive_ns
        return None

    def keep_waiting(self) -> None:
        """AUTO: a ``/clock`` publisher exists, so restart the wait for its first message."""
        if self.mode is None and self._first_held is not None:
            self._first_held = time.monotonic()

    @property
    def undecided(self) -> bool:
        """True while AUTO still waits for the first ``/clock``."""
        return self.mode is None


def recorder_command(
    out: str | Path,
    *,
    topics: Sequence[str] | None = None,
    storage: StorageFormat | str = StorageFormat.MCAP,
    duration_s: float | None = None,
    stamp: StampPolicy | str = StampPolicy.AUTO,
    stats_file: str | Path | None = None,
    node_name: str = "lar_recorder",
    flush_period_s: float = 1.0,
    wait_publishers: Sequence[str] = (),
    graph_roles: Sequence[str] | None = None,
    metadata_file: str | Path | None = None,
    winch_positions: Sequence[float] | None = None,
    python: str | None = None,
) -> list[str]:
    """Command line that starts the recorder node as its own process (for ``lar run``).

    Parameters
    ----------
    out : str or Path
        New bag folder.
    topics : sequence of str, optional
        Names or patterns (default :data:`DEFAULT_PATTERNS`).
    storage : StorageFormat or str
        ``mcap`` (default) or ``sqlite3``.
    duration_s : float, optional
        Stop after this wall time [s] (default: until SIGINT/SIGTERM).
    stamp : StampPolicy or str
        Log-time policy (module docstring).
    stats_file : str or Path, optional
        Where the node writes its JSON counts on exit (``messages`` per topic).
    node_name : str
        ROS node name.
    flush_period_s : float
        Maximum time between flushes to disk [s] (what a SIGKILL can lose).
    wait_publishers : sequence of str
        Topics that must have a matched publisher before the recorder announces
        ``"recorder"`` on ``/lar/graph/ready``.
    graph_roles : sequence of str, optional
        Roles present in the graph (ROS parameter ``graph_roles``, as for every LAR node):
        the recorder is then ready only once it matched the publisher of every selected
        table topic whose publisher role is present.
    metadata_file : str or Path, optional
        JSON file ``{name: {key: value}}`` (the run's provenance,
        :mod:`lar_sim_node.io.provenance`) stored in the bag.
    winch_positions : sequence of float, optional
        Winch positions x y z ... [m] drawn in the derived ``/lar/scene/markers``.
    python : str, optional
        Interpreter (default ``sys.executable``): runs ``-m lar_sim_node.nodes.recorder_node``
        so no console script needs to be on ``PATH``.

    Returns
    -------
    list of str
        ``argv`` for :class:`subprocess.Popen`. Stop the process with SIGINT (then
        SIGTERM) so it finalises the bag; the environment must carry the run's
        ``ROS_DOMAIN_ID`` and ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``. The node
        publishes ``"recorder"`` on ``/lar/graph/ready`` (latched) once ready (see
        ``graph_roles``); wait for it before the plant starts.
    """
    cmd = [python or sys.executable, "-m", "lar_sim_node.nodes.recorder_node", str(out)]
    if topics:
        cmd += ["--topics", *topics]
    cmd += ["--storage", StorageFormat(storage).value, "--stamp", StampPolicy(stamp).value]
    if duration_s is not None:
        cmd += ["--duration", repr(float(duration_s))]
    if stats_file is not None:
        cmd += ["--stats", str(stats_file)]
    cmd += ["--flush-period", repr(float(flush_period_s))]
    if wait_publishers:
        cmd += ["--wait-publishers", *wait_publishers]
    if metadata_file is not None:
        cmd += ["--metadata", str(metadata_file)]
    if winch_positions is not None and len(winch_positions):
        cmd += ["--winch-positions", *(repr(float(v)) for v in winch_positions)]
    cmd += ["--node-name", node_name]
    if graph_roles:
        cmd += ["--ros-args", "-p", f"graph_roles:=[{','.join(graph_roles)}]"]
    return cmd


def bag_gaps(path: str | Path) -> dict[str, int]:
    """Samples missing per periodic topic of a bag of the LAR graph.

    For every topic of the ``lar_msgs`` table with a nominal rate and a header, the
    header stamps should form a gap-free grid at that rate from the first to the last
    message (batched ``/lar/winch/state`` messages are expanded to their samples).

    Returns
    -------
    dict
        Topic → number of grid points without a sample (0 everywhere = nothing dropped
        between the first and the last recorded sample of each topic).
    """
    from lar_msgs.topics import TOPIC_BY_NAME, WINCH_STATE
    from lar_sim_node.io.bag import bag_topics, read_messages

    ts = default_typestore()
    gaps: dict[str, int] = {}
    for topic, msgtype in bag_topics(path).items():
        row = TOPIC_BY_NAME.get(topic)
        if row is None or not row.rate_hz or not has_header(msgtype):
            continue
        period = round(1e9 / row.rate_hz)
        stamps: set[int] = set()
        for m in read_messages(path, [topic]):
            t0 = header_stamp_ns(m.data)
            k = 1
            if topic == WINCH_STATE:
                names = ts.deserialize_cdr(m.data, msgtype).name
                k = len(names) // max(1, len(set(names)))
            stamps.update(t0 + j * period for j in range(k))
        if stamps:
            expected = round((max(stamps) - min(stamps)) / period) + 1
            gaps[topic] = expected - len(stamps)
    return gaps
