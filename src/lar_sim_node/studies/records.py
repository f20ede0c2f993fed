"""The records of a study run: what was asked (:class:`RunOptions`), what came out
(:class:`StudyRun`); the runner fills them, the report writers read them."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from lar_sim_node.studies.base import Case, CaseResult, Study, StudyReport
from lar_sim_node.studies.engine import EngineOptions

__all__ = ["RunOptions", "StudyRun"]


@dataclass(frozen=True)
class RunOptions:
    """What ``lar study run`` was asked for.

    Attributes
    ----------
    out_dir : Path
        The study's output folder (``report.md``, ``result.json``, figures, ``cases/``).
    seeds : int or None
        Ensemble size; None: the study's ``default_seeds``.
    fast : bool
        The study's short variant.
    resume : bool
        Reuse cached cases; compute only the missing ones.
    engine : EngineOptions
    overrides : tuple of str
        ``--set`` overrides appended to every case's (e.g. ``simulation.integrator=ros2``
        for the batch integrator, docs/integrator.md); they enter each case's cache key.
    """

    out_dir: Path
    seeds: int | None = None
    fast: bool = False
    resume: bool = False
    engine: EngineOptions = field(default_factory=EngineOptions)
    overrides: tuple[str, ...] = ()


@dataclass(frozen=True)
class StudyRun:
    """A finished study run: what :func:`~lar_sim_node.studies.report.write_report` writes."""

    study: Study
    options: RunOptions
    seeds: int
    cases: tuple[Case, ...]
    hashes: dict[str, str]
    results: dict[str, CaseResult]
    report: StudyReport
    wall_s: float
    started_utc: str
    code: str

    @property
    def failed(self) -> list[CaseResult]:
        return [r for r in self.results.values() if not r.ok]

    @property
    def n_cached(self) -> int:
        return sum(r.cached for r in self.results.values())
