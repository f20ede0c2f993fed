"""Foxglove bridge node: the graph's messages and the controller's parameters, live.

Thin rclpy shell over :class:`lar_sim_node.io.live.bridge.BridgeCore` and
:class:`lar_sim_node.io.live.server.LiveServer` (foxglove-sdk WebSocket server, default
ws://127.0.0.1:8765): raw (CDR) subscriptions to every forwarded topic (the table's QoS)
on a second, never-spun node, taken ``poll_hz`` times a wall second (30) and forwarded,
thinned to ``max_rate_hz`` (100) per channel and wall second, with their ROS 2 schemas
at sim time; the truth pose channels rebuilt from the one ``/lar/truth/batch`` per
window; ``/tf``, the 3D scene and the location fixes drawn from the truth poses. A
parameter get/set from Foxglove becomes a get/set on the controller node's ROS
parameters (validated there). Ready (``/lar/graph/ready``) once every subscription has
matched its publisher. Started
by ``lar run --foxglove`` (parameters in the run's ``params.yaml``, block ``lar_foxglove``).
"""

from __future__ import annotations

import sys
import threading
import time
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from rclpy.node import Node
from rclpy.parameter import Parameter, parameter_value_to_python
from rclpy.parameter_client import AsyncParameterClient
from rclpy.task import Future

from lar_msgs import convert as cv
from lar_msgs.ros.node import GraphNode, run_node
from lar_msgs.ros.qos import to_rclpy
from lar_msgs.topics import TOPIC_BY_NAME
from lar_sim_node.io.live.bridge import BRIDGE_TOPICS, BridgeCore
from lar_sim_node.io.live.server import LIVE_TOPICS, LiveServer

__all__ = ["FoxgloveNode", "RosParameters", "main"]

def _plain(v: object) -> object:
    """ROS array values (array.array, numpy) as lists for the WebSocket's JSON."""
    return v if isinstance(v, str | bool | int | float) or v is None else list(v)  # type: ignore[call-overload]


class RosParameters:
    """The controller node's ROS parameters as a live-view parameter target (called from
    the server's thread; the futures complete in this node's executor)."""

    def __init__(self, node: GraphNode, target: str = "lar_controller",
                 timeout_s: float = 5.0) -> None:
        self.client = AsyncParameterClient(node, target)
        self.timeout_s = timeout_s

    def _wait(self, future: Any) -> Any:
        done = threading.Event()
        future.add_done_callback(lambda _f: done.set())
        if not done.wait(self.timeout_s) or future.result() is None:
            raise TimeoutError("the controller node did not answer")
        return future.result()

    def get(self, names: Sequence[str]) -> dict[str, object]:
        if not names:
            names = list(self._wait(self.client.list_parameters()).result.names)
        res = self._wait(self.client.get_parameters(list(names)))
        return {n: _plain(parameter_value_to_python(v))
                for n, v in zip(names, res.values, strict=True)}

    def set(self, values: Mapping[str, object]) -> dict[str, object]:
        now = self.get(list(values))
        params = []
        for n, v in values.items():
            if isinstance(now.get(n), float) and isinstance(v, int) and not isinstance(v, bool):
                v = float(v)
            params.append(Parameter(n, value=v))
        res = self._wait(self.client.set_parameters(params))
        refused = [f"{p.name}: {r.reason}" for p, r in zip(params, res.results, strict=True)
                   if not r.successful]
        if refused:
            raise ValueError("; ".join(refused))
        return self.get(list(values))


class FoxgloveNode(GraphNode):
    """The bridge process."""

    def __init__(self) -> None:
        super().__init__("foxglove")
        p = self.declare_parameter
        host, port = str(p("host", "127.0.0.1").value), int(p("port", 8765).value)
        W = np.asarray(p("winch_positions", [0.0] * 9).value, dtype=float).reshape(-1, 3)
        self.server = LiveServer(LIVE_TOPICS, W, target=RosParameters(self), host=host,
                                 port=port)
        self.get_logger().info(f"Foxglove live view on ws://{host}:{self.server.port}")
        poll_hz = float(p("poll_hz", 30.0).value)
        self.core = BridgeCore(self.server, W,
                               truth_period=float(p("truth_period_s", 0.01).value),
                               max_rate_hz=float(p("max_rate_hz", 100.0).value))
        # on a node no executor waits on: messages queue in DDS until the next poll (not
        # renamed by the launcher's ``__node:=`` remap, meant for the bridge node alone)
        self.inbox = Node("_lar_foxglove_inbox", context=self.context,
                          use_global_arguments=False, start_parameter_services=False)
        self.subs = {name: self.inbox.create_subscription(
            cv.msg_class(msgtype), name, lambda _d: None,
            to_rclpy(TOPIC_BY_NAME[name].qos), raw=True)
            for name, msgtype in BRIDGE_TOPICS.items()}
        self._done: Future = Future()
        roles = set(p("graph_roles", [""]).value or []) - {""}
        self._wanted = [n for n in self.subs if TOPIC_BY_NAME[n].publisher in roles]
        self._ready_timer = self.wall_timer(0.02, self._check_ready)
        self.wall_timer(1.0 / poll_hz, self._poll)

    def _poll(self) -> None:
        """Take everything queued on every subscription, hand it to the core at once;
        malformed messages (skipped by the core) reported at most once a second."""
        polled: dict[str, list[bytes]] = {}
        for name, sub in self.subs.items():
            with sub.handle:
                while (msg := sub.handle.take_message(sub.msg_type, True)) is not None:
                    polled.setdefault(name, []).append(msg[0])
        if polled:
            self.core.on_poll(polled, time.monotonic())
            for topic in polled:
                if self.core.dropped.due(topic):
                    self.get_logger().warning(self.core.dropped.line(topic))

    def _check_ready(self) -> None:
        if all(self.subs[n].get_publisher_count() > 0 for n in self._wanted):
            self._ready_timer.cancel()
            self.announce_ready("subscribed to every forwarded topic")

    def spin(self, executor: Any) -> None:
        """Spin until shut down (as the recorder: one wait set until the end)."""
        executor.spin_until_future_complete(self._done)

    def close(self) -> None:
        """Stop the WebSocket server."""
        self.get_logger().info(f"forwarded {sum(self.core.counts.values())} messages "
                               f"({self.core.dropped.total} malformed dropped), "
                               f"{time.process_time():.2f} s CPU")
        self.server.close()
        self.inbox.destroy_node()


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m lar_sim_node.nodes.foxglove_node --ros-args ...``."""
    return run_node(FoxgloveNode, list(argv) if argv is not None else None)


if __name__ == "__main__":
    sys.exit(main())
