"""``lar bench graph``: speed of the ROS 2 graph (all nodes, PID, this machine).

* ``rtf_lockstep`` — simulated seconds per wall second of a lockstep run of the
  reference system (3 tethers × 10 elements, leash 2 elements, 1 kHz plant, 500 Hz
  drives, 10 Hz GPS and PID), from the plant's first to its last step. Target ≥ 2.
* ``foxglove_cost_fraction`` (``--foxglove``) — 1 − rtf with / without the live view's
  bridge node and a subscribed client, median of paired lockstep runs. Target ≤ 0.10.
* ``late_steps_fraction``, ``step_lateness_p99_ms`` — a 60 s realtime run: the share of
  1 ms plant steps whose output was ready after their wall-clock deadline
  (``t0_wall + t_{k+1}``), and the 99th percentile of that lateness. Targets < 1 %,
  < 2 ms. ``*_rt_priority``: the same with ``--rt-priority`` (SCHED_FIFO).

The reference scenario is ``symmetric`` (BOB); if it cannot be built in this checkout the
benchmark falls back to ``calm`` in a turbulent wind (same tethers and geometry, leash
force prescribed) and says so in ``scenario``.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

from lar_sim_node.errors import LarError

__all__ = ["run"]

FALLBACK = ("calm", ("wind.speed_mps=5.0", "wind.turbulence_intensity=0.14"))


def _scenario() -> tuple[str, tuple[str, ...], str]:
    from lar_sim_node.config.loader import load_scenario
    from lar_sim_node.plant import Plant

    try:
        Plant(load_scenario("symmetric"), duration=1.0)
        return "symmetric", (), "symmetric"
    except (LarError, ValueError) as exc:
        name, ov = FALLBACK
        return name, ov, f"{name} {' '.join(ov)} (symmetric failed: {exc})"


def run(json: bool = False, *, lockstep_s: float = 30.0, realtime_s: float = 60.0,
        rt_priority: int = 20, foxglove: bool = False) -> dict:
    """Run the benchmarks and return the figures (``json`` only selects quiet output).

    The realtime run is done with default scheduling and, if ``rt_priority`` > 0, once
    more with the plant and drives under ``SCHED_FIFO`` (``lar run --rt-priority``):
    on a machine shared with other CPU-bound work the default-priority figures mostly
    measure the other work. ``foxglove``: also the live view's cost
    (:mod:`lar_sim_node.bench.live`, paired lockstep runs without and with the bridge).
    """
    from lar_msgs.inbox import ClockMode
    from lar_sim_node.launch import LaunchOptions, run_graph

    name, overrides, label = _scenario()
    out: dict[str, object] = {"scenario": label, "controller": "pid"}
    with tempfile.TemporaryDirectory(prefix="lar-bench-graph-") as tmp:
        lock = run_graph(LaunchOptions(name, overrides=overrides, controller="pid",
                                       duration=lockstep_s, run_dir=Path(tmp) / "lockstep"))
        if not lock.ok:
            raise LarError(f"bench graph: lockstep run failed: {lock.message}")
        out["rtf_lockstep"] = lock.summary["rtf"]
        out["lockstep_duration_s"] = lockstep_s
        if foxglove:
            from lar_sim_node.bench.live import bench_foxglove

            out.update(bench_foxglove(name, overrides, lockstep_s, Path(tmp) / "foxglove"))
        rt = run_graph(LaunchOptions(name, overrides=overrides, controller="pid",
                                     duration=realtime_s, clock=ClockMode.REALTIME,
                                     run_dir=Path(tmp) / "realtime"))
        if not rt.ok:
            raise LarError(f"bench graph: realtime run failed: {rt.message}")
        timing = rt.result.timing if rt.result is not None else {}
        out["rtf_realtime"] = rt.summary["rtf"]
        out["late_steps_fraction"] = rt.summary["late_steps_fraction"]
        out["step_lateness_p99_ms"] = rt.summary["step_lateness_p99_ms"]
        out["step_lateness_max_ms"] = timing.get("step_lateness_max_ms")
        out["realtime_duration_s"] = realtime_s
        if rt_priority > 0:
            pr = run_graph(LaunchOptions(name, overrides=overrides, controller="pid",
                                         duration=realtime_s, clock=ClockMode.REALTIME,
                                         rt_priority=rt_priority,
                                         run_dir=Path(tmp) / "realtime-fifo"))
            if not pr.ok:
                raise LarError(f"bench graph: realtime (SCHED_FIFO) run failed: {pr.message}")
            out["rt_priority"] = rt_priority
            out["late_steps_fraction_rt_priority"] = pr.summary["late_steps_fraction"]
            out["step_lateness_p99_ms_rt_priority"] = pr.summary["step_lateness_p99_ms"]
    out["targets"] = {"rtf_lockstep": ">= 2", "late_steps_fraction": "< 0.01",
                      "step_lateness_p99_ms": "< 2"}
    if foxglove:
        out["targets"]["foxglove_cost_fraction"] = "<= 0.10"
    return out
