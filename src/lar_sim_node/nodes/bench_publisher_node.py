"""Benchmark publisher: floods one topic with load-cell messages for ``lar bench record``.

Thin rclpy shell: waits until a subscriber (the recorder) matched and the recorder
announced ``"recorder"`` on ``/lar/graph/ready`` (started with ``--wait-publishers
TOPIC``: it saw this publisher), prints ``matched``,
publishes N ``sensor_msgs/JointState`` messages (4 efforts, the size of
``/lar/load_cells``) as fast as it can, waits until all are acknowledged and prints
``done <publish seconds>``. Reliable like the ``lockstep`` profile, but keep-last N: the
flood must not overwrite its own unacknowledged samples (a 1000-deep writer history lasts
only 50 ms at 20 kHz, less than a scheduling hiccup on a loaded machine).

Run: ``python -m lar_sim_node.nodes.bench_publisher_node TOPIC N``.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Sequence

import rclpy
from rclpy.duration import Duration
from rclpy.executors import SingleThreadedExecutor
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from lar_msgs.ros.qos import to_rclpy
from lar_msgs.topics import GRAPH_READY

__all__ = ["main"]


def main(argv: Sequence[str] | None = None) -> int:
    """Publish the flood; exit status 3 if no subscriber matched within 30 s."""
    args = list(sys.argv[1:] if argv is None else argv)
    topic, n = args[0], int(args[1])
    rclpy.init()
    try:
        node = rclpy.create_node("lar_bench_publisher", start_parameter_services=False)
        # keep every sample until acknowledged (depth n): what is dropped is the recorder's
        qos = to_rclpy("lockstep")
        qos.depth = max(qos.depth, min(n, 100_000))
        pub = node.create_publisher(JointState, topic, qos)
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        ready: list[str] = []
        node.create_subscription(
            String, GRAPH_READY, lambda m: ready.append(m.data), to_rclpy("latched")
        )
        deadline = time.monotonic() + 30.0
        # both sides matched: our writer sees the reader, the recorder announced it saw us
        while pub.get_subscription_count() == 0 or "recorder" not in ready:
            executor.spin_once(timeout_sec=0.01)
            if time.monotonic() > deadline:
                print("no subscriber", flush=True)
                return 3
        print("matched", flush=True)
        msg = JointState()
        msg.name = ["tether_1", "tether_2", "tether_3", "leash"]
        msg.effort = [1400.0, 1300.0, 1350.0, 3000.0]
        t0 = time.perf_counter()
        for i in range(n):
            msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(i, 1_000_000_000)
            pub.publish(msg)
        elapsed = time.perf_counter() - t0
        pub.wait_for_all_acked(Duration(seconds=10.0))
        print(f"done {elapsed:.6f}", flush=True)
        return 0
    finally:
        rclpy.try_shutdown()


if __name__ == "__main__":
    sys.exit(main())
