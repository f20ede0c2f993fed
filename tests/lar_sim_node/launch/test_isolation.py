"""A graph's ROS domain is its own: real ``lar run`` processes over Fast DDS on loopback.

A second graph on a taken domain is refused (never mixed), a foreign latched handshake
neither starts nor changes a graph, a foreign node on an asked-for domain is refused,
and a run that makes no progress ends with a named error, its data kept.
"""

from __future__ import annotations

import contextlib
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from lar_msgs.inbox import ClockMode
from lar_sim_node.launch import LaunchOptions, run_graph
from lar_sim_node.ros import introspect as ri
from lar_sim_node.ros.domain_lock import holder
from lar_sim_node.ros.env import fresh_domain_id, graph_env
from lar_sim_node.sim.chunks import load_histories

pytestmark = pytest.mark.ros

LAR = [sys.executable, "-m", "lar_sim_node.cli"]
RUN = ["run", "symmetric", "--clock", "lockstep", "--duration", "10", "--no-plot", "--json"]

#: A process of another graph on the domain: latched announcements of every role and a go,
#: all of graph id "gforeign" (and the bare, id-less words), spinning until killed.
INTRUDER = """
import sys, time, rclpy
from rclpy.node import Node
from std_msgs.msg import String
from lar_msgs.ros.qos import to_rclpy
rclpy.init()
node = Node("lar_intruder")
ready = node.create_publisher(String, "/lar/graph/ready", to_rclpy("latched"))
start = node.create_publisher(String, "/lar/graph/start", to_rclpy("latched"))
for role in ("plant", "gps", "winch", "controller", "launcher"):
    ready.publish(String(data=role + "@gforeign"))
    ready.publish(String(data=role))
start.publish(String(data="gforeign"))
start.publish(String(data=""))
print("published", flush=True)
try:
    while True:
        rclpy.spin_once(node, timeout_sec=0.1)
except KeyboardInterrupt:
    pass
"""


def _lar(tmp: Path, domain: int, *args: str) -> subprocess.Popen[str]:
    return subprocess.Popen([*LAR, *RUN, "--domain-id", str(domain), *args],
                            env=graph_env(domain), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


def _finish(proc: subprocess.Popen[str], timeout_s: float = 300.0) -> tuple[int, str, str]:
    try:
        out, err = proc.communicate(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        _stop(proc)  # SIGINT first: the launcher stops its nodes (a SIGKILL orphans them)
        out, err = proc.communicate()
        raise AssertionError(f"lar run did not end within {timeout_s} s: {err[-2000:]}") from None
    return proc.returncode, out, err


def _intruder(domain: int) -> subprocess.Popen[str]:
    proc = subprocess.Popen([sys.executable, "-c", INTRUDER], env=graph_env(domain),
                            stdout=subprocess.PIPE, text=True)
    assert proc.stdout is not None and proc.stdout.readline().strip() == "published"
    return proc


def _stop(proc: subprocess.Popen[str]) -> None:
    if proc.poll() is None:
        proc.send_signal(signal.SIGCONT)
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout=40)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


def _platform(run_dir: Path) -> np.ndarray:
    d = load_histories(run_dir)
    assert d is not None
    return np.asarray(d["platform_position"])


@pytest.fixture(scope="module")
def alone(tmp_path_factory: pytest.TempPathFactory) -> np.ndarray:
    """Platform trajectory of seed 1 run alone [m]."""
    tmp = tmp_path_factory.mktemp("alone")
    code, _out, err = _finish(_lar(tmp, fresh_domain_id(), "--seed", "1",
                                   "--run-dir", str(tmp / "run")))
    assert code == 0, err
    return _platform(tmp / "run")


def test_second_graph_on_a_taken_domain_is_refused(tmp_path: Path, alone: np.ndarray) -> None:
    domain = fresh_domain_id()
    first = _lar(tmp_path, domain, "--seed", "1", "--run-dir", str(tmp_path / "a"))
    try:
        end = time.perf_counter() + 120  # the CLI validates the scenario, then claims
        while holder(domain) != first.pid:
            assert first.poll() is None and time.perf_counter() < end, first.communicate()[1]
            time.sleep(0.05)
        time.sleep(1.0)
        code, _out, err = _finish(_lar(tmp_path, domain, "--seed", "2",
                                       "--run-dir", str(tmp_path / "b")), 120.0)
        assert code == 2, err
        lines = err.strip().splitlines()
        assert len(lines) == 1, err
        assert f"ROS domain {domain} is in use by another graph (pid {first.pid})" in lines[0]
        assert not (tmp_path / "b" / "plant.log").exists()  # no node of its was started
        code, out, err = _finish(first)
    finally:
        _stop(first)
    assert code == 0, err
    assert json.loads(out)["domain_id"] == str(domain)
    np.testing.assert_array_equal(_platform(tmp_path / "a"), alone)  # not mixed


def test_foreign_latched_handshake_neither_starts_nor_changes_a_graph(
        tmp_path: Path, alone: np.ndarray) -> None:
    """Another graph's latched announcements and go are on the domain before any node of
    ours (the probe is switched off to let them in): every node still starts only after
    its own endpoints matched, on this graph's go, and the run equals the run alone."""
    domain = fresh_domain_id()
    intruder = _intruder(domain)
    try:
        out = run_graph(LaunchOptions("symmetric", clock=ClockMode.LOCKSTEP, duration=10.0,
                                      seed=1, domain_id=domain, probe_s=0.0,
                                      run_dir=tmp_path / "run"))
    finally:
        _stop(intruder)
    assert out.ok, out.message
    assert "plant@gforeign" in out.summary["foreign_handshakes"]
    assert "controller" in out.summary["foreign_handshakes"]  # the bare word: no id
    for role in ("plant", "gps", "winch", "controller"):  # not started by the foreign go
        assert "ready: all endpoints matched" in (tmp_path / "run" / f"{role}.log").read_text()
    np.testing.assert_array_equal(_platform(tmp_path / "run"), alone)


def test_foreign_node_on_an_asked_for_domain_is_refused(tmp_path: Path) -> None:
    domain = fresh_domain_id()
    intruder = _intruder(domain)
    try:
        code, _out, err = _finish(_lar(tmp_path, domain, "--run-dir", str(tmp_path / "run")),
                                  60.0)
    finally:
        _stop(intruder)
    assert code == 2, err
    assert err.strip().count("\n") == 0, err
    assert (f"ROS domain {domain} has ROS nodes that are not this graph's (lar_intruder)"
            in err), err


def _child(parent: int, module: str) -> int:
    """Pid of ``parent``'s child process running ``module``."""
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            ppid = int((entry / "stat").read_text().rsplit(")", 1)[1].split()[1])
            cmd = (entry / "cmdline").read_bytes().split(b"\0")
        except (OSError, IndexError, ValueError):
            continue
        if ppid == parent and module.encode() in cmd:
            return int(entry.name)
    raise AssertionError(f"no child {module} of {parent}")


def test_stalled_run_ends_with_a_named_error(tmp_path: Path) -> None:
    domain = fresh_domain_id()
    run_dir = tmp_path / "run"
    proc = subprocess.Popen(
        [*LAR, "run", "symmetric", "--duration", "600", "--no-plot", "--json",
         "--stall-timeout", "5", "--domain-id", str(domain), "--run-dir", str(run_dir)],
        env=graph_env(domain), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    plant = None
    try:
        with ri.session(domain) as node:  # the run is going: sim time passed 1 s
            end = time.perf_counter() + 120
            while True:
                assert proc.poll() is None and time.perf_counter() < end, proc.communicate()[1]
                try:
                    msg = ri.echo(node, "/clock", count=1, timeout_s=2.0)[0]
                except ri.IntrospectionError:
                    continue
                if msg.clock.sec >= 1:
                    break
        plant = _child(proc.pid, "lar_sim_node.nodes.plant_node")
        os.kill(plant, signal.SIGSTOP)
        t0 = time.perf_counter()
        code, out, err = _finish(proc, 60.0)
        waited = time.perf_counter() - t0
    finally:
        if plant is not None:
            with contextlib.suppress(ProcessLookupError):
                os.kill(plant, signal.SIGCONT)
        _stop(proc)
    assert code == 1, err
    line = err.strip().splitlines()[-1]
    assert line.startswith("lar run: error: stalled: no progress for "), err
    assert "--stall-timeout 5" in line and "looks stuck: plant (no heartbeat for" in line, line
    assert 5.0 <= waited < 40.0, waited
    summary = json.loads(out)
    assert summary["samples"] > 0  # the plant's histories were kept
    assert len(_platform(run_dir)) == summary["samples"]


def test_default_domain_skips_a_locked_and_a_busy_domain(tmp_path: Path,
                                                          monkeypatch: pytest.MonkeyPatch) -> None:
    """Without --domain-id the launcher passes over a domain another graph holds and one
    with a foreign publisher on it, and claims the next free one."""
    from lar_sim_node.launch import launcher, prepare
    from lar_sim_node.ros.domain_lock import claim_domain

    monkeypatch.setenv("ROS_DOMAIN_ID", os.environ.get("ROS_DOMAIN_ID", "0"))  # restored
    held = claim_domain(fresh_domain_id())
    busy = fresh_domain_id()
    free = fresh_domain_id()
    while free == busy:
        free = fresh_domain_id()
    intruder = _intruder(busy)
    picks = iter([held.domain, busy, free])
    monkeypatch.setattr(launcher, "fresh_domain_id", lambda: next(picks))
    plan = prepare(LaunchOptions("symmetric", duration=1.0, probe_s=5.0,
                                 run_dir=tmp_path / "run"))
    try:
        env, graph, lock = launcher._claim_domain(plan)
        try:
            assert lock.domain == free and env["ROS_DOMAIN_ID"] == str(free)
            assert holder(free) == os.getpid()
        finally:
            graph.close()
            lock.release()
    finally:
        held.release()
        _stop(intruder)
