"""``lar bench studies``: the study engine's speed-up on this machine's cores.

A 10-case study (kept out of the catalog): each case is a passive run of the
``symmetric`` scenario in a 5 m/s wind (:func:`~lar_sim_node.studies.passive.run_passive`,
the compiled plant, ``seconds`` of simulated time, 240 by default: ~3 s of wall time
per case on this machine, ~0.6 s of it the static solve) with its own seed. The same
cases are run, in one invocation,

* with ``--workers 1`` (``workers1_s``);
* on the local pool over every core (``pool_s``; the ``forkserver`` start method the
  engine uses) → ``speedup = workers1_s / pool_s`` (target ≥ 1.7 on 2 cores);
* on the local pool with ``spawn`` (``pool_spawn_s``: why the engine uses forkserver);
* on a local Ray with as many CPUs (``ray_s``, Ray already started; its start-up is
  ``ray_init_s``) → ``ray_vs_pool = ray_s / pool_s − 1`` (target within ±15 %).

Every wall time includes starting the workers and their loading of the compiled kernels
from numba's cache, as a real study run does. ``identical`` checks that every engine
gave the same numbers. The machine's load average is printed before and after: the
2 cores are shared, and a busy machine shows in the figures.
"""

from __future__ import annotations

import os
import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from lar_sim_node.config.loader import load_scenario
from lar_sim_node.studies.base import Case, CaseResult, Study, StudyReport
from lar_sim_node.studies.engine import (
    EngineKind,
    EngineOptions,
    default_workers,
    ray_session,
    run_cases,
)
from lar_sim_node.studies.passive import run_passive

__all__ = ["BENCH_STUDY", "bench_cases", "run", "run_bench_case"]


def bench_cases(n: int = 10, seconds: float = 240.0) -> list[Case]:
    """``n`` passive runs of ``symmetric`` at 5 m/s, seeds 1 … n, ``seconds`` each [s]."""
    return [Case(study="bench", key=f"seed{s}", scenario="symmetric",
                 overrides=("wind.speed_mps=5.0",), seed=s, duration_s=seconds)
            for s in range(1, n + 1)]


def run_bench_case(case: Case) -> dict[str, Any]:
    """Platform σ per axis [m] and mean leash tension [N] of one passive run."""
    sc = load_scenario(case.scenario, case.overrides)
    out = run_passive(sc, duration=case.duration_s, seed=case.seed)
    p = np.asarray(out.platform_position)
    return {"platform_sigma_m": p.std(axis=0).tolist(),
            "leash_tension_mean_N": float(np.mean(out.leash_tension))}


def _no_report(results: Mapping[str, CaseResult], out_dir: Path) -> StudyReport:
    return StudyReport(tables=())


BENCH_STUDY = Study(id="bench", title="Engine benchmark (passive runs)", reproduces=(),
                    cases=lambda seeds, fast: bench_cases(10), run_case=run_bench_case,
                    aggregate=_no_report, fast=False, default_seeds=10)


def _timed(cases: list[Case], options: EngineOptions) -> tuple[float, dict[str, CaseResult]]:
    t0 = time.perf_counter()
    res = run_cases(run_bench_case, cases, options)
    return time.perf_counter() - t0, res


def run(n_cases: int = 10, seconds: float = 240.0, *, with_ray: bool = True) -> dict[str, Any]:
    """Time the cases on each engine (see module notes); returns the figures."""
    cases = bench_cases(n_cases, seconds)
    workers = default_workers()
    load0 = os.getloadavg()[0]
    one_s, one = _timed(cases, EngineOptions(workers=1))
    pool_s, pool = _timed(cases, EngineOptions(workers=workers))
    spawn_s, spawn = _timed(cases, EngineOptions(workers=workers, start_method="spawn"))
    values = [{k: r.values for k, r in res.items()} for res in (one, pool, spawn)]
    out: dict[str, Any] = {
        "cases": n_cases, "case_seconds_simulated": seconds, "workers": workers,
        "case_wall_mean_s": float(np.mean([r.wall_s for r in one.values()])),
        "failed": sum(not r.ok for res in (one, pool, spawn) for r in res.values()),
        "workers1_s": one_s, "pool_s": pool_s, "speedup": one_s / pool_s,
        "speedup_target": 1.7, "pool_spawn_s": spawn_s}
    if with_ray:
        opts = EngineOptions(EngineKind.RAY, workers=workers)
        t0 = time.perf_counter()
        with ray_session(opts):
            out["ray_init_s"] = time.perf_counter() - t0
            ray_s, on_ray = _timed(cases, opts)
        values.append({k: r.values for k, r in on_ray.items()})
        out.update(ray_s=ray_s, ray_vs_pool=ray_s / pool_s - 1.0, ray_vs_pool_target=0.15)
        out["failed"] += sum(not r.ok for r in on_ray.values())
    out["identical"] = all(v == values[0] for v in values)
    out["loadavg_1min_before"], out["loadavg_1min_after"] = load0, os.getloadavg()[0]
    return out
