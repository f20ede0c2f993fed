"""Player node: republish a bag's serialized messages with the recorded timing.

Thin rclpy shell over :mod:`lar_sim_node.io.player` (selection, schedule, clock). One
publisher per topic with the recorded type (:func:`lar_sim_node.ros.qos.replay_qos`:
transient-local only if every recorded publisher offered it). ``--clock`` makes the
player the ``/clock`` master (bag time). At the end it waits (≤ 5 s) until reliable
subscribers acknowledged every message, so a recorder listening loses nothing.

Run: ``lar-player-node BAG [--rate R] [--start-offset S] [--topics T ...] [--clock]
[--wait-for-subscribers S] [--wait-for-ready ROLE ...]`` (or ``lar play``).
``--wait-for-ready recorder`` also waits for a recorder's readiness message (it saw the
player's publishers), so not even the first message needs a reliability repair.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import rclpy
from rclpy.duration import Duration
from rclpy.qos import QoSProfile

from lar_msgs import convert as cv
from lar_msgs.ros.node import GraphNode, run_node
from lar_msgs.topics import CLOCK
from lar_sim_node.io.bag import bag_offered_qos, bag_topics
from lar_sim_node.io.player import (
    PlaybackOptions,
    clock_cdr,
    parse_player_args,
    playback_options,
    schedule,
)
from lar_sim_node.ros.qos import replay_qos
from lar_sim_node.ros.run import run_cli

__all__ = ["PlayerNode", "main", "run"]


class PlayerNode(GraphNode):
    """Publishers for the bag's topics; :meth:`spin` waits for the subscribers (up to
    ``wait_s`` [s] of wall time, and for the ready message of every role in ``roles``),
    then sends the schedule."""

    def __init__(self, bag: Path, options: PlaybackOptions, node_name: str = "lar_player", *,
                 wait_s: float = 0.0, roles: Sequence[str] = ()) -> None:
        super().__init__("player", node_name)
        self.bag, self.options = bag, options
        self.wait_s, self.roles = wait_s, tuple(roles)
        types, offered = bag_topics(bag), bag_offered_qos(bag)
        self.pubs: dict[str, Any] = {}
        for topic in options.topics if options.topics is not None else tuple(types):
            if options.clock and topic == CLOCK:
                continue
            latched = bool(offered.get(topic)) and all(
                q.durability.name == "TRANSIENT_LOCAL" for q in offered[topic])
            try:
                cls = cv.msg_class(types[topic])
            except (ImportError, AttributeError, ValueError):
                self.get_logger().warning(f"skipping {topic}: type {types[topic]} not installed")
                continue
            self.pubs[topic] = self.create_publisher(cls, topic, replay_qos(latched))
        self.clock_pub = (self.create_publisher(cv.msg_class("rosgraph_msgs/msg/Clock"), CLOCK,
                                                QoSProfile(depth=100)) if options.clock else None)
        self.published, self.elapsed = 0, 0.0
        self.done = self.stopped = False  # stopped: Ctrl-C / SIGTERM before the end

    def _all_pubs(self) -> list[Any]:
        return [*self.pubs.values(), *([self.clock_pub] if self.clock_pub else [])]

    def spin(self, executor: Any) -> None:
        """Wait for the subscribers (if asked), then :meth:`play`."""
        timeout = self.wait_s or (20.0 if self.roles else 0.0)
        if timeout > 0 and not self.wait_for_subscribers(timeout, executor):
            self.get_logger().warning("not every topic has a subscriber; playing anyway")
        self.play()

    def wait_for_subscribers(self, timeout_s: float, executor: Any) -> bool:
        """Spin until every publisher has a matched subscription and every role in
        ``roles`` announced itself on ``/lar/graph/ready`` (or the timeout)."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline and rclpy.ok():
            if all(p.get_subscription_count() > 0 for p in self._all_pubs()) and \
                    set(self.roles) <= self.peers_ready:
                return True
            executor.spin_once(timeout_sec=0.01)
        return False

    def play(self) -> int:
        """Publish every scheduled message at its time; returns the number published.

        ``self.elapsed`` is then the wall time from the first to the last message [s].
        """
        start = time.perf_counter()
        min_clock_dt = 1.0 / self.options.clock_hz
        last_clock = -1.0
        for item in schedule(self.bag, self.options):
            if not rclpy.ok():  # a signal shut the context down
                self.stopped = True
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
        for pub in self._all_pubs():
            if rclpy.ok():
                pub.wait_for_all_acked(Duration(seconds=5.0))
        self.done = True
        return self.published


def run(args: argparse.Namespace, ros_args: Sequence[str] | None = None) -> int:
    """Play the bag once; print what was published; exit status 0, 130 if interrupted."""
    options = playback_options(args)
    next(iter(schedule(args.bag, options)), None)  # validate bag and topics before ROS starts
    made: list[PlayerNode] = []

    def make() -> PlayerNode:
        made.append(PlayerNode(args.bag, options, args.node_name,
                               wait_s=args.wait_for_subscribers,
                               roles=getattr(args, "wait_for_ready", None) or ()))
        return made[-1]

    run_node(make, list(ros_args) if ros_args else None)
    if made and made[0].done:  # the result line of ``lar play`` (stdout)
        print(f"published {made[0].published} messages from {args.bag} in "
              f"{made[0].elapsed:.3f} s", flush=True)
    return 130 if made and (made[0].stopped or not made[0].done) else 0


def main(argv: Sequence[str] | None = None) -> int:
    """Console script ``lar-player-node``."""
    return run_cli("lar-player-node", argv, parse_player_args, run,
                   status=lambda exc: 2 if isinstance(exc, ValueError) else 1)


if __name__ == "__main__":
    sys.exit(main())
