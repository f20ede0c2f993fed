"""Recorder node: raw subscriptions to the selected topics, written into a rosbag2 bag.

Thin rclpy shell over :mod:`lar_sim_node.io.recorder` (selection, stamping) and
:class:`lar_sim_node.io.bag.BagWriter` (storage). Subscribes at start-up to every selected
row of the ``lar_msgs`` topic table (so nothing published after the graph's readiness
handshake is missed), then every ``discovery_period`` to any other matching topic the
graph shows. Subscriptions are reliable (best effort only if every publisher is best
effort), volatile, keep-last 1000. SIGINT/SIGTERM or ``--duration`` finalise the bag.

Run: ``lar-recorder-node OUT [--topics T ...] [--storage mcap|sqlite3] [--duration S]``
(or ``lar record``). The launcher builds this command line with
:func:`lar_sim_node.recorder.recorder_command`.
"""

from __future__ import annotations

import argparse
import importlib
import json
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import (
    DurabilityPolicy,
    HistoryPolicy,
    QoSProfile,
    ReliabilityPolicy,
)
from rclpy.task import Future
from std_msgs.msg import String

from lar_msgs.ros.qos import to_rclpy
from lar_msgs.topics import CLOCK, GRAPH_READY, TOPIC_BY_NAME
from lar_sim_node.errors import LarError
from lar_sim_node.io.bag import BagError, BagWriter, StorageFormat
from lar_sim_node.io.recorder import (
    Stamper,
    StampPolicy,
    TopicFilter,
    has_header,
    header_stamp_ns,
)

__all__ = ["RecorderNode", "main"]

_DEPTH = 1000
_DRAIN_MAX = 200  # messages taken per callback before other topics and timers get a turn


def _msg_class(msgtype: str) -> Any:
    pkg, kind, name = msgtype.split("/")
    return getattr(importlib.import_module(f"{pkg}.{kind}"), name)


def _rosbags_qos(profile: QoSProfile) -> Any:
    """rclpy QoS profile → rosbags ``Qos`` (for the bag's offered_qos_profiles)."""
    from rosbags.interfaces import (
        Qos,
        QosDurability,
        QosHistory,
        QosLiveliness,
        QosReliability,
        QosTime,
    )

    def t(d: Any) -> QosTime:
        ns = int(d.nanoseconds)
        if ns >= 2**63 - 1 or ns < 0:  # infinite
            return QosTime(0x7FFFFFFF, 0xFFFFFFFF)
        return QosTime(ns // 1_000_000_000, ns % 1_000_000_000)

    return Qos(
        QosHistory(int(profile.history)),
        int(profile.depth),
        QosReliability(int(profile.reliability)),
        QosDurability(int(profile.durability)),
        t(profile.deadline),
        t(profile.lifespan),
        QosLiveliness(int(profile.liveliness)),
        t(profile.liveliness_lease_duration),
        bool(profile.avoid_ros_namespace_conventions),
    )


class RecorderNode(Node):
    """Record serialized messages of the selected topics into ``writer``.

    Parameters
    ----------
    writer : BagWriter
        Open bag writer.
    selection : TopicFilter
        Topics to record.
    stamp : StampPolicy
        Log-time policy (see :mod:`lar_sim_node.io.recorder`).
    wait_publishers : sequence of str
        Topics that must each have a matched publisher (seen from the recorder's side)
        before the node announces ``"recorder"`` on ``/lar/graph/ready``.
    discovery_period : float
        Seconds between graph queries for new topics [s].

    Notes
    -----
    Readiness (the graph handshake of :mod:`lar_msgs.ros.node`): the ROS parameter
    ``graph_roles`` lists the roles present; every selected table topic whose publisher
    role is present, plus ``wait_publishers``, must have a matched publisher before the
    recorder says it is ready. Without either, it is ready once subscribed. A publisher
    that waits for this message loses nothing: both sides of the match exist.
    """

    def __init__(
        self,
        writer: BagWriter,
        selection: TopicFilter,
        stamp: StampPolicy = StampPolicy.AUTO,
        *,
        node_name: str = "lar_recorder",
        wait_publishers: Sequence[str] = (),
        discovery_period: float = 0.25,
    ) -> None:
        super().__init__(node_name, start_parameter_services=False)
        self.writer = writer
        self.selection = selection
        self.stamper = Stamper(stamp, clock_recorded=selection.matches(CLOCK))
        self._use_header = stamp is StampPolicy.HEADER
        self._header_types: set[str] = set()
        self._subs: dict[tuple[str, str], Any] = {}
        self._held: list[tuple[str, str, int, bytes]] = []
        self.error: LarError | None = None
        self._ready_pub = self.create_publisher(String, GRAPH_READY, to_rclpy("latched"))
        for name, msgtype in selection.known_topics():
            self._subscribe(name, msgtype)
        self.discover()
        self.create_timer(discovery_period, self.discover)
        self.create_timer(0.25, self._housekeeping)
        roles = set(self.declare_parameter("graph_roles", [""]).value or []) - {""}
        self._ready_topics = set(wait_publishers) | {
            name
            for name, _ in selection.known_topics()
            if name in TOPIC_BY_NAME and TOPIC_BY_NAME[name].publisher in roles
        }
        self.ready = False
        self._ready_timer = self.create_timer(0.02, self._check_ready)
        self._check_ready()

    def _check_ready(self) -> None:
        """Announce readiness once every required topic has a matched publisher."""
        if self.ready:
            return
        for topic in self._ready_topics:
            subs = [s for (t, _), s in self._subs.items() if t == topic and s is not None]
            if not any(s.get_publisher_count() > 0 for s in subs):
                if not subs and self.selection.matches(topic):
                    self.discover()
                return
        self.ready = True
        self._ready_timer.cancel()
        self._ready_pub.publish(String(data="recorder"))
        self.get_logger().info("ready: recording")

    def discover(self) -> None:
        """Subscribe to every matching topic of the graph not yet recorded."""
        for name, types in self.get_topic_names_and_types():
            if self.selection.matches(name):
                for msgtype in types:
                    if (name, msgtype) not in self._subs:
                        self._subscribe(name, msgtype)

    def _subscribe(self, topic: str, msgtype: str) -> None:
        try:
            cls = _msg_class(msgtype)
        except (ImportError, AttributeError, ValueError):
            self.get_logger().warning(
                f"cannot record {topic}: message type {msgtype} not installed"
            )
            self._subs[(topic, msgtype)] = None
            return
        infos = self.get_publishers_info_by_topic(topic)
        offered = [i.qos_profile for i in infos if i.topic_type == msgtype]
        best_effort = bool(offered) and all(
            q.reliability == ReliabilityPolicy.BEST_EFFORT for q in offered
        )
        qos = QoSProfile(
            history=HistoryPolicy.KEEP_ALL,  # the reader cache must not drop the oldest
            depth=_DEPTH,
            reliability=ReliabilityPolicy.BEST_EFFORT
            if best_effort
            else ReliabilityPolicy.RELIABLE,
            durability=DurabilityPolicy.VOLATILE,
        )
        try:
            self.writer.add_topic(topic, msgtype, [_rosbags_qos(q) for q in offered])
        except BagError as exc:
            self._fail(exc)
            return

        sub: Any = None

        def callback(data: bytes) -> None:
            self._on_message(topic, msgtype, data)
            # Drain what else is queued on this subscription: the executor rebuilds its
            # wait set for every callback, which costs far more than taking a message.
            for _ in range(_DRAIN_MAX):
                with sub.handle:
                    taken = sub.handle.take_message(sub.msg_type, True)
                if taken is None:
                    return
                self._on_message(topic, msgtype, taken[0])

        if has_header(msgtype):
            self._header_types.add(msgtype)
        sub = self.create_subscription(cls, topic, callback, qos, raw=True)
        self._subs[(topic, msgtype)] = sub

    def _on_message(self, topic: str, msgtype: str, data: bytes) -> None:
        if self.error is not None:
            return
        receive_ns = time.time_ns()
        if topic == CLOCK:
            self._on_clock(data)
        if self._use_header and msgtype in self._header_types:
            self._write(topic, msgtype, header_stamp_ns(data), data)
            return
        t_ns = self.stamper.stamp(receive_ns)
        if t_ns is None:
            self._held.append((topic, msgtype, receive_ns, data))
            return
        if self._held:
            self._release_held()
        self._write(topic, msgtype, t_ns, data)

    def _on_clock(self, data: bytes) -> None:
        # rosgraph_msgs/Clock CDR: 4-byte encapsulation header, int32 sec, uint32 nanosec
        sec = int.from_bytes(data[4:8], "little", signed=True)
        nsec = int.from_bytes(data[8:12], "little")
        self.stamper.on_clock(sec * 1_000_000_000 + nsec)

    def _release_held(self) -> None:
        held, self._held = self._held, []
        for topic, msgtype, receive_ns, data in held:
            t_ns = self.stamper.stamp(receive_ns)
            self._write(topic, msgtype, receive_ns if t_ns is None else t_ns, data)

    def _write(self, topic: str, msgtype: str, t_ns: int, data: bytes) -> None:
        try:
            self.writer.write(topic, msgtype, t_ns, data)
        except BagError as exc:
            self._fail(exc)

    def _housekeeping(self) -> None:
        if self.stamper.undecided and self.count_publishers(CLOCK) > 0:
            self.stamper.keep_waiting()
        # held messages go out once /clock arrived or AUTO gave up waiting for it
        if self._held and self.stamper.stamp(time.time_ns()) is not None:
            self._release_held()
        if self.error is None and self.writer.is_open:
            try:
                self.writer.flush_if_due()
            except BagError as exc:
                self._fail(exc)

    def _fail(self, exc: LarError) -> None:
        self.error = exc
        self.get_logger().error(str(exc))
        raise SystemExit(1)

    def finish(self) -> None:
        """Write held messages and finalise the bag."""
        if self._held and self.error is None:
            self._release_held()
        self.writer.close()


def _parse(argv: Sequence[str]) -> argparse.Namespace:
    p = argparse.ArgumentParser(prog="lar-recorder-node", description=__doc__.splitlines()[0])
    p.add_argument("out", type=Path, help="new bag folder")
    p.add_argument(
        "--topics", nargs="+", help="names or patterns (default /lar/* /clock /diagnostics)"
    )
    p.add_argument("--storage", choices=[s.value for s in StorageFormat], default="mcap")
    p.add_argument("--duration", type=float, default=None, help="stop after S seconds (wall)")
    p.add_argument("--stamp", choices=[s.value for s in StampPolicy], default="auto")
    p.add_argument("--stats", type=Path, default=None, help="write JSON counts here on exit")
    p.add_argument(
        "--flush-period",
        type=float,
        default=1.0,
        metavar="S",
        help="flush to disk at least every S s (a killed recorder loses at most S s)",
    )
    p.add_argument(
        "--wait-publishers",
        nargs="+",
        default=[],
        metavar="T",
        help="announce readiness only once these topics have a matched publisher",
    )
    p.add_argument("--node-name", default="lar_recorder")
    return p.parse_args(argv)


def run(args: argparse.Namespace, ros_args: Sequence[str] | None = None) -> int:
    """Record until SIGINT/SIGTERM or ``--duration``; returns the exit status."""
    selection = TopicFilter.from_args(args.topics)
    flush = getattr(args, "flush_period", 1.0)
    writer = BagWriter(args.out, storage=StorageFormat(args.storage), flush_period_s=flush).open()
    status = 0
    node: RecorderNode | None = None
    rclpy.init(args=list(ros_args) if ros_args else None)
    try:
        node = RecorderNode(
            writer,
            selection,
            StampPolicy(args.stamp),
            node_name=args.node_name,
            wait_publishers=getattr(args, "wait_publishers", None) or (),
        )
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        done = Future()
        if args.duration is not None:
            node.create_timer(args.duration, lambda: done.set_result(True))
        # spin_until_future_complete keeps one wait set; spin_once per message costs
        # several times more per callback (measured: Fast DDS on loopback)
        executor.spin_until_future_complete(done)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except Exception:  # a signal during start-up invalidates the context mid-call
        if rclpy.ok():
            raise
    except SystemExit as exc:
        status = int(exc.code or 0)
    finally:
        if node is not None:
            try:
                node.finish()
            except BagError as exc:
                print(f"lar-recorder-node: error: {exc}", file=sys.stderr)
                status = 1
            if node.error is not None:
                print(f"lar-recorder-node: error: {node.error}", file=sys.stderr)
                status = 1
            node.destroy_node()
        else:
            writer.close()
        rclpy.try_shutdown()
    if args.stats is not None:
        args.stats.write_text(
            json.dumps(
                {"bag": str(args.out), "messages": writer.counts, "total": writer.message_count}
            )
        )
    return status


def main(argv: Sequence[str] | None = None) -> int:
    """Console script ``lar-recorder-node``."""
    from rclpy.utilities import remove_ros_args

    raw = list(sys.argv[1:] if argv is None else argv)
    args = _parse(remove_ros_args(["prog", *raw])[1:])
    try:
        return run(args, ["prog", *raw])
    except LarError as exc:
        print(f"lar-recorder-node: error: {exc}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
