"""The bag of an in-process run (``lar simulate --record OUT``), laid out like the graph's.

:class:`SimBagRecorder` is a :class:`~lar_sim_node.sim.loop.LoopObserver`: it builds
the messages the graph's nodes would publish, through the same converters
(:mod:`lar_msgs.convert`), serializes them with ``rosbags`` (CDR padded to 4 bytes like
Fast DDS, :func:`~lar_sim_node.io.bag.serialize`) and hands them, in the graph's causal
order, to the recorder's own core (:class:`~lar_sim_node.io.recording.Recording`,
``StampPolicy.HEADER``). So the topics, types, QoS-free connections, log-time rule
(header stamp at 1 ms; ``/clock`` and commands at the latest sim time) and payload
bytes are those of ``lar run --record`` for the same scenario and seed; ``lar play``,
``lar replay``, ``lar bag info`` and ``lar plot`` treat both alike. Not written: the
graph's handshake strings (``/lar/graph/ready``, ``/lar/graph/start``); the run's
events go to ``/diagnostics`` with the node name of their role.

Extra topics
------------
``extra`` takes callables ``f(out, row) -> [(topic, msgtype, message), ...]`` called
for every truth row of every plant window (``out`` a
:class:`~lar_sim_node.plant.PlantOutputs`, ``row`` its index; ``message`` a ROS message
object of :mod:`lar_msgs.convert`'s kind). This is the hook for pure builders such as
``/tf`` or scene markers: what they return is recorded like any other message, under
the same log-time rule (a header stamp; a header-less message, e.g.
``tf2_msgs/TFMessage``, at the last ``/clock``, i.e. the window's start). A 4-tuple
``(topic, msgtype, message, t_ns)`` is logged at ``t_ns`` [ns] instead (``/tf`` at the
row's time ``round(out.t[row] * 1e9)``).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from lar_msgs import convert as cv
from lar_msgs import topics as tp
from lar_sim_node.io.bag import BagWriter, StorageFormat, default_typestore, serialize
from lar_sim_node.io.recorder import StampPolicy, TopicFilter
from lar_sim_node.io.recording import Recording

if TYPE_CHECKING:
    from rosbags.typesys.store import Typestore

    from lar_sim_node.devices.gps import GpsFix
    from lar_sim_node.plant import PlantOutputs
    from lar_sim_node.sim.summary import Event

__all__ = ["ExtraTopics", "SimBagRecorder", "to_rosbags"]

ExtraTopics = Callable[[Any, int], Iterable[tuple[Any, ...]]]
"""``f(plant window outputs, row) -> [(topic, msgtype, ROS message[, log time ns]), ...]``."""

_DTYPES = {"float64": np.float64, "float32": np.float32, "int8": np.int8, "uint8": np.uint8,
           "int16": np.int16, "uint16": np.uint16, "int32": np.int32, "uint32": np.uint32,
           "int64": np.int64, "uint64": np.uint64, "bool": np.bool_, "byte": np.uint8,
           "octet": np.uint8, "char": np.uint8}


def to_rosbags(msg: Any, msgtype: str, typestore: Typestore | None = None) -> Any:
    """The ``rosbags`` object of a ROS message object (field by field, recursively), so
    that ``rosbags`` serializes what rclpy would have sent."""
    from rosbags.typesys.base import Nodetype

    ts = typestore if typestore is not None else default_typestore()
    kwargs: dict[str, Any] = {}
    for name, (kind, detail) in ts.fielddefs[msgtype][1]:
        value = getattr(msg, name)
        if kind == Nodetype.NAME:
            kwargs[name] = to_rosbags(value, detail, ts)
        elif kind in (Nodetype.ARRAY, Nodetype.SEQUENCE):
            (sub_kind, sub), _ = detail
            if sub_kind == Nodetype.BASE and sub[0] in _DTYPES:
                kwargs[name] = np.asarray(value, dtype=_DTYPES[sub[0]])
            elif sub_kind == Nodetype.BASE:
                kwargs[name] = list(value)
            else:
                kwargs[name] = [to_rosbags(v, sub, ts) for v in value]
        else:
            kwargs[name] = value
    return ts.types[msgtype](**kwargs)


class SimBagRecorder:
    """Write the messages of an in-process run into a new bag (see the module docstring).

    Parameters
    ----------
    path : str or Path  New bag folder.
    metadata : mapping, optional  Named string maps (the provenance,
        :meth:`lar_sim_node.io.provenance.Provenance.to_metadata`).
    storage : StorageFormat
    extra : sequence of ExtraTopics  Builders of further topics per truth row.
    drive_rate_hz : float  Rate of the drive samples in a batch (the scenario's winch rate).
    control_rate_hz : float  Control rate [Hz]: a command at ``t`` is stamped with tick
        ``round(t · control_rate_hz)``, as the controller node stamps it.
    winches : (n, 3) [m], optional  Winch positions drawn in the derived
        ``/lar/scene/markers`` (the recorder core also derives ``/tf``, as the graph's).
    """

    def __init__(self, path: str | Path, *, metadata: Mapping[str, Mapping[str, str]] | None = None,
                 storage: StorageFormat = StorageFormat.MCAP,
                 extra: Sequence[ExtraTopics] = (), drive_rate_hz: float = 500.0,
                 control_rate_hz: float = 10.0, winches: np.ndarray | None = None) -> None:
        self.path = Path(path)
        self.drive_rate_hz, self.control_rate_hz = float(drive_rate_hz), float(control_rate_hz)
        self.typestore = default_typestore()
        writer = BagWriter(self.path, storage=storage, metadata=metadata,
                           flush_period_s=3600.0).open()
        self.rec = Recording(writer, TopicFilter(), StampPolicy.HEADER,
                             winches=None if winches is None
                             else np.asarray(winches, dtype=float).ravel().tolist())
        self.extra = tuple(extra)
        self._types = {t.name: t.msg_type for t in tp.TOPICS}
        self._added: set[tuple[str, str]] = set()
        self._sent = 0

    def __enter__(self) -> SimBagRecorder:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        """Finalise the bag (idempotent)."""
        if self.rec.writer.is_open:
            self.rec.finish()

    @property
    def counts(self) -> dict[str, int]:
        """Messages written per topic."""
        return self.rec.writer.counts

    def publish(self, topic: str, msg: Any, msgtype: str | None = None,
                t_ns: int | None = None) -> None:
        """Record one ROS message object on ``topic`` (type from the topic table), at the
        log time of the recorder's rule, or at ``t_ns`` [ns] if given."""
        ty = msgtype or self._types[topic]
        if (topic, ty) not in self._added:
            self.rec.add_topic(topic, ty, [])
            self._added.add((topic, ty))
        data = serialize(to_rosbags(msg, ty, self.typestore), ty, self.typestore)
        if t_ns is not None:
            self.rec.writer.write(topic, ty, int(t_ns), data)
            return
        self._sent += 1  # the send order of the graph stands for the DDS source time
        self.rec.on_message(topic, ty, data, 0, self._sent)

    # -- LoopObserver ---------------------------------------------------------------
    def start(self) -> None:
        self.publish(tp.CLOCK, cv.clock_to_msg(0.0))

    def command(self, t: float, command: np.ndarray) -> None:
        self.publish(tp.COMMANDS, cv.commands_to_msg(command, round(t * self.control_rate_hz)))

    def drive_batch(self, t0: float, payout: np.ndarray, payout_rate: np.ndarray) -> None:
        self.publish(tp.WINCH_STATE, cv.winch_state_to_msg(t0, payout, payout_rate))
        js_rate = float(tp.TOPIC_BY_NAME[tp.JOINT_STATES].rate_hz or 100.0)
        for msg in cv.joint_states_of_batch(t0, payout, payout_rate, self.drive_rate_hz,
                                            js_rate):
            self.publish(tp.JOINT_STATES, msg)

    def window(self, out: PlantOutputs, truth_rows: range, sensor_row: int) -> None:
        from lar_sim_node.devices.sensors import sample_sensors

        rows = list(truth_rows)
        if rows:  # the GPS node's input in the graph: one batch per window
            self.publish(tp.TRUTH_BATCH, cv.truth_batch_to_msg(
                float(out.t[rows[0]]), out.platform_position[rows],
                out.aerostat_position[rows], out.aerostat_euler[rows]))
        for i in rows:
            t = float(out.t[i])
            self.publish(tp.TRUTH_PLATFORM, cv.pose_to_msg(t, out.platform_position[i]))
            self.publish(tp.TRUTH_AEROSTAT, cv.pose_to_msg(t, out.aerostat_position[i],
                                                           out.aerostat_euler[i]))
            self.publish(tp.TRUTH_PLATFORM_TWIST, cv.twist_to_msg(t, out.platform_velocity[i]))
            self.publish(tp.TRUTH_AEROSTAT_TWIST, cv.twist_to_msg(t, out.aerostat_velocity[i]))
            for build in self.extra:
                for topic, msgtype, msg, *t_ns in build(out, i):
                    self.publish(topic, msg, msgtype, t_ns[0] if t_ns else None)
        s = sample_sensors(out, sensor_row)
        self.publish(tp.LOAD_CELLS, cv.load_cells_to_msg(s.t, s.tether_tension, s.leash_tension))
        self.publish(tp.LEASH_FORCE, cv.vector3_to_msg(s.t, s.leash_force))
        self.publish(tp.WIND_PLATFORM, cv.vector3_to_msg(s.t, s.wind))
        self.publish(tp.CLOCK, cv.clock_to_msg(float(out.t[-1])))

    def fix(self, fix: GpsFix) -> None:
        self.publish(tp.GPS_PLATFORM, cv.point_to_msg(fix.t, fix.platform))
        self.publish(tp.GPS_AEROSTAT, cv.point_to_msg(fix.t, fix.aerostat))

    def event(self, event: Event) -> None:
        role = event.name.partition(":")[0]
        status = cv.DiagStatus(cv.DiagLevel(int(event.level)), event.name, event.message,
                               f"lar_{role}", tuple(event.values))
        self.publish(tp.DIAGNOSTICS, cv.diagnostics_to_msg(event.t, [status]))
