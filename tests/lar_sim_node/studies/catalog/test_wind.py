"""Study ``wind`` (Figures 4.6 and 3.7) through a local loop, short records."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from lar_sim_node.studies.base import CaseResult, RowKind, Verdict
from lar_sim_node.studies.catalog.wind import STUDY, printed_eq_3_27
from lar_sim_node.studies.thesis import thesis_value
from lar_wind.statistics import intensity_esdu, intensity_ratios


@pytest.fixture(scope="module")
def results():
    cases = [replace(c, duration_s=300.0) if c.duration_s else c for c in STUDY.cases(2, True)]
    return {c.key: CaseResult(c, STUDY.run_case(c)) for c in cases}


def test_printed_formula_is_what_lar_wind_implements():
    h = np.array([10.0, 175.4, 340.0])
    u, rv, rw = printed_eq_3_27(h)
    np.testing.assert_allclose(u, intensity_esdu(h))
    np.testing.assert_allclose(rv, intensity_ratios(h)[0])
    np.testing.assert_allclose(rw, intensity_ratios(h)[1])


def test_rows_figures_and_kinds(results, tmp_path):
    report = STUDY.aggregate(results, tmp_path)
    assert {p.name for p in report.figures} == {"figure_4_6_gust_psd.png",
                                                 "figure_3_7_intensity_profiles.png"}
    assert all(p.stat().st_size > 10_000 for p in report.figures)
    rows = {r.label: r for t in report.tables for r in t.rows}
    slope = rows["flight_1 along-wind PSD slope at the platform"]
    assert slope.kind is RowKind.VALIDATION and slope.ours == pytest.approx(-5 / 3, abs=0.15)
    assert rows["flight_3 measured PSD level (Figure 4.6)"].verdict is Verdict.MISSING_INPUT
    # the generator against its own target is self-consistency, never a Δ vs the thesis
    sc = rows["flight_1 σ_u/U at the platform"]
    assert sc.kind is RowKind.SELF_CONSISTENCY and sc.delta is None
    # the shipped ratios are not eq. 3.27: reported as DIFFERS beside the printed values
    z_a = thesis_value("table_4_4", "flight_1.z_a.exp")
    ship = rows[f"flight_1 σ_v/σ_u at the aerostat (Table 4.4 z_a), {z_a.value:g} m, shipped"]
    assert ship.ours == 1.0 and ship.reference == pytest.approx(0.8 + z_a.value / 100)
    assert ship.verdict is Verdict.DIFFERS and "in-sample" in ship.note


def test_a_failed_case_is_named(results, tmp_path):
    broken = dict(results)
    key = next(k for k in broken if k.startswith("psd/flight_3/"))
    broken[key] = CaseResult(broken[key].case, None, error="MemoryError: records")
    report = STUDY.aggregate(broken, tmp_path)
    assert any(key in n and "MemoryError" in n for n in report.notes)
    assert report.tables[0].rows  # the other cases still make their rows
