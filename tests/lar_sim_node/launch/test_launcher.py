"""Launcher: validation before any process starts, and the ros2-launch-like stop."""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

import pytest

from lar_sim_node.errors import LarConfigError
from lar_sim_node.launch import LaunchOptions, node_command, prepare, stop_process
from lar_sim_node.ros.env import graph_env

LAR = [sys.executable, "-m", "lar_sim_node.cli"]


def _lar(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    env = graph_env(domain_id=1)
    return subprocess.run([*LAR, *args], capture_output=True, text=True, cwd=cwd, env=env,
                          timeout=120, check=False)


@pytest.mark.parametrize(("args", "message"), [
    (["symetric"], r"no such scenario file or name \(did you mean 'symmetric'"),
    (["calm", "--set", "wind.sped_mps=3"], r"sped_mps"),
    (["calm", "--controller", "pdi"], r"unknown controller 'pdi'"),
    (["symmetric", "--set", "controller.kp=-1"], r"kp.* must be >= 0"),
    (["calm", "--duration", "-2"], r"--duration must be > 0 s, got -2.0"),
    (["calm", "--clock", "realtime", "--rt-priority", "150"],
     r"rt priority must be 0 \(off\) or 1-99, got 150"),
])
def test_bad_input_exits_2_before_any_node(tmp_path: Path, args: list[str],
                                           message: str) -> None:
    run_dir = tmp_path / "run"
    out = _lar("run", *args, "--run-dir", str(run_dir), cwd=tmp_path)
    assert out.returncode == 2, out.stderr
    assert "configuration error" in out.stderr
    import re

    assert re.search(message, out.stderr), out.stderr
    assert not run_dir.exists()  # nothing was written, no node was started


def test_prepare_writes_params(tmp_path: Path) -> None:
    plan = prepare(LaunchOptions("calm", controller="pid", duration=1.0, run_dir=tmp_path))
    text = (tmp_path / "params.yaml").read_text()
    assert "lar_controller:" in text and "kp: 0.0" not in text
    assert plan.params["controller"]["winch_positions"] == pytest.approx(
        plan.scenario.geometry.winch_positions().ravel().tolist())
    assert plan.params["plant"]["duration"] == 1.0
    # realtime by default: SCHED_FIFO 20 asked for (applied where permitted); 0 = off
    assert plan.params["plant"]["realtime_priority"] == plan.params["winch"][
        "realtime_priority"] == 20
    off = prepare(LaunchOptions("calm", duration=1.0, rt_priority=0, run_dir=tmp_path))
    assert off.params["plant"]["realtime_priority"] == 0
    assert "&id" not in text  # rcl's parser rejects YAML aliases
    with pytest.raises(LarConfigError, match="unknown controller 'nope'"):
        prepare(LaunchOptions("calm", controller="nope", run_dir=tmp_path))


def test_graph_env_is_loopback_with_own_domain() -> None:
    env = graph_env(base={"ROS_DOMAIN_ID": "0"})
    assert env["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"
    assert int(env["ROS_DOMAIN_ID"]) in range(1, 102)
    assert graph_env(5, base={})["ROS_DOMAIN_ID"] == "5"
    user = graph_env(network=True, base={"ROS_DOMAIN_ID": "42"})
    assert user["ROS_DOMAIN_ID"] == "42" and "ROS_AUTOMATIC_DISCOVERY_RANGE" not in user


def test_node_command_runs_module(tmp_path: Path) -> None:
    cmd = node_command("controller", tmp_path / "p.yaml")
    assert cmd[:3] == [sys.executable, "-m", "lar_controller.nodes.controller_node"]
    assert "--params-file" in cmd


def test_stop_process_escalates_to_sigterm(tmp_path: Path) -> None:
    # a child that ignores SIGINT must be stopped by the SIGTERM that follows
    code = "import signal, time; signal.signal(signal.SIGINT, signal.SIG_IGN); " \
           "print('up', flush=True); time.sleep(60)"
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE)
    assert proc.stdout is not None and proc.stdout.readline() == b"up\n"
    t0 = time.perf_counter()
    rc = stop_process(proc, sigint_s=0.5, sigterm_s=2.0)
    assert rc == -15  # SIGTERM
    assert 0.4 < time.perf_counter() - t0 < 3.0


@pytest.mark.parametrize("grace", [float("nan"), float("inf"), -1.0])
def test_grace_that_would_never_end_is_refused_before_any_node(tmp_path: Path,
                                                               grace: float) -> None:
    # a NaN grace compared false forever: the run would hang once a node died
    with pytest.raises(LarConfigError, match=r"grace must be finite and >= 0 s"):
        prepare(LaunchOptions("calm", grace_s=grace, run_dir=tmp_path / "run"))
    assert not (tmp_path / "run" / "params.yaml").exists()
