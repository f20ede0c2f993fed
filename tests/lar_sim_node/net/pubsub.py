"""A tiny rclpy talker or listener for the network-namespace tests (one process each).

``python pubsub.py pub SECONDS``: publishes ``std_msgs/String`` ``"lar <i>"`` on ``/lar_net_test``
at 20 Hz (reliable) for SECONDS of wall time (or until SIGINT/SIGTERM).
``python pubsub.py sub COUNT SECONDS``: listens until COUNT messages arrived (exit 0) or
SECONDS passed (exit 1); prints ``{"received": n, "first": ..., "last": ...}`` as JSON.
"""

from __future__ import annotations

import json
import sys
import time

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from std_msgs.msg import String

TOPIC = "/lar_net_test"
QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)


def main(argv: list[str]) -> int:
    rclpy.init()
    node = Node(f"lar_net_{argv[0]}")
    try:
        if argv[0] == "pub":
            pub = node.create_publisher(String, TOPIC, QOS)
            i = 0
            end = time.monotonic() + float(argv[1])
            try:
                while time.monotonic() < end:
                    pub.publish(String(data=f"lar {i}"))
                    i += 1
                    rclpy.spin_once(node, timeout_sec=0.05)
            except (KeyboardInterrupt, ExternalShutdownException):  # stopped by the test
                pass
            print(json.dumps({"published": i}), flush=True)
            return 0
        want, end = int(argv[1]), time.monotonic() + float(argv[2])
        got: list[str] = []
        node.create_subscription(String, TOPIC, lambda m: got.append(m.data), QOS)
        while len(got) < want and time.monotonic() < end:
            rclpy.spin_once(node, timeout_sec=0.1)
        print(json.dumps({"received": len(got), "first": got[:1], "last": got[-1:]}),
              flush=True)
        return 0 if len(got) >= want else 1
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
