"""Study ``added-mass`` (Table 3.2), driven by a local loop until the engine runs it."""

from __future__ import annotations

import pytest

from lar_sim_node.studies.base import Case, CaseResult, RowKind, Verdict
from lar_sim_node.studies.catalog import get_study
from lar_sim_node.studies.catalog.added_mass import STUDY
from lar_sim_node.studies.thesis import thesis_value


def run_all(tmp_path, drop: str | None = None):
    results = {c.key: CaseResult(c, STUDY.run_case(c)) for c in STUDY.cases(1, True)}
    if drop is not None:
        c = results[drop].case
        results[drop] = CaseResult(c, None, error="RuntimeError: boom")
    return results, STUDY.aggregate(results, tmp_path)


def rows_by_label(report):
    return {r.label: r for t in report.tables for r in t.rows}


def test_registered_and_four_cases():
    assert get_study("added-mass") is STUDY
    keys = [c.key for c in STUDY.cases(3, False)]
    assert len(keys) == len(set(keys)) == 4


def test_table_3_2_at_the_implied_density(tmp_path):
    results, report = run_all(tmp_path)
    v = results["rho_table/kI_derived"].values
    # the density that reproduces m_ax also reproduces m_ay to the printed precision
    assert v["m_ay"] == pytest.approx(thesis_value("table_3_2", "m_ay").value, rel=7e-4)
    assert v["rho"] == pytest.approx(0.9977, abs=1e-4)
    rows = rows_by_label(report)
    m_ay = next(r for k, r in rows.items() if k.startswith("m_ay, ρ table"))
    assert m_ay.verdict is Verdict.REPRODUCED and m_ay.kind is RowKind.THESIS_SIMULATION
    # Lamb's k' misses the table's inertia by a quarter: reported as DIFFERS, not hidden
    i_lamb = next(r for k, r in rows.items() if k.startswith("I_ayy, ρ table") and "derived" in k)
    assert i_lamb.delta == pytest.approx(-0.252, abs=0.005)
    assert i_lamb.verdict is Verdict.DIFFERS
    # at the model's density the masses are 20 % high
    m_model = next(r for k, r in rows.items() if k.startswith("m_ax, ρ model"))
    assert m_model.delta == pytest.approx(1.2 / v["rho"] - 1.0, rel=1e-6)
    assert report.verdict is Verdict.PARTIAL


def test_a_failed_case_is_named_and_its_rows_left_out(tmp_path):
    _, report = run_all(tmp_path, drop="rho_model/kI_table")
    assert any("rho_model/kI_table" in n and "boom" in n for n in report.notes)
    assert not any("ρ model" in r.label and "k_I table" in r.label
                   for t in report.tables for r in t.rows)


def test_cases_are_pure_records():
    c = STUDY.cases(1, True)[0]
    assert isinstance(c, Case) and c.option("density") in ("table", "model")
    assert STUDY.run_case(c) == STUDY.run_case(c)
