"""Recorder node: raw subscriptions to the selected topics, written into a rosbag2 bag.

Thin rclpy shell over :class:`lar_sim_node.io.recording.Recording`. Subscribes at
start-up to every selected row of the topic table, then to any other matching topic the
graph shows (:func:`lar_sim_node.ros.qos.recording_qos`). SIGINT/SIGTERM or
``--duration`` finalise the bag. Run: ``lar-recorder-node OUT [--topics T ...]`` or
``lar record`` (command line: :func:`lar_sim_node.io.recorder.recorder_command`).
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence
from typing import Any

from rclpy.task import Future

from lar_msgs import convert as cv
from lar_msgs.ros.node import GraphNode, run_node
from lar_msgs.topics import CLOCK
from lar_sim_node.errors import LarError
from lar_sim_node.io.bag import BagError
from lar_sim_node.io.recording import Recording, parse_recorder_args, ready_topics
from lar_sim_node.ros.qos import recording_qos, to_rosbags
from lar_sim_node.ros.raw import draining_subscription
from lar_sim_node.ros.run import error_line, run_cli

__all__ = ["RecorderNode", "main", "run"]

class RecorderNode(GraphNode):
    """Record the selected topics into ``rec``; ready (:mod:`lar_msgs.ros.node`) once the
    topics of :func:`~lar_sim_node.io.recording.ready_topics` have a matched publisher.
    ``duration`` [s, wall] ends the spin; ``discovery_period`` [s]: graph queries."""

    def __init__(self, rec: Recording, *, node_name: str = "lar_recorder",
                 wait_publishers: Sequence[str] = (), discovery_period: float = 0.25,
                 duration: float | None = None) -> None:
        super().__init__("recorder", node_name, start_parameter_services=False)
        self.rec = rec
        self._subs: dict[tuple[str, str], Any] = {}
        self.error: LarError | None = None
        self.exit_code = 0
        for name, msgtype in rec.selection.known_topics():
            self._subscribe(name, msgtype)
        self.discover()
        self.wall_timer(discovery_period, self.discover)
        self.wall_timer(0.25, self._housekeeping)
        roles = set(self.declare_parameter("graph_roles", [""]).value or []) - {""}
        self._ready_topics = ready_topics(rec.selection, roles, wait_publishers)
        self._done = Future()
        if duration is not None:
            self.wall_timer(duration, lambda: self._done.set_result(True))
        self._ready_timer = self.wall_timer(0.02, self._check_ready)
        self._check_ready()

    def spin(self, executor: Any) -> None:
        """One wait set until the end (spin_once per message costs several times more)."""
        executor.spin_until_future_complete(self._done)

    def _check_ready(self) -> None:
        """Announce readiness once every required topic has a matched publisher."""
        if self.ready:
            return
        for topic in self._ready_topics:
            subs = [s for (t, _), s in self._subs.items() if t == topic and s is not None]
            if not any(s.get_publisher_count() > 0 for s in subs):
                if not subs and self.rec.selection.matches(topic):
                    self.discover()
                return
        self._ready_timer.cancel()
        self.announce_ready("recording")

    def discover(self) -> None:
        """Subscribe to every matching topic of the graph not yet recorded."""
        for name, types in self.get_topic_names_and_types():
            for msgtype in types if self.rec.selection.matches(name) else ():
                if (name, msgtype) not in self._subs:
                    self._subscribe(name, msgtype)

    def _subscribe(self, topic: str, msgtype: str) -> None:
        try:
            cls = cv.msg_class(msgtype)  # refuses types outside the allowed ROS packages
        except (ImportError, AttributeError, ValueError) as exc:
            self.get_logger().warning(f"cannot record {topic}: {exc}")
            self._subs[(topic, msgtype)] = None
            return
        offered = [i.qos_profile for i in self.get_publishers_info_by_topic(topic)
                   if i.topic_type == msgtype]
        self._guard(self.rec.add_topic, topic, msgtype, [to_rosbags(q) for q in offered])
        self._subs[(topic, msgtype)] = draining_subscription(
            self, cls, topic, recording_qos(offered),
            lambda d, src: self._write(topic, msgtype, d, src), with_source_time=True)

    def _write(self, topic: str, msgtype: str, data: bytes, source_ns: int) -> None:
        if self.error is None:
            self._guard(self.rec.on_message, topic, msgtype, data, time.time_ns(), source_ns)

    def _housekeeping(self) -> None:
        if self.rec.stamper.undecided and self.count_publishers(CLOCK) > 0:
            self.rec.stamper.keep_waiting()
        if self.error is None:
            self._guard(self.rec.housekeeping, time.time_ns())
        for topic in [t for t in self.rec.malformed.topics if self.rec.malformed.due(t)]:
            self.get_logger().warning(self.rec.malformed_line(topic))  # at most 1/s each

    def _guard(self, fn: Any, *args: Any) -> None:
        """Call ``fn``; a bag error ends the node (exit 1)."""
        try:
            fn(*args)
        except BagError as exc:
            self.error, self.exit_code = exc, 1
            self.get_logger().error(str(exc))
            raise SystemExit(1) from None

    def close(self) -> None:
        """Write held messages and finalise the bag (an error: one line on stderr)."""
        try:
            self.rec.finish(flush_held=self.error is None)
        except BagError as exc:
            self.error = self.error or exc
        if self.error is not None:
            error_line("lar-recorder-node", self.error)
            self.exit_code = 1


def run(args: argparse.Namespace, ros_args: Sequence[str] | None = None) -> int:
    """Record until SIGINT/SIGTERM or ``--duration``; returns the exit status."""
    rec = Recording.open(args)
    try:
        status = run_node(lambda: RecorderNode(
            rec, node_name=args.node_name, duration=args.duration,
            wait_publishers=getattr(args, "wait_publishers", None) or ()),
            list(ros_args) if ros_args else None)
    finally:
        rec.writer.close()  # idempotent: the node finalised it unless it failed to start
    if args.stats is not None:
        rec.write_stats(args.stats, args.out)
    return status


def main(argv: Sequence[str] | None = None) -> int:
    """Console script ``lar-recorder-node``."""
    return run_cli("lar-recorder-node", argv, parse_recorder_args, run)


if __name__ == "__main__":
    sys.exit(main())
