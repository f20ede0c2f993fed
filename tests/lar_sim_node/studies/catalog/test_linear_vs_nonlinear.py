"""The linear-vs-nonlinear study: the linear model against the plant."""

from __future__ import annotations

import dataclasses

import pytest

from lar_sim_node.studies.base import CaseResult, RowKind, Verdict
from lar_sim_node.studies.catalog import get_study, linear_vs_nonlinear

STUDY = linear_vs_nonlinear.STUDY


def _short(key, duration):
    c = next(c for c in STUDY.cases(1, True) if c.key == key)
    return dataclasses.replace(c, duration_s=duration)


def test_cases():
    assert get_study("linear-vs-nonlinear") is STUDY
    keys = [c.key for c in STUDY.cases(1, False)]
    assert keys == ["fig3_8_full", "fig3_8_tether", "fig6_6", "fig6_8"]
    assert all(f.duration_s < s.duration_s
               for f, s in zip(STUDY.cases(1, True), STUDY.cases(1, False), strict=True))


def test_zero_input_and_uncontrolled_agree_and_failure_is_named(tmp_path):
    cases = [_short("fig3_8_tether", 4.0), _short("fig6_6", 20.0)]
    results = {c.key: CaseResult(c, STUDY.run_case(c)) for c in cases}
    zi = results["fig3_8_tether"].values
    # a 5 cm offset is small for a 160-m structure: the linear response is the plant's
    assert max(zi["rel_rms_diff"]) < 0.05
    assert all(abs(r - 1.0) < 0.05 for r in zi["sigma_ratio"])
    f66 = results["fig6_6"].values
    assert max(f66["rel_rms_diff"]) < 0.1
    assert f66["sigma_nonlinear_mm"][2] > 1.0  # the record does move the platform
    broken = dataclasses.replace(cases[0], key="fig6_8")
    results["fig6_8"] = CaseResult(broken, None, "LarError: diverged")
    report = STUDY.aggregate(results, tmp_path)
    assert any("fig6_8" in n and "diverged" in n for n in report.notes)
    # our model against itself: self-consistency, no thesis reference, no Δ
    rows = [r for t in report.tables for r in t.rows]
    assert len(rows) == 12
    assert all(r.kind is RowKind.SELF_CONSISTENCY and r.reference is None and r.delta is None
               for r in rows)
    assert all(r.verdict is Verdict.REPRODUCED for r in rows)
    assert report.verdict is Verdict.SELF_CONSISTENT
    f66 = next(t for t in report.tables if t.title.startswith("Figure 6.6"))
    assert all("synthetic Table 6.3 record" in r.note and "25 % is ours" in r.note
               for r in f66.rows)
    assert len(report.figures) == 2 and all(p.exists() for p in report.figures)


def test_figure_3_8_rows_quote_the_thesis_and_a_disagreement_is_not_hidden(tmp_path):
    t = [0.0, 1.0]
    good = {"t": t, "linear_m": [[0.0] * 3] * 2, "nonlinear_m": [[0.0] * 3] * 2,
            "rel_rms_diff": [0.02, 0.03, 0.04], "sigma_ratio": [1.0, 0.99, 1.01],
            "sigma_nonlinear_mm": [5.0, 5.0, 5.0]}
    bad = {**good, "rel_rms_diff": [0.02, 0.5, 0.04]}
    c = _short("fig3_8_full", 1.0)
    report = STUDY.aggregate({c.key: CaseResult(c, good)}, tmp_path)
    assert report.verdict is Verdict.SELF_CONSISTENT
    note = report.tables[0].rows[0].note
    assert "'The results show excellent agreement between the zero-input response" in note
    assert "no criterion" in note and "10 % is ours" in note
    report = STUDY.aggregate({c.key: CaseResult(c, bad)}, tmp_path)
    assert report.tables[0].rows[1].verdict is Verdict.DIFFERS
    assert report.verdict is Verdict.PARTIAL  # five rows agree, one does not


@pytest.mark.slow
def test_fast_variant_all_cases(tmp_path):
    results = {c.key: CaseResult(c, STUDY.run_case(c)) for c in STUDY.cases(1, True)}
    report = STUDY.aggregate(results, tmp_path)
    assert not report.notes
    assert max(max(r.values["rel_rms_diff"]) for r in results.values()) < 0.1
    assert results["fig6_8"].values["max_payout_rate_nonlinear_mps"] < 0.23
