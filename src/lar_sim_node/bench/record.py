"""``lar bench record``: what the recorder sustains, alone, over DDS and inside the graph.

Three figures (printed, not timed tests):

* :func:`bench_write` — messages per second :class:`~lar_sim_node.io.bag.BagWriter`
  writes in-process (no DDS);
* :func:`bench_record` — a flooding publisher process → a recorder process on loopback:
  published, recorded, dropped, and both rates;
* :func:`bench_record_graph` — the recorder in a lockstep run of the whole graph
  (``lar run SCENARIO --record``): drops counted by
  :func:`~lar_sim_node.io.recorder.bag_gaps`.

The last one starts the launcher, so this module sits in ``bench`` (above ``launch``),
not beside the recorder core in ``io``.
"""

from __future__ import annotations

import math
import shutil
import sys
import tempfile
import time
from pathlib import Path

from lar_sim_node.io.bag import BagWriter, StorageFormat, bag_info, default_typestore
from lar_sim_node.io.recorder import bag_gaps, recorder_command

__all__ = ["bench_record", "bench_record_graph", "bench_write"]


def bench_write(n: int = 100_000, storage: StorageFormat = StorageFormat.MCAP) -> float:
    """Messages per second :class:`BagWriter` sustains (in-process, no DDS).

    Writes ``n`` serialized ``sensor_msgs/JointState`` load-cell messages (4 efforts,
    the size of ``/lar/load_cells``) with the default 1 s flush into a temporary bag,
    closes it and returns n / elapsed wall time [msg/s]. For ``lar bench record``.
    """
    ts = default_typestore()
    T = ts.types
    import numpy as np

    msg = T["sensor_msgs/msg/JointState"](
        T["std_msgs/msg/Header"](T["builtin_interfaces/msg/Time"](1, 2), ""),
        ["tether_1", "tether_2", "tether_3", "leash"],
        np.zeros(0),
        np.zeros(0),
        np.array([1400.0, 1300.0, 1350.0, 3000.0]),
    )
    data = bytes(ts.serialize_cdr(msg, "sensor_msgs/msg/JointState"))
    tmp = Path(tempfile.mkdtemp(prefix="lar_bench_record_"))
    try:
        t0 = time.perf_counter()
        with BagWriter(tmp / "bag", storage=storage) as w:
            for i in range(n):
                w.write("/lar/load_cells", "sensor_msgs/msg/JointState", i * 1_000_000, data)
        return n / (time.perf_counter() - t0)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def bench_record(
    n: int = 20_000, *, domain_id: int | None = None, timeout_s: float = 90.0
) -> dict[str, float]:
    """Recorder throughput over DDS: a flooding publisher process → a recorder process.

    Starts :mod:`lar_sim_node.nodes.recorder_node` and
    :mod:`lar_sim_node.nodes.bench_publisher_node`
    as their own processes on loopback (``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``, a
    fresh ``ROS_DOMAIN_ID`` unless given), lets the publisher send ``n`` load-cell messages
    as fast as one rclpy process can, stops the recorder with SIGINT and reads the bag.

    Returns
    -------
    dict
        ``published`` and ``recorded`` [msgs], ``dropped`` = published − recorded,
        ``publish_rate`` [msg/s] (how fast the publisher sent), ``recorder_rate`` [msg/s]
        (recorded / span of receive times: what the recorder sustained; a lower bound on
        its capacity when nothing was dropped).
    """
    import os
    import signal
    import subprocess

    from lar_sim_node.ros.domain_lock import claim_domain
    from lar_sim_node.ros.env import fresh_domain_id

    # the domain is ours for the bench, like a graph's (lar_sim_node.ros.domain_lock)
    lock = claim_domain(domain_id if domain_id is not None else fresh_domain_id())
    env = dict(os.environ)
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env["ROS_DOMAIN_ID"] = str(lock.domain)
    topic = f"/lar/bench_{os.getpid()}"
    tmp = Path(tempfile.mkdtemp(prefix="lar_bench_record_"))
    bag = tmp / "bag"
    rec = subprocess.Popen(
        recorder_command(
            bag,
            topics=[f"{topic}:sensor_msgs/msg/JointState"],
            stamp="receive",
            wait_publishers=[topic],
        ),
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    pub = subprocess.Popen(
        [sys.executable, "-m", "lar_sim_node.nodes.bench_publisher_node", topic, str(n)],
        env=env,
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        out, _ = pub.communicate(timeout=timeout_s)
        lines = out.split()
        if "done" not in lines:
            raise RuntimeError(f"bench publisher failed: {out.strip()!r}")
        elapsed = float(lines[lines.index("done") + 1])
        rec.send_signal(signal.SIGINT)
        rec.wait(timeout=30)
        info = bag_info(bag)
        recorded = info.message_count
        return {
            "published": float(n),
            "recorded": float(recorded),
            "dropped": float(n - recorded),
            "publish_rate": n / elapsed if elapsed > 0 else math.inf,
            "recorder_rate": recorded / info.duration_s if info.duration_s > 0 else math.inf,
        }
    finally:
        for p in (pub, rec):
            if p.poll() is None:
                p.kill()
                p.wait()
        shutil.rmtree(tmp, ignore_errors=True)
        lock.release()


def bench_record_graph(
    scenario: str = "symmetric", duration_s: float = 10.0, controller: str | None = None
) -> dict[str, float]:
    """Recorder in a lockstep run of the graph (``lar run SCENARIO --record``): drops.

    Returns ``recorded`` [msgs], ``dropped`` (sum of :func:`bag_gaps`), ``rtf`` of the run
    and ``record_rate`` (recorded messages per wall second of the run) [msg/s].
    """
    from lar_sim_node.launch import LaunchOptions, run_graph

    tmp = Path(tempfile.mkdtemp(prefix="lar_bench_graph_record_"))
    try:
        out = run_graph(
            LaunchOptions(
                scenario=scenario,
                controller=controller,
                duration=duration_s,
                run_dir=tmp / "run",
                record=tmp / "bag",
            ),
            reraise_interrupt=True,
        )
        if out.message:
            raise RuntimeError(f"lar run {scenario}: {out.message}")
        info = bag_info(tmp / "bag")
        wall = float(out.summary.get("wall_s", out.summary.get("wall_time_s", math.nan)))  # type: ignore[arg-type]
        return {
            "recorded": float(info.message_count),
            "dropped": float(sum(bag_gaps(tmp / "bag").values())),
            "rtf": float(out.summary.get("rtf", math.nan)),  # type: ignore[arg-type]
            "record_rate": info.message_count / wall if wall > 0 else math.nan,
        }
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
