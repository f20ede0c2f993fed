"""``lar bench graph``: speed of the ROS 2 graph (all nodes, PID, this machine).

* ``rtf_lockstep`` — simulated seconds per wall second of a lockstep run of the
  reference system (3 tethers × 10 elements, leash 2 elements, 1 kHz plant, 500 Hz
  drives, 10 Hz GPS and PID), from the plant's first to its last step. Target ≥ 15.
* ``late_steps_fraction``, ``step_lateness_p99_ms``, ``step_lateness_max_ms`` — a 60 s
  realtime run with default options: the share of 1 ms plant steps whose output was
  ready after their wall-clock deadline (``t0_wall + t_{k+1}``), the 99th percentile and
  the worst of that lateness; ``realtime`` says what was in effect (``SCHED_FIFO`` and
  CPU pinning where permitted, GC, deadline wait: :mod:`lar_sim_node.sim.realtime`).
  Targets: < 0.1 % and p99 < 0.5 ms on a quiet machine, < 1 % with two
  CPU-bound processes beside it. ``*_sched_other``: the same with ``--rt-priority 0``
  (the default scheduler, what a machine that does not permit SCHED_FIFO gets).
* ``foxglove_cost_fraction`` (``--foxglove``) — 1 − rtf with / without the live view's
  bridge node and a subscribed client, median of paired lockstep runs. Target ≤ 0.10.

The reference scenario is ``symmetric`` (BOB); if it cannot be built in this checkout the
benchmark falls back to ``calm`` in a turbulent wind (same tethers and geometry, leash
force prescribed) and says so in ``scenario``.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

from lar_sim_node.bench.keep import failed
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
        sched_other: bool = True, foxglove: bool = False) -> dict:
    """Run the benchmarks and return the figures (``json`` only selects quiet output).

    The realtime run is done with default options and, if ``sched_other``, once more
    under the default scheduler (``lar run --rt-priority 0``). ``foxglove``: also the
    live view's cost (:mod:`lar_sim_node.bench.live`, paired lockstep runs without and
    with the bridge).
    """
    from lar_msgs.inbox import ClockMode
    from lar_sim_node.launch import LaunchOptions, run_graph

    name, overrides, label = _scenario()
    out: dict[str, object] = {"scenario": label, "controller": "pid"}
    with tempfile.TemporaryDirectory(prefix="lar-bench-graph-") as tmp:
        lock = run_graph(LaunchOptions(name, overrides=overrides, controller="pid",
                                       duration=lockstep_s, run_dir=Path(tmp) / "lockstep"),
                         reraise_interrupt=True)
        if not lock.ok:
            raise failed("bench graph: lockstep run", Path(tmp) / "lockstep", lock.message)
        out["rtf_lockstep"] = lock.summary["rtf"]
        out["lockstep_duration_s"] = lockstep_s
        if foxglove:
            from lar_sim_node.bench.live import bench_foxglove

            out.update(bench_foxglove(name, overrides, lockstep_s, Path(tmp) / "foxglove"))
        for suffix, prio in (("", None), ("_sched_other", 0))[:2 if sched_other else 1]:
            rt = run_graph(LaunchOptions(name, overrides=overrides, controller="pid",
                                         duration=realtime_s, clock=ClockMode.REALTIME,
                                         rt_priority=prio,
                                         run_dir=Path(tmp) / f"realtime{suffix}"),
                           reraise_interrupt=True)
            if not rt.ok:
                raise failed(f"bench graph: realtime{suffix} run",
                             Path(tmp) / f"realtime{suffix}", rt.message)
            if not suffix:
                out["rtf_realtime"] = rt.summary["rtf"]
                out["realtime"] = rt.summary.get("realtime")
            for key in ("late_steps_fraction", "step_lateness_p99_ms", "step_lateness_max_ms"):
                out[key + suffix] = rt.summary.get(key)
        out["realtime_duration_s"] = realtime_s
    out["targets"] = {"rtf_lockstep": ">= 15", "late_steps_fraction": "< 0.001 quiet, "
                      "< 0.01 beside two CPU-bound processes", "step_lateness_p99_ms": "< 0.5"}
    if foxglove:
        out["targets"]["foxglove_cost_fraction"] = "<= 0.10"
    return out
