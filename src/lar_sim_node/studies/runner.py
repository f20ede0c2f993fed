"""One study from its cases to its report: cache, engine, aggregation, writers.

:func:`run_study` builds the cases (``study.cases(seeds, fast)``), keys each by its
input hash (:mod:`~lar_sim_node.studies.cache`), takes the finished ones from the cache
with ``resume`` (without it every case is recomputed and the cache rewritten), runs the
rest on the engine (:mod:`~lar_sim_node.studies.engine`) storing each as it finishes,
aggregates all of them (failed cases included) and writes ``report.md`` and
``result.json`` (:mod:`~lar_sim_node.studies.report`).
"""

from __future__ import annotations

import datetime as dt
import logging
import os
import tempfile
import time
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path

from lar_sim_node.errors import LarConfigError
from lar_sim_node.studies.base import Case, CaseResult, Study, StudyReport
from lar_sim_node.studies.cache import CaseCache, case_hash
from lar_sim_node.studies.engine import run_cases
from lar_sim_node.studies.provenance import code_version
from lar_sim_node.studies.records import RunOptions, StudyRun
from lar_sim_node.studies.report import write_report

__all__ = ["RunOptions", "StudyRun", "check_writable", "run_study"]

log = logging.getLogger(__name__)


def check_writable(out_dir: Path) -> None:
    """Create ``out_dir`` and check a file can be written there (LarConfigError if not)."""
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(dir=out_dir, prefix=".probe-")
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise LarConfigError(f"--out {out_dir}: not writable ({exc.strerror or exc})") from None


def _aggregate(study: Study, results: dict[str, CaseResult], out_dir: Path) -> StudyReport:
    """The study's aggregation; a crash in it becomes a note (the failed cases still show)."""
    try:
        return study.aggregate(results, out_dir)
    except Exception as exc:
        log.warning("study %s: aggregation failed: %s: %s", study.id, type(exc).__name__, exc)
        return StudyReport(tables=(), notes=(f"aggregation failed: {type(exc).__name__}: "
                                             f"{' '.join(str(exc).split())}",))


def run_study(study: Study, options: RunOptions, *,
              cases: Sequence[Case] | None = None) -> StudyRun:
    """Run one study and write its report.

    Parameters
    ----------
    study : Study
    options : RunOptions
    cases : sequence of Case, optional
        Instead of ``study.cases(seeds, fast)`` (tests).

    Raises
    ------
    LarConfigError
        Bad ``seeds``, an unwritable ``out_dir``, duplicate case keys, Ray unavailable.
    KeyboardInterrupt
        Ctrl-C: the finished cases are in the cache, ``--resume`` continues.
    """
    seeds = study.default_seeds if options.seeds is None else options.seeds
    if seeds < 1:
        raise LarConfigError(f"--seeds must be >= 1, got {seeds}")
    out = Path(options.out_dir)
    check_writable(out)
    todo = tuple(cases if cases is not None else study.cases(seeds, options.fast))
    if options.overrides:  # --set: appended to every case that loads a scenario
        todo = tuple(replace(c, overrides=(*c.overrides, *options.overrides))
                     if c.scenario else c for c in todo)
    keys = [c.key for c in todo]
    if len(set(keys)) != len(keys):
        dup = sorted({k for k in keys if keys.count(k) > 1})
        raise LarConfigError(f"study {study.id}: duplicate case keys {', '.join(dup)}")
    started = dt.datetime.now(dt.UTC).isoformat(timespec="seconds")
    t0 = time.perf_counter()
    code = code_version()
    hashes = {c.key: case_hash(c, code) for c in todo}
    store = CaseCache(out)
    results: dict[str, CaseResult] = {}
    if options.resume:
        for c in todo:
            hit = store.get(c, hashes[c.key])
            if hit is not None:
                results[c.key] = hit
    missing = [c for c in todo if c.key not in results]
    how = (f"--resume: {len(results)} cached, {len(missing)} to compute" if options.resume
           else f"computing all {len(todo)} (no --resume)")
    log.info("lar study: %s: %d cases, %s on %s", study.id, len(todo), how,
             options.engine.describe())
    try:
        results.update(run_cases(study.run_case, missing, options.engine, label=study.id,
                                 on_result=lambda r: store.put(r, hashes[r.case.key])))
    except KeyboardInterrupt:
        done = sum(store.path(h).is_file() for h in hashes.values())
        log.warning("lar study: %s interrupted: %d of %d cases are in %s; "
                    "--resume computes the rest", study.id, done, len(todo), store.dir)
        raise
    ordered = {c.key: results[c.key] for c in todo if c.key in results}
    report = _aggregate(study, ordered, out)
    run = StudyRun(study, options, seeds, todo, hashes, ordered, report,
                   time.perf_counter() - t0, started, code)
    write_report(run)
    log.info("lar study: %s: %s (%d failed) -> %s", study.id, report.verdict.value,
             len(run.failed), out / "report.md")
    return run
