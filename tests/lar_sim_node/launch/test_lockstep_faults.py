"""A stalled controller and a rogue commander in real graphs over Fast DDS on loopback.

The stall: SIGSTOP of the controller process for 3 s, longer than the drives wait for a
command (1 s under the launcher); after SIGCONT the controller must answer again within a
few control periods of the drives' tick at that moment, the run must then be back in
lockstep (every tick answered) and report the stall, and no valid message may be
dropped as malformed on the way (docs/graph.md, "Middleware profile"). The rogue: a
process of its own publishing ``Float64MultiArray`` commands of 100 m/s on
``/lar/winch/commands``; the drives must ignore and report it (a lockstep run ends with
an error naming it).
"""

from __future__ import annotations

import contextlib
import json
import os
import re
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from lar_sim_node.config.loader import load_scenario
from lar_sim_node.ros import introspect as ri
from lar_sim_node.ros.env import fresh_domain_id, graph_env
from lar_sim_node.sim.chunks import load_histories
from lar_sim_node.sim.loop import run_in_process

pytestmark = pytest.mark.ros

LAR = [sys.executable, "-m", "lar_sim_node.cli"]
TURB = ("wind.speed_mps=6.0", "wind.turbulence_intensity=0.2")

ROGUE = """
import time
import rclpy
from rclpy.qos import QoSProfile
from std_msgs.msg import Float64MultiArray

rclpy.init()
node = rclpy.create_node("rogue_commander")
pub = node.create_publisher(Float64MultiArray, "/lar/winch/commands", QoSProfile(depth=1000))
while rclpy.ok():
    pub.publish(Float64MultiArray(data=[100.0, 100.0, 100.0]))  # 100 m/s
    time.sleep(0.01)
"""


def _domain() -> int:
    """The environment's ``ROS_DOMAIN_ID`` (as the other graph tests), else a fresh one."""
    return int(os.environ.get("ROS_DOMAIN_ID") or fresh_domain_id())


def _run(tmp_path: Path, domain: int, *args: str) -> subprocess.Popen[str]:
    return subprocess.Popen(
        [*LAR, "run", "calm", *(a for o in TURB for a in ("--set", o)), "--controller", "pid",
         "--seed", "4", "--json", "--no-plot", "--domain-id", str(domain),
         "--run-dir", str(tmp_path / "run"), *args],
        env=graph_env(domain), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _child_pid(parent: int, module: str) -> int:
    for _ in range(300):
        for pid in Path(f"/proc/{parent}/task/{parent}/children").read_text().split():
            cmdline = Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode()
            if module in cmdline:
                return int(pid)
        time.sleep(0.1)
    raise AssertionError(f"no child running {module}")


def _wait_sim_time(domain: int, t: float, proc: subprocess.Popen[str]) -> float:
    """Wait until ``/clock`` reaches ``t`` [s]; fail with the run's stderr if it ended."""
    end = time.perf_counter() + 180.0
    with ri.session(domain) as node:
        while time.perf_counter() < end:
            if proc.poll() is not None:
                raise AssertionError(f"the run ended (exit {proc.returncode}) before sim "
                                     f"time {t} s:\n{proc.communicate()[1][-2000:]}")
            try:
                msg = ri.echo(node, "/clock", count=1, timeout_s=5.0)[0]
            except ri.IntrospectionError:
                continue
            now = float(msg.clock.sec + msg.clock.nanosec * 1e-9)
            if now >= t:
                return now
    raise AssertionError(f"sim time did not reach {t} s")


class _Wire:
    """``/clock`` and ``/lar/winch/commands`` as they arrive, with the arrival time
    (``time.perf_counter``), from a node of the test's own spun in a thread."""

    def __init__(self) -> None:
        self.lock = threading.Lock()
        self.clock: list[tuple[float, float]] = []  # (wall, sim time [s])
        self.commands: list[tuple[float, int | None]] = []  # (wall, tick)

    def matched(self) -> bool:
        """True once both topics have come in (the plant's and the controller's writers
        matched)."""
        with self.lock:
            return bool(self.clock) and bool(self.commands)

    def clock_at(self, wall: float) -> float:
        """The newest ``/clock`` received by ``wall`` [s]."""
        with self.lock:
            return max((t for w, t in self.clock if w <= wall), default=-1.0)

    def commands_after(self, wall: float) -> list[int | None]:
        """Ticks of the commands received after ``wall``, in arrival order."""
        with self.lock:
            return [k for w, k in self.commands if w > wall]

    def around(self, start: float, end: float) -> str:
        """What arrived between ``start`` and ``end`` (wall time from ``start`` [s])."""
        with self.lock:
            rows = [(w, f"clock {t:.1f}") for w, t in self.clock if start <= w <= end]
            rows += [(w, f"tick {k}") for w, k in self.commands if start <= w <= end]
        return ", ".join(f"{w - start:+.3f} {what}" for w, what in sorted(rows))


@contextlib.contextmanager
def _listen(domain: int) -> Iterator[_Wire]:
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from rosgraph_msgs.msg import Clock
    from std_msgs.msg import Float64MultiArray

    from lar_msgs import convert as cv

    wire, stop = _Wire(), threading.Event()
    with ri.session(domain) as node:
        qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)

        def on_clock(m: Any) -> None:
            with wire.lock:
                wire.clock.append((time.perf_counter(), m.clock.sec + m.clock.nanosec * 1e-9))

        def on_command(m: Any) -> None:
            with wire.lock:
                wire.commands.append((time.perf_counter(), cv.command_tick(m)))

        node.create_subscription(Clock, "/clock", on_clock, qos)
        node.create_subscription(Float64MultiArray, "/lar/winch/commands", on_command, qos)
        ex = SingleThreadedExecutor(context=node.context)
        ex.add_node(node)

        def spin() -> None:
            while not stop.is_set():
                ex.spin_once(timeout_sec=0.05)

        th = threading.Thread(target=spin, daemon=True)
        th.start()
        try:
            yield wire
        finally:
            stop.set()
            th.join(timeout=5.0)
            ex.shutdown()


#: How many control periods after the drives' tick at SIGCONT the controller may take to
#: be obeyed again. The drives run on at real time while it is lost, so this is wall
#: time: 10 periods = 1 s, against a recovery of the heartbeat period (20 ms, the graph's
#: Fast DDS profile) + the repair round trip (~10 ms) + working through up to ~30 ticks
#: of backlog (up to ~0.2 s on a loaded 2-core machine; measured 0-2 periods in all), so
#: a CI machine several times slower still passes. Fast DDS's default 3 s heartbeat made
#: it 20-29 periods (and fails this test).
RECOVERY_PERIODS = 10


def test_lockstep_recovers_within_a_period_after_a_controller_stall(tmp_path: Path) -> None:
    domain = _domain()
    T = 180.0  # long: the listener matches the graph while it runs at ~10x real time
    proc = _run(tmp_path, domain, "--duration", str(T))
    try:
        _wait_sim_time(domain, 2.0, proc)  # running: the listener is no foreign node now
        with _listen(domain) as wire:
            while not wire.matched():  # before the stop: a stopped node cannot match
                assert proc.poll() is None, proc.communicate()[1][-2000:]
                time.sleep(0.01)
            pid = _child_pid(proc.pid, "lar_controller.nodes.controller_node")
            stop = time.perf_counter()
            os.kill(pid, signal.SIGSTOP)
            time.sleep(3.0)
            cont = time.perf_counter()  # before: the answer can beat this thread's GIL turn
            os.kill(pid, signal.SIGCONT)
            stdout, stderr = proc.communicate(timeout=600)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, stderr  # a stall is a warning (docs/graph.md)
    summary = json.loads(stdout)
    warnings = summary["warnings"]
    # no valid message dropped as malformed (a stale /clock must not make a winch state
    # "ahead of the node's time")
    assert summary["dropped_messages"] == {}, summary["dropped_messages"]
    lost = [w for w in warnings if "winch: controller: no command for tick" in w]
    back = [w for w in warnings if "winch: controller: commands again after a stall" in w]
    assert len(lost) == 1 and len(back) == 1, warnings
    resume = int(re.search(r"again from tick (\d+)", back[0]).group(1))  # type: ignore[union-attr]
    back_t = float(back[0].split()[0].removeprefix("t="))
    assert 0.0 <= resume / 10.0 - back_t <= 0.1 + 1e-9  # waiting again within one period
    # the drives' tick when the controller came back (the plant had reached it), and the
    # first command after that the drives obeyed: the one for the resume tick
    assert wire.clock_at(stop) < T - 30.0  # the stall and the resumed lockstep are in the run
    tick_at_cont = round(wire.clock_at(cont) * 10.0)
    ticks = wire.commands_after(cont)
    obeyed = [k for k in ticks if k is not None and k >= resume]
    seen = wire.around(stop - 0.3, cont + 1.0)
    assert obeyed and obeyed[0] == resume, (resume, seen)
    assert 0 <= resume - tick_at_cont <= RECOVERY_PERIODS, (tick_at_cont, resume, seen)
    # the controller answers every tick from the resume tick on: one per control period
    t = np.load(tmp_path / "run" / "controller.npz")["control_t"]
    after = t[t >= resume / 10.0 - 1e-9]
    assert after[0] == pytest.approx(resume / 10.0)
    np.testing.assert_allclose(np.diff(after), 0.1, atol=1e-9)
    assert after[-1] == pytest.approx(T - 0.1, abs=0.11)  # to the end of the run
    # while lost the drives paced the plant at (at most) real time: the spell lasted no
    # more sim time than the stall's wall time plus the recovery allowance (not the ~30 s
    # the plant computes in that time), and at least the stall minus the drives' 1 s
    # command timeout, less a second for a slow machine's pacing
    lost_t = float(lost[0].split()[0].removeprefix("t="))
    spell, stall = back_t - lost_t, cont - stop
    assert stall - 2.0 < spell <= stall + RECOVERY_PERIODS / 10.0, (lost_t, back_t, stall)
    # the drives obeyed it again: the watchdog had zeroed them, the PID moves them again
    z = load_histories(tmp_path / "run")
    assert z is not None
    tt, rate = z["t"], np.abs(z["payout_rate"]).max(axis=1)
    held = rate[(tt > back_t - 0.3) & (tt < back_t)]
    moving = rate[(tt > resume / 10.0) & (tt < resume / 10.0 + 1.0)]
    assert held.max() < 1e-6 < moving.max(), (held.max(), moving.max())
    print(f"\nstall: drives at tick {tick_at_cont} at SIGCONT, obeyed again from tick "
          f"{resume} (first command after SIGCONT: tick {ticks[0]})", *warnings, sep="\n  ")


def _rogue(tmp_path: Path, domain: int) -> subprocess.Popen[bytes]:
    script = tmp_path / "rogue.py"
    script.write_text(ROGUE)
    return subprocess.Popen([sys.executable, str(script)], env=graph_env(domain),
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def test_a_rogue_commander_ends_a_lockstep_run_without_moving_the_platform(
        tmp_path: Path) -> None:
    domain = _domain()
    T = 300.0
    proc = _run(tmp_path, domain, "--duration", str(T))
    rogue: subprocess.Popen[bytes] | None = None
    try:
        _wait_sim_time(domain, 2.0, proc)
        rogue = _rogue(tmp_path, domain)
        stdout, stderr = proc.communicate(timeout=600)
    finally:
        for p in (proc, rogue):
            if p is not None and p.poll() is None:
                p.kill()
    assert proc.returncode == 1, stderr
    assert "lar run: error: foreign commands at t = " in stderr
    assert "node '/rogue_commander' ignored" in stderr
    summary = json.loads(stdout)
    assert any("winch: authority" in w and "/rogue_commander" in w
               for w in summary["warnings"])
    # up to the error the platform moved exactly as in a clean run (the in-process loop)
    z = load_histories(tmp_path / "run")
    assert z is not None
    g = {k: z[k] for k in ("t", "platform_position", "payout_rate")}
    n = len(g["t"])
    assert 1000 < n < int(T * 1000), n  # ended by the error, after the rogue started
    ref = run_in_process(load_scenario("calm", list(TURB)), duration=T, controller="pid",
                         seed=4).histories
    for key in ("platform_position", "payout_rate"):
        a, b = g[key], ref[key][:n]
        assert np.max(np.abs(a - b)) <= 1e-9 * max(np.max(np.abs(b)), 1e-300), key
    assert np.max(np.abs(g["payout_rate"])) < 0.23 + 1e-9


def test_a_rogue_commander_is_ignored_in_realtime(tmp_path: Path) -> None:
    domain = _domain()
    proc = _run(tmp_path, domain, "--duration", "12", "--clock", "realtime")
    rogue: subprocess.Popen[bytes] | None = None
    try:
        _wait_sim_time(domain, 1.0, proc)
        rogue = _rogue(tmp_path, domain)
        stdout, stderr = proc.communicate(timeout=300)
    finally:
        for p in (proc, rogue):
            if p is not None and p.poll() is None:
                p.kill()
    assert proc.returncode == 0, stderr
    summary = json.loads(stdout)
    hits = [w for w in summary["warnings"] if "winch: authority" in w]
    named = [w for w in hits if "node '/rogue_commander' ignored" in w]
    assert len(named) == 1 and len(hits) <= 2, summary["warnings"]  # (+ once unnamed)
    # obeyed, 100 m/s (clipped to 0.23 m/s) would push the platform metres off its set
    # point within seconds; the controller's commands kept it where a clean run keeps it
    z = load_histories(tmp_path / "run")
    assert z is not None
    rate, pos = z["payout_rate"], z["platform_position"]
    sp = load_scenario("calm", list(TURB)).geometry.platform_target()
    assert np.max(np.abs(rate)) < 0.2, np.max(np.abs(rate))
    assert np.max(np.linalg.norm(pos - sp, axis=1)) < 1.0
