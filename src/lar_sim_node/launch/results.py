"""The outcome of a graph run from its run folder: histories, timing, summary.

The plant's histories (``plant.parts/``, :mod:`lar_sim_node.sim.chunks`), its
``plant_timing.json`` and the controller's
``controller.npz`` become a :class:`~lar_sim_node.sim.loop.RunResult`
(:func:`collect`); :func:`graph_summary` has the keys of ``lar simulate``
(:func:`lar_sim_node.sim.summary.summarize`) plus ``rtf``, ``late_steps_fraction``,
``step_lateness_p99_ms``, the warnings seen on ``/diagnostics`` and the nodes' exit
status; a realtime run adds ``step_lateness_max_ms``, ``drive_sample_gaps`` and
``drive_sample_age_max_s`` (spells without a drive sample newer than the watchdog
time, and the oldest the newest drive sample got, :mod:`lar_sim_node.sim.plant_stepper`) and
``realtime`` (the scheduler,
CPUs, GC and deadline wait the plant had in effect, :mod:`lar_sim_node.sim.realtime`).
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence

import numpy as np

from lar_msgs.inbox import ClockMode
from lar_sim_node.launch.hosts import HostRecord
from lar_sim_node.launch.plan import Plan
from lar_sim_node.ros.env import discovery
from lar_sim_node.sim.loop import RunResult
from lar_sim_node.sim.summary import Event, summarize

__all__ = ["collect", "graph_summary", "split_summary"]

#: The keys of a follower host's short summary (``lar run --nodes`` without ``--lead``)
FOLLOWER_KEYS = ("host", "lead", "nodes", "graph_id", "scenario_hash", "clock",
                 "sim_time_s", "exit_codes", "dead_nodes", "warnings", "dropped_messages",
                 "run_dir", "domain_id", "discovery", "hosts")


def collect(plan: Plan, diagnostics: Sequence[Event]) -> RunResult | None:
    """The run's result from its folder (None if the plant wrote nothing)."""
    from lar_sim_node.sim.chunks import load_histories

    hist = load_histories(plan.run_dir)  # the plant's parts (or plant.npz)
    if hist is None:
        return None
    c = plan.run_dir / "controller.npz"
    if c.exists():
        with np.load(c) as z:
            for k in z.files:
                if k != "lar_sim_version":
                    hist[k] = z[k]
    timing_file = plan.run_dir / "plant_timing.json"
    timing = json.loads(timing_file.read_text()) if timing_file.exists() else {}
    T = float(len(hist["t"]) * plan.scenario.simulation.dt)
    wall = float(timing.get("wall_time_s", math.nan))
    return RunResult(plan.scenario, plan.controller, plan.seed, T, wall, hist,
                     [e for e in diagnostics if e.is_warning],
                     {k: float(v) for k, v in timing.items() if isinstance(v, int | float)})


def _realtime_setup(plan: Plan) -> dict[str, object] | None:
    """What the realtime plant had in effect (scheduler, CPUs, GC, wait), from its timing."""
    f = plan.run_dir / "plant_timing.json"
    rt = json.loads(f.read_text()).get("realtime") if f.exists() else None
    return rt if isinstance(rt, dict) else None


def graph_summary(plan: Plan, result: RunResult | None, diagnostics: Sequence[Event],
                  codes: Mapping[str, int | None], dead: Sequence[tuple[str, int | None]],
                  env: Mapping[str, str]) -> dict[str, object]:
    """The summary ``lar run`` prints (see the module docstring)."""
    out: dict[str, object] = {}
    if result is not None and len(result.histories["t"]):
        out.update(summarize(result.histories))
    out.update({"scenario": plan.scenario.name, "controller": plan.controller,
                "seed": plan.seed, "clock": plan.options.clock.value})
    timing = result.timing if result is not None else {}
    for key in ("rtf", "late_steps_fraction", "step_lateness_p99_ms"):
        out[key] = timing.get(key, math.nan)
    out["wall_s"] = timing.get("wall_time_s", math.nan)  # same key as lar simulate
    if plan.options.clock is ClockMode.REALTIME:
        out["step_lateness_max_ms"] = timing.get("step_lateness_max_ms", math.nan)
        out["drive_sample_gaps"] = int(timing.get("drive_sample_gaps", 0))
        out["drive_sample_age_max_s"] = timing.get("drive_sample_age_max_s", math.nan)
        out["realtime"] = _realtime_setup(plan)
    warnings = [e for e in diagnostics if e.is_warning]
    out["watchdog_tripped"] = any(e.name == "winch: watchdog" for e in warnings)
    out["warnings"] = [e.line() for e in warnings]
    out["exit_codes"] = dict(codes)
    out["dead_nodes"] = [r for r, _ in dead]
    out["run_dir"] = str(plan.run_dir)
    out["domain_id"] = env.get("ROS_DOMAIN_ID")
    out["discovery"] = discovery(env)
    return out


def split_summary(plan: Plan, summary: Mapping[str, object],
                  hosts: Mapping[str, HostRecord], sim_t: float) -> dict[str, object]:
    """A graph over several hosts: the lead's summary plus the hosts; a follower's is
    short, about its own nodes (:data:`FOLLOWER_KEYS`)."""
    out = dict(summary)
    out.update({"host": plan.host, "lead": plan.lead, "nodes": list(plan.roles),
                "scenario_hash": plan.scenario_hash, "sim_time_s": sim_t,
                "hosts": {h: {"roles": list(r.roles), "lead": r.lead, "run_dir": r.run_dir,
                              "state": r.state} for h, r in sorted(hosts.items())}})
    if plan.lead:
        return out
    mine = tuple(f"{role}: " for role in plan.roles)  # "t=1.234 s winch: watchdog: ..."
    warnings = out.get("warnings")
    out["warnings"] = [w for w in (warnings if isinstance(warnings, list) else [])
                       if str(w).partition(" s ")[2].startswith(mine)]
    return {k: out[k] for k in FOLLOWER_KEYS if k in out}
