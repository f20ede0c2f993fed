"""A toy study for the engine's tests: a seeded sample statistic, cheap and exact.

Not in :data:`~lar_sim_node.studies.catalog.STUDIES` (it reproduces nothing of the
thesis). It lives under ``src/`` so that every engine's workers can import its
``run_case`` (a Ray worker does not see the test folder). Each case draws ``n`` normal
samples (mean 0, σ = 1) from ``numpy.random.default_rng(seed)`` and returns their mean
and standard deviation; the aggregation compares the ensemble mean of σ with the
generator's σ = 1 (a self-consistency row: the reference is our own generator).

Case options drive the failure tests: ``fail="raise"`` raises, ``fail="kill"`` ends the
worker with ``os._exit(9)`` (as a SIGKILL or the OOM killer would), ``fail="interrupt"``
raises :class:`KeyboardInterrupt` (Ctrl-C), and ``marker_dir``
makes each computation leave one file there, so a test can count computations.
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from lar_sim_node.studies.base import (
    Case,
    CaseResult,
    ReportTable,
    Row,
    RowKind,
    Study,
    StudyReport,
    ensemble,
    relative_verdict,
)

__all__ = ["STUDY", "make_case"]


def make_case(seed: int, n: int = 2000, **options: Any) -> Case:
    """One toy case: ``seed``, ``n`` samples, extra options (``fail``, ``marker_dir``)."""
    opts = tuple(sorted({"n": n, **options}.items()))
    return Case(study="toy", key=f"seed{seed}", seed=seed, options=opts)


def cases(seeds: int, fast: bool) -> list[Case]:
    """``seeds`` cases with seeds 0 … seeds−1 (2000 samples; 500 with ``fast``)."""
    return [make_case(s, 500 if fast else 2000) for s in range(seeds)]


def run_case(case: Case) -> dict[str, Any]:
    """Mean and σ of ``n`` standard normal samples drawn with the case's seed."""
    marker = case.option("marker_dir")
    if marker:
        Path(marker, f"{case.key}-{os.getpid()}-{time.time_ns()}").touch()
    fail = case.option("fail")
    if fail == "raise":
        raise ValueError(f"toy case {case.key}: asked to fail")
    if fail == "kill":
        os._exit(9)
    if fail == "interrupt":  # as Ctrl-C reaching the worker
        raise KeyboardInterrupt
    x = np.random.default_rng(case.seed).standard_normal(int(case.option("n", 2000)))
    return {"mean": float(x.mean()), "sigma": float(x.std(ddof=1)), "n": int(x.size)}


def aggregate(results: Mapping[str, CaseResult], out_dir: Path) -> StudyReport:
    """One self-consistency row (ensemble σ vs the generator's 1) and a bar chart of σ."""
    ok = [r for r in results.values() if r.ok and r.values is not None]
    sigmas = [float(r.values["sigma"]) for r in ok]  # type: ignore[index]
    mean, ci = ensemble(sigmas)
    n = int(ok[0].values["n"]) if ok else 1  # type: ignore[index]
    tol = 3.0 / math.sqrt(2.0 * max(n - 1, 1))  # 3 standard errors of a sample σ
    row = Row("sample σ", "-", mean, RowKind.SELF_CONSISTENCY,
              relative_verdict(mean, 1.0, tol, ci95=ci), ci95=ci, reference=1.0,
              note=f"reference: the generator's σ; tolerance 3 standard errors ({tol:.3g})")
    figures: tuple[Path, ...] = ()
    if sigmas:
        from matplotlib.figure import Figure

        fig = Figure(figsize=(5, 3))
        ax = fig.add_subplot()
        ax.bar(range(len(sigmas)), sigmas)
        ax.set_xlabel("case")
        ax.set_ylabel("sample σ [-]")
        path = Path(out_dir) / "sigma.png"
        fig.savefig(path, dpi=80)
        figures = (path,)
    return StudyReport(tables=(ReportTable("Toy: sample statistics", (row,)),),
                       figures=figures, headline=f"σ = {mean:.4g} over {len(sigmas)} seeds")


STUDY = Study(id="toy", title="Toy: a seeded sample statistic (engine tests)",
              reproduces=(), cases=cases, run_case=run_case, aggregate=aggregate,
              fast=True, default_seeds=4)
