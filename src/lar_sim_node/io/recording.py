"""What the recorder node does with each message, without rclpy: stamp, hold, write.

:class:`Recording` is the recorder's core (the node, :mod:`lar_sim_node.nodes.recorder_node`,
only subscribes and hands the serialized bytes over): log times from the
:class:`~lar_sim_node.io.recorder.Stamper` (or the message header), messages held until
the first ``/clock`` decides their stamp, periodic flushes of the
:class:`~lar_sim_node.io.bag.BagWriter`, and the rig's ``/tf`` and 3D markers derived
from the recorded truth (:class:`~lar_sim_node.io.scene_msgs.SceneDeriver`), so a bag
replayed in Foxglove shows the rig.

Malformed input: the bag records what the wire carried, bytes unchanged, malformed
messages included. Only what would break the bag or its timing is refused as a log time:
a negative stamp or ``/clock``, or one more than :data:`STAMP_AHEAD_NS` past the sim
time known. Such a message is still written, at the current sim time, does not move the
stamper, and is counted in :attr:`Recording.malformed` (the node logs it; ``--stats``
has the counts); a truth message the scene deriver cannot read is recorded without its
derived scene.
"""

from __future__ import annotations

import argparse
import bisect
import json
import struct
from collections.abc import Collection, Sequence
from pathlib import Path

from lar_msgs.topics import CLOCK, TOPIC_BY_NAME, TRUTH_BATCH
from lar_msgs.validate import DropCounter
from lar_sim_node.io.bag import BagWriter, StorageFormat
from lar_sim_node.io.recorder import (
    Stamper,
    StampPolicy,
    TopicFilter,
    has_header,
    header_stamp_ns,
)
from lar_sim_node.io.scene_msgs import SceneDeriver

__all__ = ["STAMP_AHEAD_NS", "Recording", "clock_cdr_ns", "parse_recorder_args",
           "ready_topics"]

#: How far a stamp may lead the sim time known and still be a log time [ns] (60 s).
STAMP_AHEAD_NS = 60 * 1_000_000_000

#: Send times of ``/clock`` kept to stamp late header-less messages [ns of wall time]: a
#: message sent longer before the newest ``/clock`` gets the oldest sim time kept (the
#: table would otherwise grow by 100 entries per second for the whole recording).
CLOCK_KEEP_NS = 10_000_000_000
_PRUNE_AT = 4096  # table length at which old entries are dropped


def clock_cdr_ns(data: bytes) -> int:
    """Sim time [ns] of a serialized ``rosgraph_msgs/Clock`` (little-endian CDR: 4-byte
    encapsulation header, int32 sec, uint32 nanosec)."""
    sec = int.from_bytes(data[4:8], "little", signed=True)
    return sec * 1_000_000_000 + int.from_bytes(data[8:12], "little")


class Recording:
    """Messages of the selected topics into an open bag ``writer``.

    Parameters
    ----------
    writer : BagWriter  Open writer.
    selection : TopicFilter  Topics recorded (``/clock`` among them enables sim stamps).
    stamp : StampPolicy  Log-time policy (see :mod:`lar_sim_node.io.recorder`).
    winches : (n, 3) [m], optional  Winch positions for the derived markers.
    scene : bool  Derive ``/tf`` and ``/lar/scene/markers`` from the recorded truth (from
        ``/lar/truth/batch`` if selected, else the per-sample poses), logged at the
        samples' stamps whatever ``stamp`` says.

    Raises
    ------
    BagError
        From the writer (every method that writes).
    """

    def __init__(self, writer: BagWriter, selection: TopicFilter,
                 stamp: StampPolicy = StampPolicy.AUTO, *,
                 winches: Sequence[float] | None = None, scene: bool = True) -> None:
        self.writer = writer
        self.selection = selection
        self.scene = SceneDeriver(winches, from_batch=selection.matches(TRUTH_BATCH)) \
            if scene else None
        self._derived: set[tuple[str, str]] = set()
        self.stamper = Stamper(stamp, clock_recorded=selection.matches(CLOCK))
        self._use_header = stamp is StampPolicy.HEADER
        self._header_types: set[str] = set()
        self._held: list[tuple[str, str, int, bytes]] = []
        # HEADER: header-less messages waiting for a later /clock; send times of /clock
        self._held_src: list[tuple[int, str, str, int, bytes]] = []
        self._clock_src: list[int] = []
        self._clock_sim: list[int] = []
        #: messages whose stamp could not be a log time (recorded at the current sim
        #: time instead) or whose truth the scene could not read, per topic
        self.malformed = DropCounter()

    def _insane(self, t_ns: int) -> str | None:
        """Why stamp ``t_ns`` cannot be a log time (negative, or more than
        :data:`STAMP_AHEAD_NS` past the sim time known), None if it can."""
        ref = self.stamper.sim_ns
        if t_ns < 0:
            return f"stamp: negative ({t_ns} ns)"
        if ref is not None and t_ns > ref + STAMP_AHEAD_NS:
            return (f"stamp {t_ns * 1e-9:.3f} s is more than {STAMP_AHEAD_NS * 1e-9:g} s "
                    f"ahead of {ref * 1e-9:.3f} s")
        return None

    def _sane(self, topic: str, t_ns: int) -> bool:
        """True if ``t_ns`` can be a log time, else counted as malformed."""
        why = self._insane(t_ns)
        if why is not None:
            self.malformed.drop(topic, why)
        return why is None

    def malformed_line(self, topic: str) -> str:
        """``"3 malformed messages on /t (recorded as received): <last reason>"``."""
        d = self.malformed.topics[topic]
        return (f"{d.count} malformed message{'s' if d.count != 1 else ''} on {topic} "
                f"(recorded as received): {d.reason}")

    def _derive(self, topic: str, data: bytes) -> list[tuple[str, str, int, bytes]]:
        """The scene messages derived from ``data`` ([] if its truth cannot be read)."""
        if self.scene is None:
            return []
        try:
            out = list(self.scene.on_message(topic, data))
            why = next((w for d in out if (w := self._insane(d[2])) is not None), None)
        except (ValueError, struct.error) as exc:  # a malformed truth message's bytes
            why = str(exc)
        if why is not None:
            self.malformed.drop(topic, f"no scene derived: {why}")
            return []
        return out

    @classmethod
    def open(cls, args: argparse.Namespace) -> Recording:
        """The recording of a parsed command line (:func:`parse_recorder_args`); opens the
        bag (raises ``LarConfigError`` for a bad topic selection, ``BagError``)."""
        selection = TopicFilter.from_args(args.topics)
        meta_file = getattr(args, "metadata", None)
        metadata = json.loads(Path(meta_file).read_text()) if meta_file else None
        writer = BagWriter(args.out, storage=StorageFormat(args.storage),
                           flush_period_s=getattr(args, "flush_period", 1.0),
                           metadata=metadata).open()
        return cls(writer, selection, StampPolicy(args.stamp),
                   winches=getattr(args, "winch_positions", None))

    def write_stats(self, path: Path, bag: Path) -> None:
        """Write the message counts as JSON (``--stats``)."""
        path.write_text(json.dumps({"bag": str(bag), "messages": self.writer.counts,
                                    "total": self.writer.message_count,
                                    "malformed": self.malformed.counts()}))

    def add_topic(self, topic: str, msgtype: str, offered: Sequence[object]) -> None:
        """Open the bag connection of ``topic`` with the publishers' ``offered`` QoS."""
        self.writer.add_topic(topic, msgtype, list(offered))
        if has_header(msgtype):
            self._header_types.add(msgtype)

    @property
    def held(self) -> int:
        """Messages waiting for their stamp."""
        return len(self._held) + len(self._held_src)

    def on_message(self, topic: str, msgtype: str, data: bytes, receive_ns: int,
                   source_ns: int | None = None) -> None:
        """Stamp and write (or hold) one serialized message received at ``receive_ns``
        [ns, wall], sent at ``source_ns`` [ns, the publisher's wall clock; optional]."""
        for d_topic, d_type, t_ns, d in self._derive(topic, data):
            if (d_topic, d_type) not in self._derived:
                self.writer.add_topic(d_topic, d_type, [])
                self._derived.add((d_topic, d_type))
            self.writer.write(d_topic, d_type, t_ns, d)
        if self._use_header:
            self._on_message_header(topic, msgtype, data, receive_ns, source_ns)
            return
        if topic == CLOCK and self._sane(topic, c_ns := clock_cdr_ns(data)):
            self.stamper.on_clock(c_ns)
        t_ns = self.stamper.stamp(receive_ns)
        if t_ns is None:
            self._held.append((topic, msgtype, receive_ns, data))
            return
        if self._held:
            self.release_held()
        self.writer.write(topic, msgtype, t_ns, data)

    def _on_message_header(self, topic: str, msgtype: str, data: bytes, receive_ns: int,
                           source_ns: int | None) -> None:
        """``StampPolicy.HEADER`` (:mod:`lar_sim_node.io.recorder`): a header stamp, the
        ``/clock`` value, or -- for other header-less messages that carry their send
        time -- the last ``/clock`` *sent* before them (held until a later ``/clock``
        arrived, so the stamp does not depend on the order the recorder takes its
        topics in); without a send time, the latest sim time known."""
        if msgtype in self._header_types or topic == CLOCK:
            t_ns = header_stamp_ns(data) if topic != CLOCK else clock_cdr_ns(data)
            if not self._sane(topic, t_ns):  # recorded all the same, at the sim time known
                self.writer.write(topic, msgtype, self.stamper.sim_ns or 0, data)
                return
            self.stamper.on_clock(t_ns)
            if topic == CLOCK and source_ns is not None:
                self._clock_src.append(source_ns)
                self._clock_sim.append(t_ns)
                if len(self._clock_src) > _PRUNE_AT:
                    self._prune_clock()
            self.writer.write(topic, msgtype, t_ns, data)
            if self._held:
                self.release_held()
            if self._held_src and topic == CLOCK:
                self._release_by_source()
            return
        if source_ns is not None:
            self._held_src.append((source_ns, topic, msgtype, receive_ns, data))
            self._release_by_source()
            return
        t_ns = self.stamper.stamp(receive_ns)
        if t_ns is None:
            self._held.append((topic, msgtype, receive_ns, data))
        else:
            self.writer.write(topic, msgtype, t_ns, data)

    def _release_by_source(self, *, final: bool = False) -> None:
        """Write the held header-less messages sent before the newest ``/clock`` (all of
        them if ``final``) at the sim time of the last ``/clock`` sent before each."""
        newest = self._clock_src[-1] if self._clock_src else None
        keep = []
        for item in self._held_src:
            src, topic, msgtype, receive_ns, data = item
            if not final and (newest is None or src >= newest):
                keep.append(item)
                continue
            i = bisect.bisect_right(self._clock_src, src) - 1
            if self._clock_sim:
                t_ns = self._clock_sim[max(i, 0)]
            else:
                t = self.stamper.stamp(receive_ns)
                t_ns = self._undecided_stamp(receive_ns) if t is None else t
            self.writer.write(topic, msgtype, t_ns, data)
        self._held_src = keep

    def _prune_clock(self) -> None:
        """Drop the ``/clock`` send times older than :data:`CLOCK_KEEP_NS` before the
        newest one (never one a held message still needs, never the newest)."""
        oldest_held = min((item[0] for item in self._held_src), default=None)
        cut = bisect.bisect_left(self._clock_src, self._clock_src[-1] - CLOCK_KEEP_NS)
        if oldest_held is not None:
            cut = min(cut, bisect.bisect_right(self._clock_src, oldest_held) - 1)
        cut = max(0, min(cut, len(self._clock_src) - 1))
        del self._clock_src[:cut]
        del self._clock_sim[:cut]

    def release_held(self) -> None:
        """Write the held messages (if still undecided: their receive time, or 0 in sim
        time, so a sim-time bag never holds a wall-clock stamp)."""
        held, self._held = self._held, []
        for topic, msgtype, receive_ns, data in held:
            t_ns = self.stamper.stamp(receive_ns)
            self.writer.write(topic, msgtype,
                              self._undecided_stamp(receive_ns) if t_ns is None else t_ns, data)

    def _undecided_stamp(self, receive_ns: int) -> int:
        """Stamp of a message still held when the bag closes: in sim time (HEADER/SIM: no
        ``/clock`` came at all) the start of sim time, 0; else the receive time."""
        return 0 if self.stamper.mode is StampPolicy.SIM else receive_ns

    def housekeeping(self, now_ns: int) -> None:
        """Periodic: release held messages once a stamp is decided, flush when due."""
        if self._held and self.stamper.stamp(now_ns) is not None:
            self.release_held()
        if self.writer.is_open:
            self.writer.flush_if_due()

    def finish(self, *, flush_held: bool = True) -> None:
        """Write held messages (unless ``flush_held`` is false) and close the bag."""
        if self._held and flush_held:
            self.release_held()
        if self._held_src and flush_held:
            self._release_by_source(final=True)
        self.writer.close()


def ready_topics(selection: TopicFilter, roles: Collection[str],
                 wait_publishers: Sequence[str] = ()) -> set[str]:
    """Topics that need a matched publisher before the recorder is ready: the selected
    table topics whose publisher role is among ``roles``, plus ``wait_publishers``."""
    return set(wait_publishers) | {
        name for name, _ in selection.known_topics()
        if name in TOPIC_BY_NAME and TOPIC_BY_NAME[name].publisher in roles}


def parse_recorder_args(argv: Sequence[str]) -> argparse.Namespace:
    """The command line of ``lar-recorder-node`` (as built by
    :func:`~lar_sim_node.io.recorder.recorder_command`), ROS arguments removed."""
    p = argparse.ArgumentParser(prog="lar-recorder-node",
                                description="Record the selected topics into a rosbag2 bag.")
    p.add_argument("out", type=Path, help="new bag folder")
    p.add_argument("--topics", nargs="+",
                   help="names or patterns (default /lar/* /clock /diagnostics)")
    p.add_argument("--storage", choices=[s.value for s in StorageFormat], default="mcap")
    p.add_argument("--duration", type=float, default=None, help="stop after S seconds (wall)")
    p.add_argument("--stamp", choices=[s.value for s in StampPolicy], default="auto")
    p.add_argument("--stats", type=Path, default=None, help="write JSON counts here on exit")
    p.add_argument("--flush-period", type=float, default=1.0, metavar="S",
                   help="flush to disk at least every S s (a killed recorder loses at most S s)")
    p.add_argument("--wait-publishers", nargs="+", default=[], metavar="T",
                   help="announce readiness only once these topics have a matched publisher")
    p.add_argument("--metadata", type=Path, default=None, metavar="JSON",
                   help="store these named string maps ({name: {key: value}}) in the bag "
                        "(MCAP metadata records and metadata.yaml custom_data)")
    p.add_argument("--winch-positions", nargs="+", type=float, default=None, metavar="M",
                   help="winch positions x y z ... [m] for the derived /lar/scene/markers")
    p.add_argument("--node-name", default="lar_recorder")
    return p.parse_args(argv)
