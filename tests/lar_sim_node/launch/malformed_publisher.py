"""A hostile process for the hardening tests: malformed messages on every topic the
graph's nodes subscribe to, until SIGTERM; then prints ``{topic: messages sent}`` as JSON.

Run: ``python malformed_publisher.py PERIOD_S [LOG]`` with the graph's ``ROS_DOMAIN_ID``;
with ``LOG`` (a node's log file) it joins the domain only once that log says the node
started (a graph refuses a foreign publisher on its domain before its start). The
JSON also holds ``"heartbeats"``: the newest ``"<role>: status"`` seen per role, as
``[level, {key: value}]``.
Each topic cycles through its variants (NaN, inf, wrong length, empty, absurd stamps,
bad text) every ``PERIOD_S`` [s]. ``/clock`` gets only values wrong whenever they come
(negative, nanosec out of range) until the graph's own clock has passed 1 s; then also
a clock back in time and one jumped far ahead (a node's first ``/clock`` is taken as it
comes, so those must not arrive first).
"""

from __future__ import annotations

import json
import math
import signal
import sys
import time
from collections.abc import Callable
from typing import Any

import numpy as np
import rclpy
from builtin_interfaces.msg import Time
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

from lar_msgs import convert as cv
from lar_msgs import topics as tp
from lar_msgs.ros.qos import to_rclpy

NAN, INF = math.nan, math.inf
FAR = Time(sec=2_000_000_000)


def _stamped(msg: Any, stamp: Time) -> Any:
    msg.header.stamp = stamp
    return msg


def variants(t: Callable[[], float]) -> dict[str, list[Callable[[], Any]]]:
    """Per topic, builders of malformed messages (``t()``: the graph's time [s])."""
    def batch(u: np.ndarray, ud: np.ndarray | None = None) -> Any:
        return cv.winch_state_to_msg(t(), u, u if ud is None else ud)

    def state_short() -> Any:
        m = batch(np.zeros((5, 3)))
        m.position = m.position[:-1]
        return m

    def cells_short() -> Any:
        m = cv.load_cells_to_msg(t(), np.ones(3), 1.0)
        m.effort = [1.0]
        return m

    def truth_odd() -> Any:
        m = cv.truth_batch_to_msg(t(), np.zeros((2, 3)), np.zeros((2, 3)), np.zeros((2, 3)))
        m.poses = m.poses[:-1]
        return m

    def bad_diag() -> Any:
        m = cv.diagnostics_to_msg(t(), [cv.DiagStatus(cv.DiagLevel.WARN, "x: y", "z")])
        m.status[0].level = bytes([9])
        return m

    def point(p: list[float]) -> Callable[[], Any]:
        return lambda: cv.point_to_msg(t(), np.array(p))

    nsec = Time(sec=1, nanosec=1_500_000_000)
    return {
        tp.COMMANDS: [lambda: cv.commands_to_msg(np.array([NAN, 0.0, 0.0])),
                      lambda: cv.commands_to_msg(np.array([0.1, 0.1])),
                      lambda: cv.commands_to_msg(np.zeros(0)),
                      lambda: cv.commands_to_msg(np.array([INF, 0.0, 0.0])),
                      lambda: cv.commands_to_msg(np.array([0.1] * 4)),
                      lambda: cv.commands_to_msg(np.array([1e9, 0.0, 0.0]))],
        tp.WINCH_STATE: [lambda: batch(np.full((5, 3), NAN)),
                         lambda: batch(np.zeros((5, 4))),
                         lambda: batch(np.zeros((0, 3))),
                         lambda: batch(np.zeros((5, 3)), np.full((5, 3), INF)),
                         state_short,
                         lambda: _stamped(batch(np.zeros((5, 3))), FAR),
                         lambda: _stamped(batch(np.zeros((5, 3))), Time(sec=-5))],
        tp.TRUTH_BATCH: [truth_odd,
                         lambda: cv.truth_batch_to_msg(t(), np.full((2, 3), NAN),
                                                       np.zeros((2, 3)), np.zeros((2, 3))),
                         lambda: _stamped(cv.truth_batch_to_msg(
                             t(), np.zeros((2, 3)), np.zeros((2, 3)), np.zeros((2, 3))), FAR),
                         lambda: cv.truth_batch_to_msg(t(), np.zeros((0, 3)), np.zeros((0, 3)),
                                                       np.zeros((0, 3)))],
        tp.GPS_PLATFORM: [point([NAN, 0.0, 175.0]), point([0.0, INF, 175.0]),
                          lambda: _stamped(cv.point_to_msg(0.0, np.zeros(3)), FAR),
                          lambda: _stamped(cv.point_to_msg(0.0, np.zeros(3)), nsec)],
        tp.GPS_AEROSTAT: [point([NAN, 0.0, 330.0]), point([INF, INF, INF]),
                          lambda: _stamped(cv.point_to_msg(0.0, np.zeros(3)), FAR)],
        tp.LOAD_CELLS: [lambda: cv.load_cells_to_msg(t(), np.ones(4), 1.0),
                        lambda: cv.load_cells_to_msg(t(), np.array([1.0, NAN, 1.0]), 1.0),
                        cells_short,
                        lambda: _stamped(cv.load_cells_to_msg(0.0, np.ones(3), 1.0), FAR)],
        tp.LEASH_FORCE: [lambda: cv.vector3_to_msg(t(), np.array([INF, 0.0, 0.0])),
                         lambda: cv.vector3_to_msg(t(), np.array([NAN, 0.0, 1.0])),
                         lambda: _stamped(cv.vector3_to_msg(0.0, np.zeros(3)), FAR)],
        tp.DIAGNOSTICS: [bad_diag],
        tp.GRAPH_READY: [lambda: cv.string_to_msg("")],
        tp.GRAPH_START: [lambda: cv.string_to_msg("")],
    }


def main(argv: list[str]) -> int:
    period = float(argv[1]) if len(argv) > 1 else 0.05
    stop = False

    def on_term(_signum: int, _frame: object) -> None:
        nonlocal stop
        stop = True

    signal.signal(signal.SIGTERM, on_term)
    if len(argv) > 2:  # join only once the graph runs
        from pathlib import Path

        log = Path(argv[2])
        while not stop and not (log.is_file() and "started" in log.read_text()):
            time.sleep(0.05)
    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)  # SIGTERM is ours
    node = Node("lar_hostile", start_parameter_services=False)
    graph_t = [0.0]

    def on_clock(msg: Any) -> None:  # the graph's time (our own rogue values excluded)
        now = cv.clock_from_msg(msg)
        if graph_t[0] <= now < graph_t[0] + 1.0:
            graph_t[0] = now

    row = tp.TOPIC_BY_NAME[tp.CLOCK]
    node.create_subscription(cv.msg_class(row.msg_type), tp.CLOCK, on_clock, to_rclpy(row.qos))
    beats: dict[str, Any] = {}

    def on_diag(msg: Any) -> None:
        for s in msg.status:
            if s.name.endswith(f": {tp.HEARTBEAT_CHECK}"):
                beats[s.name.split(":")[0]] = [s.level[0], {kv.key: kv.value for kv in s.values}]

    diag = tp.TOPIC_BY_NAME[tp.DIAGNOSTICS]
    node.create_subscription(cv.msg_class(diag.msg_type), tp.DIAGNOSTICS, on_diag,
                             to_rclpy(diag.qos))
    table = variants(lambda: graph_t[0])
    pubs = {name: node.create_publisher(cv.msg_class(tp.TOPIC_BY_NAME[name].msg_type), name,
                                        to_rclpy(tp.TOPIC_BY_NAME[name].qos))
            for name in [*table, tp.CLOCK]}
    sent = dict.fromkeys(pubs, 0)
    i = 0
    try:
        while not stop and rclpy.ok():
            for name, build in table.items():
                pubs[name].publish(build[i % len(build)]())
                sent[name] += 1
            clocks = [Time(sec=-1), Time(sec=3, nanosec=2_000_000_000)]
            if graph_t[0] > 1.0:  # after the graph's own first /clock
                clocks += [Time(sec=0), Time(sec=int(graph_t[0]) + 100_000)]
            pubs[tp.CLOCK].publish(cv.msg_class(row.msg_type)(clock=clocks[i % len(clocks)]))
            sent[tp.CLOCK] += 1
            i += 1
            end = time.monotonic() + period
            while time.monotonic() < end and not stop:
                rclpy.spin_once(node, timeout_sec=max(0.0, end - time.monotonic()))
    except KeyboardInterrupt:
        pass
    finally:
        print(json.dumps({"sent": sent, "heartbeats": beats}), flush=True)
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
