"""Process lifetime of a graph: no node outlives a SIGKILLed launcher; the bag is kept."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from lar_sim_node.ros import introspect as ri
from lar_sim_node.ros.env import fresh_domain_id, graph_env

pytestmark = pytest.mark.ros

LAR = [sys.executable, "-m", "lar_sim_node.cli"]


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (FileNotFoundError, ProcessLookupError):
        return False
    return state != "Z"


def _children(pid: int) -> list[int]:
    return [int(p) for p in Path(f"/proc/{pid}/task/{pid}/children").read_text().split()]


def _wait_clock(domain: int, t: float, proc: subprocess.Popen[str]) -> None:
    end = time.perf_counter() + 180
    with ri.session(domain) as node:
        while time.perf_counter() < end:
            assert proc.poll() is None, proc.communicate()[1][-2000:]
            try:
                msg = ri.echo(node, "/clock", count=1, timeout_s=5.0)[0]
            except ri.IntrospectionError:
                continue
            if msg.clock.sec + msg.clock.nanosec * 1e-9 >= t:
                return
    raise AssertionError(f"sim time did not reach {t} s")


def test_sigkilled_launcher_leaves_no_process_and_a_readable_bag(tmp_path: Path) -> None:
    from rosbags.highlevel import AnyReader

    domain = fresh_domain_id()
    bag, run_dir = tmp_path / "out_bag", tmp_path / "run"
    proc = subprocess.Popen(
        [*LAR, "run", "calm", "--controller", "pid", "--duration", "600", "--domain-id",
         str(domain), "--run-dir", str(run_dir), "--record", str(bag), "--no-plot"],
        env=graph_env(domain), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    kids: list[int] = []
    try:
        _wait_clock(domain, 2.0, proc)
        kids = _children(proc.pid)
        assert len(kids) == 5  # plant, gps, winch, controller, recorder
        proc.kill()  # SIGKILL: the launcher runs no stop sequence at all
        proc.communicate(timeout=30)
        t0 = time.perf_counter()
        while any(_alive(p) for p in kids) and time.perf_counter() - t0 < 10.0:
            time.sleep(0.1)
        left = [p for p in kids if _alive(p)]
        assert not left, f"orphans after {time.perf_counter() - t0:.1f} s: {left}"
        assert time.perf_counter() - t0 < 6.0
    finally:
        for p in [*kids, proc.pid]:
            if _alive(p):
                os.kill(p, signal.SIGKILL)
    # the recorder finalised its bag: an independent reader gets what was recorded
    with AnyReader([bag]) as reader:
        topics = {c.topic for c in reader.connections}
        n = sum(1 for _ in reader.messages())
        assert reader.duration > 1.5e9  # ns: at least the 2 s of sim time seen
    assert n > 1000
    assert {"/clock", "/lar/winch/commands"} <= topics
    # and the plant saved what it had simulated
    assert (run_dir / "plant_timing.json").exists()


def test_sigkilled_plant_keeps_its_histories_but_the_last_part(tmp_path: Path) -> None:
    import json

    from lar_sim_node.sim.chunks import CHUNK_ROWS, load_histories

    domain = fresh_domain_id()
    run_dir = tmp_path / "run"
    proc = subprocess.Popen(
        [*LAR, "run", "calm", "--controller", "pid", "--duration", "600", "--domain-id",
         str(domain), "--run-dir", str(run_dir), "--json", "--no-plot", "--grace", "1"],
        env=graph_env(domain), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        _wait_clock(domain, 12.0, proc)
        plant = next(p for p in _children(proc.pid)
                     if b"plant_node" in Path(f"/proc/{p}/cmdline").read_bytes())
        os.kill(plant, signal.SIGKILL)  # no chance to save anything at the end
        out, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 1 and "'plant' (exit -9)" in err, err[-2000:]
    summary = json.loads(out)
    hist = load_histories(run_dir)
    assert hist is not None
    n = len(hist["t"])
    # every complete part survived (>= 10 s of the >= 12 s simulated), only whole parts
    assert n >= 2 * CHUNK_ROWS and n % CHUNK_ROWS == 0
    assert summary["samples"] == n
    assert hist["t"][-1] == pytest.approx(n * 1e-3)
