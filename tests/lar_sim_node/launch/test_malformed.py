"""Malformed messages on every subscribed topic of a running graph (real processes):
dropped and counted, never fatal; in lockstep the trajectory is the clean one."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from lar_msgs import topics as tp
from lar_sim_node.config.loader import load_scenario
from lar_sim_node.ros.env import fresh_domain_id, graph_env
from lar_sim_node.sim.chunks import load_histories
from lar_sim_node.sim.loop import run_in_process

pytestmark = pytest.mark.ros

LAR = [sys.executable, "-m", "lar_sim_node.cli"]
HOSTILE = Path(__file__).with_name("malformed_publisher.py")
ROLES = ("plant", "gps", "winch", "controller")


def _domain() -> int:
    """The environment's ``ROS_DOMAIN_ID`` (as the other graph tests), else a fresh one."""
    return int(os.environ.get("ROS_DOMAIN_ID") or fresh_domain_id())


def _expected_drops() -> dict[str, set[str]]:
    """Per role, the topics it decodes: its rows of the table, the handshake and (the
    rig's nodes, through rclpy's time source) ``/clock``."""
    out = {r: {t.name for t in tp.subscribed_by(r)} | {tp.GRAPH_READY, tp.CLOCK}
           for r in ROLES}
    out["launcher"] = {t.name for t in tp.subscribed_by("launcher")}
    return out


def _hostile_run(tmp_path: Path, clock: str, duration: float,
                 *extra: str) -> tuple[dict, dict, str]:
    """``lar run`` with the hostile publisher on its domain; (summary, hostile, stderr)."""
    domain = _domain()
    env = graph_env(domain)
    env["PYTHONPATH"] = os.pathsep.join(
        p for p in (str(Path(__file__).resolve().parents[3] / "src"),
                    os.environ.get("PYTHONPATH", "")) if p)
    # every 0.1 s a malformed message on each topic (the 11 topics at 10 Hz: enough to hit
    # every node many times per run without starving a loaded machine)
    # it joins once the drives have started: before, the graph would refuse the domain
    hostile = subprocess.Popen([sys.executable, str(HOSTILE), "0.1",
                                str(tmp_path / "run" / "winch.log")], env=env,
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        run = subprocess.run(
            [*LAR, "run", "calm", "--controller", "pid", "--clock", clock, "--duration",
             str(duration), "--json", "--domain-id", str(domain), "--run-dir",
             str(tmp_path / "run"), "--grace", "3", *extra],
            env=env, capture_output=True, text=True, timeout=300, check=False)
    finally:
        hostile.send_signal(signal.SIGTERM)
        out, err = hostile.communicate(timeout=60)
    assert run.returncode == 0, run.stderr[-3000:]
    assert hostile.returncode == 0, err[-2000:]
    return json.loads(run.stdout), json.loads(out), run.stderr


def _check_reported(summary: dict, hostile: dict) -> None:
    dropped = summary["dropped_messages"]
    for role, topics in _expected_drops().items():
        got = dropped.get(role, {})
        missing = sorted(t for t in topics if got.get(t, 0) < 1)
        assert not missing, f"{role} reported no drops on {missing}: {got}"
        assert all(n <= 2 * hostile["sent"][t] for t, n in got.items()), (role, got)
    assert summary["dead_nodes"] == [] and set(summary["exit_codes"].values()) == {0}
    # one warning line per node and topic, naming the reason
    lines = [w for w in summary["warnings"] if ": input: dropped" in w]
    assert any("winch: input: dropped" in w and tp.COMMANDS in w for w in lines)
    assert len(lines) == sum(len(v) for v in dropped.values())
    # the nodes' status on /diagnostics: WARN with the counts
    for role in ROLES:
        level, values = hostile["heartbeats"][role]
        assert level == 1 and int(values["dropped"]) > 0, (role, level, values)


def test_lockstep_drops_malformed_and_keeps_the_trajectory(tmp_path: Path) -> None:
    T = 120.0  # several wall seconds of lockstep after the hostile process has joined
    bag = tmp_path / "bag"
    summary, hostile, _err = _hostile_run(tmp_path, "lockstep", T, "--record", str(bag))
    _check_reported(summary, hostile)
    # nothing else happened (as in a clean run: no lost controller, no watchdog)
    assert [w for w in summary["warnings"] if ": input: " not in w] == []
    assert summary["watchdog_tripped"] is False
    # the recorder kept everything, malformed messages included, and finalised the bag
    from lar_sim_node.io.bag import read_messages

    topics = {m.topic for m in read_messages(bag)}
    assert {tp.COMMANDS, tp.WINCH_STATE, tp.CLOCK, tp.TRUTH_PLATFORM} <= topics
    assert (bag / "metadata.yaml").is_file()
    got = load_histories(tmp_path / "run")
    assert got is not None
    ref = run_in_process(load_scenario("calm"), duration=T, controller="pid",
                         seed=int(summary["seed"])).histories
    assert got["t"].shape == ref["t"].shape == (round(T * 1000),)
    for key in ("platform_position", "payout", "tether_tension_top"):
        np.testing.assert_array_equal(got[key], ref[key], err_msg=key)
    cmds = np.load(tmp_path / "run" / "controller.npz")["commands"]
    np.testing.assert_array_equal(cmds[:len(ref["commands"])], ref["commands"])


def test_realtime_drops_malformed_and_completes(tmp_path: Path) -> None:
    summary, hostile, _err = _hostile_run(tmp_path, "realtime", 6.0)
    _check_reported(summary, hostile)
    assert summary["duration_s"] == pytest.approx(6.0, abs=0.05)
    assert np.all(np.isfinite(summary["platform_mean_m"]))
