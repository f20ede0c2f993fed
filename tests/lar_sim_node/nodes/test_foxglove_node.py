"""``lar run --foxglove``: the bridge node forwards the real graph (node processes over
Fast DDS on loopback) to a Foxglove-protocol client, at sim time and — unthinned
(``--foxglove-max-rate 0``) — at every topic's rate, and a K_P set from the client
reaches the controller node and its commands."""

from __future__ import annotations

import json
import os
import socket
import subprocess
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "io" / "live"))
from foxglove_ws import (
    FoxgloveClient,
    command_jitter,
    decode_cdr,
    expected_rates,
    rates,
    set_kp_during_run,
)

from lar_sim_node.io.live.server import LIVE_TOPICS, SCENE_TOPICS
from lar_sim_node.ros.env import fresh_domain_id, graph_env

pytestmark = pytest.mark.ros
TOPICS = [*LIVE_TOPICS, *SCENE_TOPICS]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def test_bridge_forwards_the_graph_and_sets_the_controller(tmp_path: Path) -> None:
    # the caller's own domain when it set one (parallel sessions), else a fresh one
    domain = int(os.environ.get("ROS_DOMAIN_ID") or fresh_domain_id())
    port = _free_port()
    proc = subprocess.Popen(
        [sys.executable, "-m", "lar_sim_node.cli", "run", "calm", "--controller", "pid",
         "--duration", "8", "--domain-id", str(domain), "--run-dir", str(tmp_path / "run"),
         "--foxglove", "--foxglove-port", str(port), "--foxglove-max-rate", "0", "--json"],
        env=graph_env(domain), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        c = FoxgloveClient(f"ws://127.0.0.1:{port}", timeout_s=120)
        back, got, t_set = set_kp_during_run(c, int(3e9), 3.0)
        c.pump(120.0)  # to the end of the run (the bridge is stopped)
        out, err = proc.communicate(timeout=120)
    finally:
        proc.kill()
    summary = json.loads(out)
    assert proc.returncode == 0, err
    assert summary["exit_codes"]["foxglove"] == 0
    assert back[0]["value"] == 3.0 and got[0]["value"] == 3.0
    log = (tmp_path / "run" / "controller.log").read_text()
    assert "parameters changed: ['kp']" in log
    want = expected_rates(TOPICS)
    for topic, r in rates(c, TOPICS, int(1e9), int(7e9)).items():
        assert r == pytest.approx(want[topic], rel=0.05), topic
    t, data = c.got.messages["/lar/truth/platform"][-1]
    pose = decode_cdr(c.got.channels["/lar/truth/platform"], data)
    stamp = pose.header.stamp.sec * 10**9 + pose.header.stamp.nanosec
    assert stamp == t and 170.0 < pose.pose.position.z < 180.0  # logged at the sample's time
    j_before = command_jitter(c, int(1e9), t_set)
    j_after = command_jitter(c, t_set + int(0.5e9), int(1e12))
    assert j_after > 3.0 * j_before, (j_before, j_after)


def test_bridge_thins_a_fast_lockstep_run_to_its_wall_rate(tmp_path: Path) -> None:
    """Default ``--foxglove-max-rate`` (100 per channel and wall second, a bucket of 20):
    no channel gets more than that over the wall time it was served, the newest truth
    sample of the run still arrives, and a run faster than real time is thinned."""
    import time

    domain = int(os.environ.get("ROS_DOMAIN_ID") or fresh_domain_id())
    port = _free_port()
    proc = subprocess.Popen(
        [sys.executable, "-m", "lar_sim_node.cli", "run", "calm", "--controller", "pid",
         "--duration", "10", "--domain-id", str(domain), "--run-dir", str(tmp_path / "run"),
         "--foxglove", "--foxglove-port", str(port), "--json", "--no-plot"],
        env=graph_env(domain), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        c = FoxgloveClient(f"ws://127.0.0.1:{port}", timeout_s=120)
        arrivals: list[float] = []
        handle = c._handle

        def timed(frame: str | bytes) -> None:
            if isinstance(frame, bytes) and frame[0] == 1:
                arrivals.append(time.monotonic())
            handle(frame)

        c._handle = timed  # type: ignore[method-assign]
        c.pump(180.0)
        out, err = proc.communicate(timeout=120)
    finally:
        proc.kill()
    assert proc.returncode == 0, err
    summary = json.loads(out)
    served = arrivals[-1] - arrivals[0]
    for topic in TOPICS:
        assert c.count(topic) <= 100.0 * served + 20 + 10, (topic, c.count(topic), served)
    truth = c.got.messages["/lar/truth/platform"]
    assert truth[-1][0] >= int(9.9e9)  # the newest sample is always forwarded
    if summary["rtf"] > 2.0:  # the graph ran faster than twice real time: thinned
        assert len(truth) < 0.75 * 100 * 10, (len(truth), summary["rtf"])
