"""What a study is: cases, a pure per-case function, an aggregation into thesis tables.

A study reproduces one or more thesis tables or figures. It declares its cases (each a
pure function of its inputs: scenario, overrides, controller, seed, duration, options),
a module-level function ``run_case(case) -> dict`` that any engine can call in any
process, and ``aggregate(results, out_dir) -> StudyReport`` that turns the per-case
numbers into rows — ours beside the thesis, with a kind and a verdict — and figures.
The engine (:mod:`lar_sim_node.studies.engine`) runs the cases; the report writer
(:mod:`lar_sim_node.studies.report`) writes ``report.md`` and ``result.json``.

Every row carries a :class:`RowKind`: a comparison against measured flight data is
*validation*, against the thesis' own model *thesis simulation*, and against data this
project generated *self-consistency* (never printed with a Δ against the thesis).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from enum import Enum
from pathlib import Path
from typing import Any

import numpy as np

__all__ = [
    "Case",
    "CaseResult",
    "ReportTable",
    "Row",
    "RowKind",
    "Study",
    "StudyReport",
    "Verdict",
    "ensemble",
    "relative_verdict",
]


class RowKind(Enum):
    """What a row's reference is: measured data, the thesis' model, or our own data."""

    VALIDATION = "validation"  # against measured flight data (the thesis' experiments)
    THESIS_SIMULATION = "thesis simulation"  # against the thesis' own model
    SELF_CONSISTENCY = "self-consistency"  # against data this project generated


class Verdict(Enum):
    """How ours compares with the reference.

    ``SELF_CONSISTENT`` is only a study's overall verdict (:attr:`StudyReport.verdict`):
    every row is self-consistency and every one of them agrees within its tolerance.
    It is not a reproduction of the thesis.
    """

    REPRODUCED = "REPRODUCED"
    PARTIAL = "PARTIAL"
    DIFFERS = "DIFFERS"
    MISSING_INPUT = "MISSING INPUT"
    SELF_CONSISTENT = "SELF-CONSISTENT"


@dataclass(frozen=True)
class Case:
    """One independent task of a study: a pure function of these fields.

    Attributes
    ----------
    study : str
        Id of the study it belongs to.
    key : str
        Unique within the study, readable (``"flight_2004_03_11/seed11"``).
    scenario : str
        Scenario name or path (``config/scenarios``).
    overrides : tuple of str
        ``--set`` style overrides (``"wind.speed_mps=5.0"``).
    controller : str or None
        Controller name; None = the scenario's.
    seed : int
        Run seed.
    duration_s : float
        Simulated time [s] (0 for cases that do not simulate).
    options : tuple of (str, object)
        Study-specific inputs (hashable, JSON-able values), read with :meth:`option`.
    """

    study: str
    key: str
    scenario: str = ""
    overrides: tuple[str, ...] = ()
    controller: str | None = None
    seed: int = 0
    duration_s: float = 0.0
    options: tuple[tuple[str, Any], ...] = ()

    def option(self, name: str, default: Any = None) -> Any:
        """The value of study option ``name`` (``default`` when absent)."""
        return dict(self.options).get(name, default)


@dataclass(frozen=True)
class CaseResult:
    """What the engine returns for one case.

    Attributes
    ----------
    case : Case
    values : dict or None
        The per-case function's numbers (JSON-able: floats, lists, nested dicts); None
        when the case failed.
    error : str or None
        One line naming the failure (exception type and message), None on success.
    wall_s : float
        Wall time of the case [s].
    cached : bool
        True when read from the cache instead of computed.
    """

    case: Case
    values: dict[str, Any] | None
    error: str | None = None
    wall_s: float = 0.0
    cached: bool = False

    @property
    def ok(self) -> bool:
        return self.error is None and self.values is not None


@dataclass(frozen=True)
class Row:
    """One row of a report table: ours beside the reference.

    Attributes
    ----------
    label : str
        What is compared (``"platform σz, flight 1"``).
    unit : str
        Unit of ``ours`` and ``reference`` (``"mm"``, ``"N"``, ``"-"``).
    ours : float
        Our value (the ensemble mean for stochastic quantities).
    kind : RowKind
    verdict : Verdict
    ci95 : (float, float) or None
        95 % interval of the ensemble mean over seeds (None: deterministic).
    reference : float or None
        The thesis value (measured, or its simulation); None when there is none.
    note : str
        Why the verdict, in a few words (the tolerance used and where it comes from).
    """

    label: str
    unit: str
    ours: float
    kind: RowKind
    verdict: Verdict
    ci95: tuple[float, float] | None = None
    reference: float | None = None
    note: str = ""

    @property
    def delta(self) -> float | None:
        """Relative difference ours/reference − 1; None for self-consistency rows."""
        if self.kind is RowKind.SELF_CONSISTENCY or self.reference in (None, 0.0):
            return None
        return self.ours / float(self.reference) - 1.0  # type: ignore[arg-type]


@dataclass(frozen=True)
class ReportTable:
    """One thesis table (or figure's numbers) reproduced: ``title`` names it."""

    title: str
    rows: tuple[Row, ...]
    caption: str = ""


@dataclass(frozen=True)
class StudyReport:
    """What a study's aggregation produces (written by :mod:`~.report`)."""

    tables: tuple[ReportTable, ...]
    figures: tuple[Path, ...] = ()
    headline: str = ""
    notes: tuple[str, ...] = ()

    @property
    def verdict(self) -> Verdict:
        """The study's overall verdict: REPRODUCED only if every compared row is.

        Self-consistency rows never count as reproduction. A study with no row compared
        against the thesis but self-consistency rows reads SELF_CONSISTENT when every one
        of those agrees (REPRODUCED), else their PARTIAL / DIFFERS / MISSING_INPUT; a study
        without rows reads MISSING_INPUT.
        """
        verdicts = {r.verdict for t in self.tables for r in t.rows
                    if r.kind is not RowKind.SELF_CONSISTENCY}
        if not verdicts:
            own = {r.verdict for t in self.tables for r in t.rows}
            if own == {Verdict.REPRODUCED}:
                return Verdict.SELF_CONSISTENT
            if not own or own == {Verdict.MISSING_INPUT}:
                return Verdict.MISSING_INPUT
            return Verdict.PARTIAL if Verdict.REPRODUCED in own or Verdict.PARTIAL in own \
                else Verdict.DIFFERS
        if verdicts == {Verdict.REPRODUCED}:
            return Verdict.REPRODUCED
        if Verdict.REPRODUCED in verdicts or Verdict.PARTIAL in verdicts:
            return Verdict.PARTIAL
        if verdicts == {Verdict.MISSING_INPUT}:
            return Verdict.MISSING_INPUT
        return Verdict.DIFFERS


@dataclass(frozen=True)
class Study:
    """A study: declared once per module under :mod:`lar_sim_node.studies.catalog`.

    Attributes
    ----------
    id : str
        ``lar study run ID``.
    title : str
    reproduces : tuple of str
        The thesis tables and figures (``"Table 3.2"``, ``"Figure 4.6"``).
    cases : callable
        ``cases(seeds, fast) -> list[Case]``: ``seeds`` is the ensemble size asked for
        (``--seeds``), ``fast`` a shorter variant for ``--fast``.
    run_case : callable
        ``run_case(case) -> dict``: a module-level (picklable) pure function.
    aggregate : callable
        ``aggregate(results, out_dir) -> StudyReport``; ``results`` maps case keys to
        :class:`CaseResult` (failed cases included: name them, never crash on them).
    fast : bool
        Part of ``lar study run --all --fast`` (cheap: well under a minute).
    """

    id: str
    title: str
    reproduces: tuple[str, ...]
    cases: Callable[[int, bool], list[Case]]
    run_case: Callable[[Case], dict[str, Any]]
    aggregate: Callable[[Mapping[str, CaseResult], Path], StudyReport]
    fast: bool = True
    default_seeds: int = 1
    tags: tuple[str, ...] = field(default=())


def ensemble(values: Sequence[float]) -> tuple[float, tuple[float, float] | None]:
    """Mean and 95 % interval of the mean over an ensemble (Student t; None for n < 2).

    Parameters
    ----------
    values : sequence of float
        One value per seed.

    Returns
    -------
    mean : float
    ci95 : (float, float) or None
    """
    a = np.asarray([v for v in values if math.isfinite(v)], dtype=float)
    if a.size == 0:
        return math.nan, None
    m = float(a.mean())
    if a.size < 2:
        return m, None
    from scipy.stats import t as student_t

    h = float(student_t.ppf(0.975, a.size - 1) * a.std(ddof=1) / math.sqrt(a.size))
    return m, (m - h, m + h)


def relative_verdict(ours: float, reference: float | None, tol: float, *,
                     ci95: tuple[float, float] | None = None,
                     partial_factor: float = 2.0) -> Verdict:
    """Verdict of ``ours`` against ``reference`` with a relative tolerance.

    REPRODUCED when our value (the ensemble mean) lies in the band
    ``reference·(1 ± tol)``; PARTIAL when only our 95 % interval reaches that band, or
    the value lies within ``partial_factor·tol``; else DIFFERS. The interval can lift a
    row to PARTIAL but never to REPRODUCED, so a wide ensemble is not taken for
    agreement. MISSING_INPUT when there is no reference or our value is not finite.

    Parameters
    ----------
    ours : float
    reference : float or None
    tol : float
        Relative tolerance [-], from the physics or the thesis' own errors (say which in
        the row's note).
    ci95 : (float, float), optional
        Our 95 % interval over seeds.
    partial_factor : float
        Multiple of ``tol`` still called PARTIAL.
    """
    if reference is None or not math.isfinite(ours):
        return Verdict.MISSING_INPUT
    lo, hi = ci95 if ci95 is not None else (ours, ours)
    ref = float(reference)
    scale = abs(ref) if ref != 0.0 else 1.0

    def meets(a: float, b: float, t: float) -> bool:
        return b >= ref - t * scale and a <= ref + t * scale

    if meets(ours, ours, tol):
        return Verdict.REPRODUCED
    if meets(lo, hi, tol) or meets(ours, ours, partial_factor * tol):
        return Verdict.PARTIAL
    return Verdict.DIFFERS
