"""One graph over two ``lar run`` processes (``--nodes``), here on one machine over loopback.

Each process is one "host" of the graph: the lead starts plant, GPS and drives, the
follower the controller; real node processes over Fast DDS (LOCALHOST discovery, one
domain). The lockstep result equals ``lar simulate`` (the in-process loop); a follower
that resolved another scenario is refused by both; a lead whose other host never comes
up names the missing role.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from lar_sim_node.config.loader import load_scenario
from lar_sim_node.ros.domain_lock import holder
from lar_sim_node.ros.env import fresh_domain_id, graph_env
from lar_sim_node.sim.chunks import load_histories
from lar_sim_node.sim.loop import run_in_process

pytestmark = pytest.mark.ros

LAR = [sys.executable, "-m", "lar_sim_node.cli"]
TURB = ("wind.speed_mps=6.0", "wind.turbulence_intensity=0.2")
LEAD = ("--nodes", "plant,gps,winch", "--lead", "--host-name", "hostA")
FOLLOW = ("--nodes", "controller", "--host-name", "hostB")


def _domain() -> int:
    """A free domain: from ``LAR_TEST_DOMAINS`` (``"40-49"``) when set, else any."""
    span = os.environ.get("LAR_TEST_DOMAINS", "")
    if span:
        lo, _, hi = span.partition("-")
        free = [d for d in range(int(lo), int(hi or lo) + 1) if holder(d) is None]
        if free:
            return free[0]
    return fresh_domain_id()


def _run(run_dir: Path, domain: int, gid: str, *args: str) -> subprocess.Popen[str]:
    return subprocess.Popen(
        [*LAR, "run", "calm", "--controller", "pid", "--no-plot", "--json",
         "--domain-id", str(domain), "--graph-id", gid, "--run-dir", str(run_dir), *args],
        env=graph_env(domain), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _finish(*procs: subprocess.Popen[str], timeout_s: float = 400.0
            ) -> list[tuple[int, str, str]]:
    out = []
    for proc in procs:
        try:
            stdout, stderr = proc.communicate(timeout=timeout_s)
        finally:
            if proc.poll() is None:
                proc.kill()
                proc.wait()
        out.append((proc.returncode, stdout, stderr))
    return out


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b)) / max(np.max(np.abs(a)), 1e-300))


def test_split_lockstep_equals_in_process(tmp_path: Path) -> None:
    T, domain = 10.0, _domain()
    common = ("--duration", str(T), "--seed", "4", *(a for o in TURB for a in ("--set", o)))
    follower = _run(tmp_path / "b", domain, "gsplit_eq", *common, *FOLLOW)  # first: waits
    lead = _run(tmp_path / "a", domain, "gsplit_eq", *common, *LEAD)
    (lc, lout, lerr), (fc, fout, ferr) = _finish(lead, follower)
    assert lc == 0 and fc == 0, (lerr[-2000:], ferr[-2000:])
    sc = load_scenario("calm", list(TURB))
    ref = run_in_process(sc, duration=T, controller="pid", seed=4).histories
    g = load_histories(tmp_path / "a")
    assert g is not None and g["t"].shape == ref["t"].shape == (10000,)
    for key in ("platform_position", "tether_tension_top", "payout", "payout_rate"):
        assert _rel(g[key], ref[key]) <= 1e-9, key
    with np.load(tmp_path / "b" / "controller.npz") as c:  # the follower's own folder
        n = len(ref["commands"])
        np.testing.assert_allclose(c["commands"][:n], ref["commands"], rtol=1e-9, atol=1e-15)
    assert np.abs(ref["commands"]).max() > 1e-3  # the remote controller did act
    s, f = json.loads(lout), json.loads(fout)
    assert s["lead"] is True and s["nodes"] == ["plant", "gps", "winch"]
    assert s["platform_std_m"] == pytest.approx(g["platform_position"].std(axis=0).tolist())
    assert s["hosts"]["hostB"]["roles"] == ["controller"] and s["dead_nodes"] == []
    assert f["lead"] is False and f["exit_codes"] == {"controller": 0}
    assert "platform_std_m" not in f and f["scenario_hash"] == s["scenario_hash"]
    assert sorted(p.name for p in (tmp_path / "a").glob("*.log")) == \
        ["gps.log", "plant.log", "winch.log"]
    assert [p.name for p in (tmp_path / "b").glob("*.log")] == ["controller.log"]


def test_split_realtime_completes(tmp_path: Path) -> None:
    domain = _domain()
    args = ("--clock", "realtime", "--duration", "3", "--rt-priority", "0")
    follower = _run(tmp_path / "b", domain, "gsplit_rt", *args, *FOLLOW)
    lead = _run(tmp_path / "a", domain, "gsplit_rt", *args, *LEAD)
    (lc, _lout, lerr), (fc, fout, ferr) = _finish(lead, follower)
    assert lc == 0 and fc == 0, (lerr[-1500:], ferr[-1500:])
    g = load_histories(tmp_path / "a")
    assert g is not None and len(g["t"]) == 3000
    with np.load(tmp_path / "b" / "controller.npz") as c:
        assert len(c["commands"]) >= 25  # the remote controller ran its 10 Hz ticks
        assert np.abs(c["commands"]).max() > 0.0
    assert json.loads(fout)["sim_time_s"] == pytest.approx(3.0, abs=0.05)


def test_scenario_hash_mismatch_is_refused_by_both(tmp_path: Path) -> None:
    domain = _domain()
    follower = _run(tmp_path / "b", domain, "gsplit_mm", "--duration", "5", "--seed", "5",
                    *FOLLOW)
    lead = _run(tmp_path / "a", domain, "gsplit_mm", "--duration", "5", "--seed", "4", *LEAD)
    results = _finish(lead, follower)
    hashes = set()
    for code, _out, err in results:
        assert code == 2, err[-1500:]
        line = err.strip().splitlines()[-1]
        assert "configuration error: graph gsplit_mm:" in line, line
        assert "hostA" in line and "hostB" in line and "--seed" in line, line
        found = re.findall(r"scenario hash ([0-9a-f]{16}).* ([0-9a-f]{16}): every host", line)
        assert found, line
        hashes |= set(found[0])
    assert len(hashes) == 2  # both hosts name the same two hashes
    assert load_histories(tmp_path / "a") is None  # nothing ran


def _pid_of(cmd_part: str) -> int:
    """Pid of the one process whose command line contains ``cmd_part``."""
    pids = []
    for d in Path("/proc").iterdir():
        try:
            cmd = (d / "cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
        except OSError:  # not a process, or it ended meanwhile
            continue
        if d.name.isdigit() and cmd_part in cmd:
            pids.append(int(d.name))
    assert len(pids) == 1, pids
    return pids[0]


def test_a_host_whose_node_dies_ends_every_host(tmp_path: Path) -> None:
    """The controller's host loses its node mid-run: it ends (exit 1, naming the node)
    and so does the lead, naming that host and why; the histories up to then are kept."""
    import signal
    import time

    from lar_sim_node.ros import introspect as ri

    domain = _domain()
    args = ("--duration", "600", "--grace", "1")
    follower = _run(tmp_path / "b", domain, "gsplit_kill", *args, *FOLLOW)
    lead = _run(tmp_path / "a", domain, "gsplit_kill", *args, *LEAD)
    try:
        with ri.session(domain) as node:
            end = time.perf_counter() + 300.0
            while time.perf_counter() < end and lead.poll() is None:
                try:
                    msg = ri.echo(node, "/clock", count=1, timeout_s=5.0)[0]
                except ri.IntrospectionError:
                    continue
                if msg.clock.sec >= 2:
                    break
        os.kill(_pid_of(f"controller_node --ros-args -r __node:=lar_controller "
                        f"--params-file {tmp_path / 'b'}"), signal.SIGKILL)
    finally:
        (lc, _lout, lerr), (fc, _fout, ferr) = _finish(lead, follower)
    assert fc == 1, ferr[-1500:]
    assert "node 'controller' (exit -9) died during the run" in ferr.strip().splitlines()[-1]
    line = lerr.strip().splitlines()[-1]
    assert lc == 1 and line.startswith("lar run: error: host 'hostB' (controller) ended "
                                       "during the run: node 'controller' (exit -9) died"), line
    g = load_histories(tmp_path / "a")
    assert g is not None and 2.0 <= g["t"][-1] < 600.0


def test_missing_host_is_named_after_the_timeout(tmp_path: Path) -> None:
    domain = _domain()
    lead = _run(tmp_path / "a", domain, "gsplit_to", "--duration", "5", "--ready-timeout",
                "20", *LEAD)
    [(code, _out, err)] = _finish(lead)
    assert code == 1, err[-1500:]
    line = err.strip().splitlines()[-1]
    assert line.startswith("lar run: error: graph not ready after 20 s: no host runs "
                           "controller;"), line
    assert "hostA" in line


def test_two_hosts_of_one_name_are_refused(tmp_path: Path) -> None:
    domain = _domain()
    follower = _run(tmp_path / "b", domain, "gsplit_nm", "--duration", "5", "--nodes",
                    "controller", "--host-name", "hostA")
    lead = _run(tmp_path / "a", domain, "gsplit_nm", "--duration", "5", *LEAD)
    for code, _out, err in _finish(lead, follower):
        line = err.strip().splitlines()[-1]
        assert code == 2 and "two hosts named 'hostA'" in line, line
