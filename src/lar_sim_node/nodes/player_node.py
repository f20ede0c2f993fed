"""Player node: republish a bag's serialized messages with the recorded timing.

Thin rclpy shell over :mod:`lar_sim_node.io.player` (selection, schedule, clock). One
publisher per topic with the recorded type; reliable, keep-last 1000, transient-local
only if every recorded publisher offered it. ``--clock`` makes the player the ``/clock``
master (bag time). At the end it waits (≤ 5 s) until reliable subscribers acknowledged
every message, so a recorder listening to the player loses nothing.

Run: ``lar-player-node BAG [--rate R] [--start-offset S] [--topics T ...] [--clock]
[--wait-for-subscribers S] [--wait-for-ready ROLE ...]`` (or ``lar play``).
``--wait-for-ready recorder`` also waits for a recorder's readiness message (it saw the
player's publishers), so not even the first message needs a reliability repair.
"""

from __future__ import annotations

import argparse
import importlib
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import rclpy
from rclpy.duration import Duration
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import String

from lar_msgs.ros.qos import to_rclpy
from lar_msgs.topics import CLOCK, GRAPH_READY
from lar_sim_node.errors import LarError
from lar_sim_node.io.bag import bag_offered_qos, bag_topics
from lar_sim_node.io.player import PlaybackOptions, clock_cdr, schedule

__all__ = ["PlayerNode", "main"]


def _msg_class(msgtype: str) -> Any:
    pkg, kind, name = msgtype.split("/")
    return getattr(importlib.import_module(f"{pkg}.{kind}"), name)


class PlayerNode(Node):
    """Publishers for the bag's topics; :meth:`play` sends the schedule."""

    def __init__(self, bag: Path, options: PlaybackOptions, node_name: str = "lar_player") -> None:
        super().__init__(node_name)
        self.bag = bag
        self.options = options
        types = bag_topics(bag)
        offered = bag_offered_qos(bag)
        wanted = options.topics if options.topics is not None else tuple(types)
        self.pubs: dict[str, Any] = {}
        for topic in wanted:
            if options.clock and topic == CLOCK:
                continue
            latched = bool(offered.get(topic)) and all(
                q.durability.name == "TRANSIENT_LOCAL" for q in offered[topic]
            )
            qos = QoSProfile(
                history=HistoryPolicy.KEEP_LAST,
                depth=1000,
                reliability=ReliabilityPolicy.RELIABLE,
                durability=DurabilityPolicy.TRANSIENT_LOCAL
                if latched
                else DurabilityPolicy.VOLATILE,
            )
            try:
                cls = _msg_class(types[topic])
            except (ImportError, AttributeError, ValueError):
                self.get_logger().warning(f"skipping {topic}: type {types[topic]} not installed")
                continue
            self.pubs[topic] = self.create_publisher(cls, topic, qos)
        self.clock_pub = None
        if options.clock:
            from rosgraph_msgs.msg import Clock

            self.clock_pub = self.create_publisher(Clock, CLOCK, QoSProfile(depth=100))
        self.published = 0
        self.elapsed = 0.0

    def wait_for_subscribers(
        self, timeout_s: float, executor: SingleThreadedExecutor, roles: Sequence[str] = ()
    ) -> bool:
        """Spin until every publisher has a matched subscription and every role in
        ``roles`` announced itself on ``/lar/graph/ready`` (or the timeout)."""
        ready: set[str] = set()
        sub = None
        if roles:
            sub = self.create_subscription(
                String, GRAPH_READY, lambda m: ready.add(m.data), to_rclpy("latched")
            )
        deadline = time.monotonic() + timeout_s
        pubs = [*self.pubs.values(), *([self.clock_pub] if self.clock_pub else [])]
        ok = False
        while time.monotonic() < deadline and rclpy.ok():
            if all(p.get_subscription_count() > 0 for p in pubs) and set(roles) <= ready:
                ok = True
                break
            executor.spin_once(timeout_sec=0.01)
        if sub is not None:
            self.destroy_subscription(sub)
        return ok

    def play(self) -> int:
        """Publish every scheduled message at its time; returns the number published.

        ``self.elapsed`` is then the wall time from the first to the last message [s].
        """
        start = time.perf_counter()
        min_clock_dt = 1.0 / self.options.clock_hz
        last_clock = -1.0
        for item in schedule(self.bag, self.options):
            if not rclpy.ok():
                break
            delay = start + item.wall_offset - time.perf_counter()
            if delay > 0:
                time.sleep(delay)
            if self.clock_pub is not None and item.wall_offset - last_clock >= min_clock_dt:
                self.clock_pub.publish(clock_cdr(item.message.t_ns))
                last_clock = item.wall_offset
            pub = self.pubs.get(item.message.topic)
            if pub is not None:
                pub.publish(item.message.data)
                self.published += 1
            self.elapsed = time.perf_counter() - start
        for pub in [*self.pubs.values(), *([self.clock_pub] if self.clock_pub else [])]:
            if rclpy.ok():
                pub.wait_for_all_acked(Duration(seconds=5.0))
        return self.published


def _parse(argv: Sequence[str]) -> argparse.Namespace:
    p = argparse.ArgumentParser(prog="lar-player-node", description=__doc__.splitlines()[0])
    p.add_argument("bag", type=Path)
    p.add_argument("--rate", type=float, default=1.0)
    p.add_argument("--start-offset", type=float, default=0.0)
    p.add_argument("--topics", nargs="+", default=None)
    p.add_argument("--clock", action="store_true")
    p.add_argument("--clock-hz", type=float, default=1000.0)
    p.add_argument("--wait-for-subscribers", type=float, default=0.0, metavar="S")
    p.add_argument("--wait-for-ready", nargs="+", default=[], metavar="ROLE")
    p.add_argument("--node-name", default="lar_player")
    return p.parse_args(argv)


def run(args: argparse.Namespace, ros_args: Sequence[str] | None = None) -> int:
    """Play the bag once; returns the exit status."""
    options = PlaybackOptions(
        rate=args.rate,
        start_offset=args.start_offset,
        topics=tuple(args.topics) if args.topics else None,
        clock=args.clock,
        clock_hz=args.clock_hz,
    )
    next(iter(schedule(args.bag, options)), None)  # validate bag and topics before ROS starts
    rclpy.init(args=list(ros_args) if ros_args else None)
    node: PlayerNode | None = None
    try:
        node = PlayerNode(args.bag, options, args.node_name)
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        roles = getattr(args, "wait_for_ready", None) or ()
        timeout = args.wait_for_subscribers or (20.0 if roles else 0.0)
        if timeout > 0 and not node.wait_for_subscribers(timeout, executor, roles):
            node.get_logger().warning("not every topic has a subscriber; playing anyway")
        n = node.play()
        print(f"published {n} messages from {args.bag} in {node.elapsed:.3f} s", flush=True)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except Exception:  # a signal during start-up invalidates the context mid-call
        if rclpy.ok():
            raise
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Console script ``lar-player-node``."""
    from rclpy.utilities import remove_ros_args

    raw = list(sys.argv[1:] if argv is None else argv)
    args = _parse(remove_ros_args(["prog", *raw])[1:])
    try:
        return run(args, ["prog", *raw])
    except LarError as exc:
        print(f"lar-player-node: error: {exc}", file=sys.stderr)
        return 2 if isinstance(exc, ValueError) else 1


if __name__ == "__main__":
    sys.exit(main())
