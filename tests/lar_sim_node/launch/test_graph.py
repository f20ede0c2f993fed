"""The ROS 2 graph with real node processes over Fast DDS on loopback (short runs)."""

from __future__ import annotations

import itertools
import json
import re
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from lar_msgs.inbox import ClockMode
from lar_sim_node.config.loader import load_scenario
from lar_sim_node.launch import LaunchOptions, run_graph
from lar_sim_node.ros import introspect as ri
from lar_sim_node.ros.env import fresh_domain_id, graph_env
from lar_sim_node.sim.loop import run_in_process

pytestmark = pytest.mark.ros

TURB = ("wind.speed_mps=6.0", "wind.turbulence_intensity=0.2")
LAR = [sys.executable, "-m", "lar_sim_node.cli"]


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b)) / max(np.max(np.abs(a)), 1e-300))


def test_lockstep_equals_in_process_and_pid_beats_none(tmp_path: Path) -> None:
    T = 30.0
    out = run_graph(LaunchOptions("calm", overrides=TURB, controller="pid", duration=T,
                                  seed=4, run_dir=tmp_path / "run"))
    assert out.ok, out.message
    assert out.result is not None
    sc = load_scenario("calm", list(TURB))
    ref = run_in_process(sc, duration=T, controller="pid", seed=4)
    g, r = out.result.histories, ref.histories
    assert g["t"].shape == r["t"].shape == (30000,)
    for key in ("platform_position", "tether_tension_top", "payout", "payout_rate",
                "leash_tension"):
        assert _rel(g[key], r[key]) <= 1e-9, key
    n = len(r["commands"])
    np.testing.assert_allclose(g["commands"][:n], r["commands"], rtol=1e-9, atol=1e-15)
    assert np.abs(r["commands"]).max() > 1e-3  # the controller did act
    # the field PID reduces the platform motion against no control (turbulent wind)
    none = run_in_process(sc, duration=T, controller="none", seed=4)
    skip = 5000
    std_pid = g["platform_position"][skip:].std(axis=0)
    std_none = none.histories["platform_position"][skip:].std(axis=0)
    assert np.linalg.norm(std_pid) < 0.9 * np.linalg.norm(std_none), (std_pid, std_none)
    s = out.summary
    assert s["platform_std_m"] == pytest.approx(g["platform_position"].std(axis=0).tolist())
    assert s["rtf"] > 0.5 and s["watchdog_tripped"] is False and s["dead_nodes"] == []
    logs = sorted(p.name for p in (tmp_path / "run").glob("*.log"))
    assert logs == ["controller.log", "gps.log", "plant.log", "winch.log"]


def _start_run(tmp_path: Path, domain: int, duration: float) -> subprocess.Popen[str]:
    return subprocess.Popen(
        [*LAR, "run", "calm", "--controller", "pid", "--duration", str(duration), "--json",
         "--domain-id", str(domain), "--run-dir", str(tmp_path / "run"), "--grace", "3"],
        env=graph_env(domain), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _wait_sim_time(node: object, t: float, proc: subprocess.Popen[str] | None = None,
                   timeout_s: float = 120.0) -> float:
    """Wait until /clock reaches ``t`` [s]; fail with the run's stderr if ``proc`` ended."""
    end = time.perf_counter() + timeout_s
    while time.perf_counter() < end:
        if proc is not None and proc.poll() is not None:
            _out, err = proc.communicate()
            raise AssertionError(f"the run ended (exit {proc.returncode}) before sim time "
                                 f"{t} s:\n{err[-2000:]}")
        try:
            msg = ri.echo(node, "/clock", count=1, timeout_s=5.0)[0]
        except ri.IntrospectionError:
            continue
        now = msg.clock.sec + msg.clock.nanosec * 1e-9
        if now >= t:
            return now
    raise AssertionError(f"sim time did not reach {t} s within {timeout_s} s")


def _interrupt(proc: subprocess.Popen[str]) -> tuple[str, str]:
    """Ctrl-C the run (a clean stop that keeps the histories) and collect its output."""
    proc.send_signal(signal.SIGINT)
    return proc.communicate(timeout=120)


def test_gain_changed_through_parameters_takes_effect(tmp_path: Path) -> None:
    domain = fresh_domain_id()
    proc = _start_run(tmp_path, domain, 600.0)  # long enough under any load; stopped below
    try:
        env = graph_env(domain)
        with ri.session(domain) as node:
            _wait_sim_time(node, 1.0, proc)
        got = subprocess.run([*LAR, "param", "get", "controller", "kp", "--domain-id",
                              str(domain)], capture_output=True, text=True, env=env,
                             timeout=60, check=False)
        assert got.returncode == 0, got.stderr
        assert json.loads(got.stdout) == 0.3  # the Table 5.2 gain the run started with
        topics = subprocess.run([*LAR, "topic", "list", "--wait", "30", "--domain-id",
                                 str(domain)], capture_output=True, text=True, env=env,
                                timeout=60, check=False)
        assert "/lar/winch/state  [sensor_msgs/msg/JointState]" in topics.stdout
        _check_node_manners(domain, env, proc)
        with ri.session(domain) as node:
            t_before = _wait_sim_time(node, 2.0, proc)
            ri.set_param(node, "controller", "kp", 0.9)
            t_change = _wait_sim_time(node, 0.0, proc)
            # refused by the descriptor's range (rclpy) or by the schema (the node)
            with pytest.raises(ri.IntrospectionError,
                               match=r"kp.*(must be >= 0|out of range Min: 0\.0)"):
                ri.set_param(node, "controller", "kp", -1.0)
            assert ri.get_param(node, "controller", "kp") == 0.9
            _wait_sim_time(node, t_change + 2.0, proc)
        proc.send_signal(signal.SIGINT)  # Ctrl-C: clean stop, partial results kept
        _stdout, stderr = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130 and "interrupted" in stderr
    ctrl = np.load(tmp_path / "run" / "controller.npz")
    n = len(ctrl["control_t"]) - 1
    assert n > 20
    ref = run_in_process(load_scenario("calm"), duration=(n + 1) / 10.0, controller="pid")
    diff = np.abs(ctrl["commands"][:n] - ref.histories["commands"][:n]).max(axis=1)
    first = int(np.argmax(diff > 0))
    assert diff.max() > 0 and first > 0  # identical until the change, different after
    t_first = float(ref.histories["control_t"][first])
    assert t_before - 0.2 <= t_first <= t_change + 0.5


def _check_node_manners(domain: int, env: dict[str, str],
                        proc: subprocess.Popen[str]) -> None:
    """Descriptors from the gain schema, ``lar param list|describe|dump``, the nodes'
    1 Hz heartbeats on /diagnostics and the single-instant winch JointState."""
    def lar(*args: str) -> str:
        r = subprocess.run([*LAR, "param", *args, "--domain-id", str(domain)],
                           capture_output=True, text=True, env=env, timeout=60, check=False)
        assert r.returncode == 0, r.stderr
        return r.stdout

    names = lar("list", "controller").split()
    assert {"kp", "ki", "kd", "setpoint", "controller", "use_sim_time"} <= set(names)
    rows = {r["name"]: r for r in json.loads(lar("describe", "controller", "kp",
                                                 "anti_windup", "rate_hz", "--json"))}
    assert rows["kp"]["type"] == "double" and rows["kp"]["range"] == [0.0, float("inf")]
    assert "K_P" in rows["kp"]["description"] and "[1/s]" in rows["kp"]["description"]
    assert "back_calculation" in rows["anti_windup"]["constraints"]
    assert "[Hz]" in rows["rate_hz"]["description"]
    assert "read-only while running" in rows["rate_hz"]["constraints"]
    import yaml

    dump = yaml.safe_load(lar("dump", "controller"))["lar_controller"]["ros__parameters"]
    assert dump["kp"] == 0.3 and dump["use_sim_time"] is True and dump["rate_hz"] == 10.0
    with ri.session(domain) as node:
        _wait_sim_time(node, 1.0, proc)
        js = ri.echo(node, "/lar/winch/joint_states", count=5, timeout_s=30.0)
        diags = ri.echo(node, "/diagnostics", count=12, timeout_s=30.0)
    stamps = [m.header.stamp.sec + m.header.stamp.nanosec * 1e-9 for m in js]
    assert all(list(m.name) == ["winch_1", "winch_2", "winch_3"] for m in js)
    assert all(len(m.position) == len(m.velocity) == 3 for m in js)
    np.testing.assert_allclose(np.diff(stamps), 0.01, atol=1e-6)  # 100 Hz of sim time
    beats = {s.name for m in diags for s in m.status if s.level == b"\x00"}
    assert {"plant: status", "gps: status", "winch: status", "controller: status"} <= beats


def _child_pid(parent: int, module: str) -> int:
    for _ in range(200):
        kids = Path(f"/proc/{parent}/task/{parent}/children").read_text().split()
        for pid in kids:
            cmdline = Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode()
            if module in cmdline:
                return int(pid)
        time.sleep(0.1)
    raise AssertionError(f"no child running {module}")


def test_killed_controller_trips_watchdog_and_is_named(tmp_path: Path) -> None:
    domain = fresh_domain_id()
    proc = _start_run(tmp_path, domain, 600.0)  # ends when the controller dies
    try:
        with ri.session(domain) as node:
            _wait_sim_time(node, 1.0, proc)
        pid = _child_pid(proc.pid, "lar_controller.nodes.controller_node")
        import os

        os.kill(pid, signal.SIGKILL)
        stdout, stderr = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 1
    assert "node 'controller' (exit -9) died during the run" in stderr
    summary = json.loads(stdout)
    assert summary["dead_nodes"] == ["controller"]
    assert summary["watchdog_tripped"] is True
    assert any("winch: watchdog" in w for w in summary["warnings"])
    assert summary["exit_codes"]["plant"] is not None


def test_realtime_run_reports_timing(tmp_path: Path) -> None:
    out = run_graph(LaunchOptions("calm", controller="pid", duration=4.0,
                                  clock=ClockMode.REALTIME, run_dir=tmp_path / "rt"))
    assert out.ok, out.message
    s = out.summary
    assert 0.7 < float(s["rtf"]) < 1.05  # type: ignore[arg-type]
    assert 0.0 <= float(s["late_steps_fraction"]) <= 1.0  # type: ignore[arg-type]
    assert float(s["step_lateness_p99_ms"]) >= 0.0  # type: ignore[arg-type]
    assert float(s["step_lateness_max_ms"]) >= float(s["step_lateness_p99_ms"])  # type: ignore[arg-type]
    # default options: SCHED_FIFO where permitted, else the default scheduler and why
    rt = s["realtime"]
    assert isinstance(rt, dict) and rt["gc"] and rt["wait"]
    assert (rt["scheduler"], rt["priority"], rt["notice"]) == ("SCHED_FIFO", 20, None) \
        or (rt["scheduler"] == "default" and "not permitted" in rt["notice"])
    assert out.result is not None and len(out.result.histories["commands"]) >= 20


def test_record_gets_every_message_from_the_start(tmp_path: Path,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    # the recorder is part of the handshake: nothing published before it matched is lost;
    # the bag is in sim time (header stamps), carries the provenance and equals, message
    # for message, the bag `lar simulate --record` writes for the same run
    from collections import defaultdict

    from lar_sim_node.cli import main
    from lar_sim_node.io.bag import default_typestore, read_messages
    from lar_sim_node.io.provenance import bag_provenance
    from lar_sim_node.io.recorder import has_header, header_stamp_ns
    from lar_sim_node.io.sim_bag import SimBagRecorder

    run, bag = tmp_path / "run", tmp_path / "bag"
    assert main(["run", "calm", "--controller", "pid", "--duration", "2", "--run-dir", str(run),
                 "--record", str(bag), "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    stats = json.loads((run / "recorder_stats.json").read_text())["messages"]
    assert stats["/lar/truth/platform"] == 200  # 100 Hz from t = 0.01 s
    assert stats["/lar/gps/platform"] == 20  # 10 Hz from t = 0.1 s
    assert stats["/lar/load_cells"] == 20
    assert stats["/lar/winch/state"] >= 20  # one batch per control period
    assert (bag / "metadata.yaml").exists()
    png = Path(rep["summary_png"])  # lar run draws its picture into the run folder
    assert png == run / "summary.png" and png.read_bytes()[:4] == b"\x89PNG"
    prov = bag_provenance(bag)
    assert prov is not None and prov.producer == "lar run" and prov.clock == "lockstep"
    assert prov.params_yaml == (run / "params.yaml").read_text() and prov.controller == "pid"
    graph: dict[str, list[tuple[int, bytes]]] = defaultdict(list)
    for m in read_messages(bag):
        graph[m.topic].append((m.t_ns, m.data))
        # sim time, never the wall clock; the drives' last batch covers the period after T
        # (its single-instant joint states up to T + 0.1 s)
        assert 0 <= m.t_ns <= 2_100_000_000, m.topic
        assert m.t_ns % 1_000_000 == 0, m.topic  # the plant's 1 ms grid
        if has_header(m.msgtype):
            assert m.t_ns == header_stamp_ns(m.data), m.topic
    truth = [t for t, _ in graph["/lar/truth/platform"]]
    assert len(set(truth)) == len(truth) == 200  # no two 100 Hz samples share a log time
    sc = load_scenario("calm", [])
    with SimBagRecorder(tmp_path / "sim", drive_rate_hz=sc.winch.rate_hz,
                        winches=sc.geometry.winch_positions()) as rec:
        run_in_process(sc, duration=2.0, seed=prov.seed, controller="pid", observer=rec)
    sim: dict[str, list[tuple[int, bytes]]] = defaultdict(list)
    for m in read_messages(tmp_path / "sim"):
        sim[m.topic].append((m.t_ns, m.data))
    assert set(graph) - set(sim) <= {"/lar/graph/ready", "/lar/graph/start", "/diagnostics"}
    for topic, rows in sim.items():  # same bytes at the same log times
        assert graph[topic] == rows, topic
    # the 3D scene on replay: /tf at every truth sample, the markers at 10 Hz
    ts = default_typestore()
    assert [t for t, _ in graph["/tf"]] == truth
    def position(topic: str) -> tuple[float, float, float]:
        p = ts.deserialize_cdr(graph[topic][-1][1], "geometry_msgs/msg/PoseStamped").pose
        return (p.position.x, p.position.y, p.position.z)

    platform, aerostat = position("/lar/truth/platform"), position("/lar/truth/aerostat")
    body = bool(np.all(np.isfinite(aerostat)))  # the calm case's aerostat may be prescribed
    tf = ts.deserialize_cdr(graph["/tf"][-1][1], "tf2_msgs/msg/TFMessage")
    frames = [(x.header.frame_id, x.child_frame_id) for x in tf.transforms]
    assert frames == [("map", "lar_world"), ("lar_world", "lar_platform")] + (
        [("lar_world", "lar_aerostat")] if body else [])
    at = [(x.transform.translation.x, x.transform.translation.y, x.transform.translation.z)
          for x in tf.transforms]
    assert at[1] == platform and (not body or at[2] == aerostat)
    markers = graph["/lar/scene/markers"]
    assert [t for t, _ in markers] == [10_000_000, *range(100_000_000, 2_000_000_001,
                                                          100_000_000)]  # 10 Hz
    arr = ts.deserialize_cdr(markers[-1][1], "visualization_msgs/msg/MarkerArray")
    names = sorted(x.ns for x in arr.markers)
    assert names == sorted(["platform", "tether_1", "tether_2", "tether_3", "winch_1",
                            "winch_2", "winch_3"] + (["aerostat", "leash"] if body else []))


def test_respawned_controller_takes_over(tmp_path: Path) -> None:
    # 120 s of sim time: the plant freewheels while the new controller process starts and
    # discovers the graph (seconds of wall time on a loaded machine); 40 s was flaky in CI
    domain = fresh_domain_id()
    proc = subprocess.Popen(
        [*LAR, "run", "calm", "--controller", "pid", "--duration", "120", "--json",
         "--domain-id", str(domain), "--run-dir", str(tmp_path / "run"), "--respawn", "1"],
        env=graph_env(domain), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        with ri.session(domain) as node:
            _wait_sim_time(node, 1.0, proc)
        import os

        os.kill(_child_pid(proc.pid, "lar_controller.nodes.controller_node"), signal.SIGKILL)
        stdout, stderr = proc.communicate(timeout=300)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, stderr
    summary = json.loads(stdout)
    assert summary["respawns"] == {"controller": 1}
    assert any("respawned (1/1)" in w for w in summary["warnings"])
    ctrl = np.load(tmp_path / "run" / "controller.npz")  # written by the new controller
    assert len(ctrl["control_t"]) > 10 and ctrl["control_t"][0] > 1.0
    # after a few ticks of resynchronisation, one tick per control period again; a tick
    # may be missed only where the drives reported waiting out their command timeout
    # (a stall of the new controller on a loaded machine): every gap must be explained
    t_new = ctrl["control_t"][len(ctrl["control_t"]) // 2:]
    reported = [float(m.group(1)) for w in summary["warnings"]
                if (m := re.search(r"no command for tick t = ([0-9.]+) s", w))]
    gaps = [(a, b) for a, b in itertools.pairwise(t_new) if b - a != pytest.approx(0.1)]
    unexplained = [(a, b) for a, b in gaps if not any(a < t < b for t in reported)]
    assert not unexplained, (unexplained, reported)
    assert len(gaps) <= len(t_new) // 10  # the new controller answers nearly every tick


def test_lockstep_with_gps_latency_equals_in_process(tmp_path: Path) -> None:
    out = run_graph(LaunchOptions("calm", controller="pid", duration=2.0, gps_latency=0.05,
                                  run_dir=tmp_path / "run"))
    assert out.ok, out.message
    assert out.result is not None
    ref = run_in_process(load_scenario("calm"), duration=2.0, controller="pid",
                         gps_latency=0.05)
    assert _rel(out.result.histories["platform_position"],
                ref.histories["platform_position"]) <= 1e-9
    n = len(ref.histories["commands"])
    np.testing.assert_array_equal(out.result.histories["commands"][:n],
                                  ref.histories["commands"])
    # the first tick (0.1 s) had no released fix yet: the controller ran from 0.2 s on
    assert ref.histories["control_t"][0] == pytest.approx(0.2)


def _switch_during_run(tmp_path: Path, run_args: list[str], before_s: float,
                       switch: Callable[[object], None], after_s: float) -> tuple[str, float]:
    """Start a long PID run, call ``switch(node)`` at sim time ``before_s``, let it run
    ``after_s`` more and stop it with Ctrl-C; return the run's stdout and the sim time
    just after the switch was acknowledged. A long run stopped once the switch is seen:
    a short one could end before this process has discovered the graph under load."""
    domain = fresh_domain_id()
    proc = subprocess.Popen(
        [*LAR, "run", *run_args, "--controller", "pid", "--duration", "600", "--json",
         "--domain-id", str(domain), "--run-dir", str(tmp_path / "run")],
        env=graph_env(domain), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        with ri.session(domain) as node:
            _wait_sim_time(node, before_s, proc)
            switch(node)
            t_set = _wait_sim_time(node, 0.0, proc)
            _wait_sim_time(node, t_set + after_s, proc)
        stdout, stderr = _interrupt(proc)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130 and "interrupted" in stderr, stderr
    return stdout, t_set


def test_controller_switch_through_the_parameter_service(tmp_path: Path) -> None:
    """PID → none mid-run via SetParameters: commands stop at the next tick, bumplessly."""

    def switch(node: object) -> None:
        with pytest.raises(ri.IntrospectionError, match=r"unknown controller|not registered"):
            ri.set_param(node, "controller", "controller", "no_such_law")
        ri.set_param(node, "controller", "controller", "none")

    _stdout, t_set = _switch_during_run(
        tmp_path, ["calm", "--set", "wind.speed_mps=6", "--set", "wind.turbulence_intensity=0.2"],
        3.0, switch, 12.0)
    ctrl = np.load(tmp_path / "run" / "controller.npz")
    t, cmd = ctrl["control_t"], ctrl["commands"]
    assert np.any(np.abs(cmd[t < 3.0]) > 1e-6)  # the PID was acting
    k = int(np.argmax(np.all(cmd == 0.0, axis=1) & (t > 3.0)))
    assert 3.0 < t[k] <= t_set + 0.2  # at the tick after the set was acknowledged
    late = t >= t[k]
    assert late.sum() > 100 and np.all(cmd[late] == 0.0)  # then none, to the end


def test_switch_pid_to_ff_lqg_mid_run(tmp_path: Path) -> None:
    """Run-time switch: PID → FF+LQG at the next tick, bumplessly, on the chapter-6 case."""
    from lar_sim_node.design.gain_design import resolve_controller_params

    sc = load_scenario("chapter6_may27")
    gains = resolve_controller_params(sc, "ff_lqg", {})["gains"]  # cached design

    def switch(node: object) -> None:
        ri.set_param(node, "controller", "gains", str(gains))
        ri.set_param(node, "controller", "controller", "ff_lqg")

    stdout, t_set = _switch_during_run(tmp_path, ["chapter6_may27"], 5.0, switch, 5.0)
    assert json.loads(stdout)["dead_nodes"] == []
    ctrl = np.load(tmp_path / "run" / "controller.npz")
    active, t, cmd = ctrl["active_controller"], ctrl["control_t"], ctrl["commands"]
    assert active[0] == "pid" and active[-1] == "ff_lqg"
    k = int(np.argmax(active == "ff_lqg"))
    assert 5.0 <= t[k] <= t_set + 0.2  # at the tick after the set was acknowledged
    assert np.all(active[k:] == "ff_lqg") and np.all(active[:k] == "pid")
    # bumpless: the first FF+LQG command continues from the last PID one within the
    # drive's acceleration limit over one 10 Hz period
    assert np.max(np.abs(cmd[k] - cmd[k - 1])) <= 5.0 * 0.1 + 1e-9
    assert np.max(np.abs(cmd[k + 5:])) > 0.0  # and it acts
