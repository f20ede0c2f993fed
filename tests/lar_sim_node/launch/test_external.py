"""``lar run --controller external``: the graph without our controller, a node of the
user's in its place (examples/my_controller.py, real processes over Fast DDS)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from lar_sim_node.config.loader import load_scenario
from lar_sim_node.ros.env import fresh_domain_id, graph_env
from lar_sim_node.sim.chunks import load_histories
from lar_sim_node.sim.loop import run_in_process

pytestmark = pytest.mark.ros

ROOT = Path(__file__).resolve().parents[3]
EXAMPLE = ROOT / "examples" / "my_controller.py"
LAR = [sys.executable, "-m", "lar_sim_node.cli"]
TURB = ("wind.speed_mps=6.0", "wind.turbulence_intensity=0.2")


def _domain() -> int:
    return int(os.environ.get("ROS_DOMAIN_ID") or fresh_domain_id())


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b)) / max(np.max(np.abs(a)), 1e-300))


def _start(tmp_path: Path, domain: int, *args: str) -> tuple[subprocess.Popen[str], Path]:
    """``lar run ... --controller external`` with its stderr in a file (read while it runs)."""
    err = tmp_path / "stderr.txt"
    proc = subprocess.Popen(
        [*LAR, "run", *args, "--controller", "external", "--json", "--domain-id",
         str(domain), "--run-dir", str(tmp_path / "run")], env=graph_env(domain),
        stdout=subprocess.PIPE, stderr=err.open("w"), text=True)
    return proc, err


def _wait_for(err: Path, text: str, proc: subprocess.Popen[str], timeout_s: float = 120.0,
              ) -> str:
    end = time.perf_counter() + timeout_s
    while time.perf_counter() < end:
        got = err.read_text()
        if text in got:
            return got
        if proc.poll() is not None:
            raise AssertionError(f"lar run ended (exit {proc.returncode}): {got}")
        time.sleep(0.2)
    raise AssertionError(f"no {text!r} on lar run's stderr within {timeout_s} s")


def _stop(proc: subprocess.Popen[str] | subprocess.Popen[bytes]) -> None:
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


@pytest.mark.parametrize(("T", "latency"), [(5.0, 0.0), (3.0, 0.15)])
def test_example_equals_builtin_pid_with_kp_only(tmp_path: Path, T: float,
                                                  latency: float) -> None:
    """examples/my_controller.py (K_P = 0.3) in lockstep = the built-in PID with K_P = 0.3,
    K_I = K_D = 0 in process, to 1e-9, in turbulent wind; with GPS latency the first two
    ticks are holding ticks (no fix released yet)."""
    seed, domain = 4, _domain()
    sets = [a for s in TURB for a in ("--set", s)]
    proc, err = _start(tmp_path, domain, "calm", *sets, "--duration", str(T),
                       "--seed", str(seed), "--gps-latency", str(latency))
    ext = None
    try:
        said = _wait_for(err, "waiting up to 120 s for an external controller", proc)
        params = tmp_path / "run" / "params.yaml"
        assert f"ROS_DOMAIN_ID={domain}" in said and str(params) in said
        ext = subprocess.Popen([sys.executable, str(EXAMPLE), "--ros-args", "--params-file",
                                str(params)], env=graph_env(domain),
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        stdout, _ = proc.communicate(timeout=600)
    finally:
        _stop(proc)
        if ext is not None:
            _stop(ext)
    assert proc.returncode == 0, err.read_text()
    summary = json.loads(stdout)
    assert summary["controller"] == "external"
    assert summary["warnings"] == []  # no tick went unanswered
    z = load_histories(tmp_path / "run")
    assert z is not None
    g = z
    sc = load_scenario("calm", [*TURB, "controller.name=pid", "controller.ki=0",
                                "controller.kd=0"])
    ref = run_in_process(sc, duration=T, controller="pid", seed=seed,
                         gps_latency=latency).histories
    assert g["t"].shape == ref["t"].shape == (round(T * 1000),)
    assert ref["control_t"][0] == pytest.approx(0.1 if latency == 0.0 else 0.3)
    for key in ("platform_position", "tether_tension_top", "payout", "payout_rate",
                "leash_tension"):
        assert _rel(g[key], ref[key]) <= 1e-9, key
    assert np.abs(ref["commands"]).max() > 1e-3  # the P law did act
    # and the comparison tells laws apart: the full field PID (K_I, K_D) flies otherwise
    full = run_in_process(load_scenario("calm", list(TURB)), duration=T, controller="pid",
                          seed=seed, gps_latency=latency).histories
    assert _rel(g["payout"], full["payout"]) > 1e-6


BAD_NODE = """
import sys
import rclpy
from geometry_msgs.msg import PointStamped
from rclpy.qos import QoSProfile, ReliabilityPolicy
from std_msgs.msg import Float64MultiArray
rclpy.init()
node = rclpy.create_node("my_bad_controller")
reliability = ReliabilityPolicy.BEST_EFFORT if sys.argv[1] == "best_effort" \\
    else ReliabilityPolicy.RELIABLE
node.create_publisher(Float64MultiArray, "/lar/winch/commands",
                      QoSProfile(depth=10, reliability=reliability))
node.create_subscription(PointStamped, "/lar/gps/platform", lambda m: None, 10)
rclpy.spin(node)
"""

MISSING = {
    None: "no node publishes /lar/winch/commands and none announced 'controller' on "
          "/lar/graph/ready",
    "best_effort": "node 'my_bad_controller' publishes /lar/winch/commands best-effort; "
                   "the contract is reliable (QoS profile 'lockstep')",
    "silent": "node 'my_bad_controller' publishes /lar/winch/commands but did not announce "
              "'controller' on /lar/graph/ready (it does not subscribe to /clock, "
              "/lar/gps/aerostat, /lar/load_cells, /lar/leash_force, /lar/winch/state)",
}


@pytest.mark.parametrize("bad_node", list(MISSING))
def test_timeout_is_one_line_naming_what_is_missing(tmp_path: Path,
                                                    bad_node: str | None) -> None:
    domain = _domain()
    wait = "3" if bad_node is None else "8"  # time to discover the bad node
    proc, err = _start(tmp_path, domain, "calm", "--duration", "1",
                       "--controller-timeout", wait)
    other = None
    try:
        _wait_for(err, "waiting up to", proc)
        if bad_node is not None:
            other = subprocess.Popen([sys.executable, "-c", BAD_NODE, bad_node],
                                     env=graph_env(domain), stdout=subprocess.DEVNULL)
        proc.communicate(timeout=300)
    finally:
        _stop(proc)
        if other is not None:
            _stop(other)
    assert proc.returncode == 2
    lines = err.read_text().strip().splitlines()
    assert len(lines) == 2 and lines[0].startswith("lar run: waiting up to"), lines
    assert lines[1] == (f"lar run: configuration error: no external controller after "
                        f"{wait} s: {MISSING[bad_node]} (see docs/controller_contract.md)")
