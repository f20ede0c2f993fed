"""Study ``passive-statics`` (means of Tables 4.2, 4.4, 4.7) through a local loop."""

from __future__ import annotations

import pytest

from lar_sim_node.studies.base import CaseResult, RowKind, Verdict
from lar_sim_node.studies.catalog.passive_statics import STUDY
from lar_sim_node.studies.thesis import thesis_value


@pytest.fixture(scope="module")
def results():
    return {c.key: CaseResult(c, STUDY.run_case(c)) for c in STUDY.cases(1, True)}


def rows(report):
    return {r.label: r for t in report.tables for r in t.rows}


def test_cases_cover_the_flights_and_every_table_4_6_condition():
    keys = [c.key for c in STUDY.cases(1, True)]
    assert len(keys) == 4 + 4 * 2
    assert "table_4_7/case_3/sphere" in keys and "table_4_7/case_4/streamlined" in keys


def test_rows_and_kinds(results, tmp_path):
    report = STUDY.aggregate(results, tmp_path)
    r = rows(report)
    # Table 4.2, flight 1: the tethers carry the measured means (within the thesis' 10 %)
    for k in ("T_1", "T_2", "T_3"):
        row = r[f"flight_1 {k}"]
        assert row.kind is RowKind.VALIDATION and row.verdict is Verdict.REPRODUCED
    # flight 4's tethers are ~35-40 % high: DIFFERS, said so
    assert r["flight_4 T_1"].verdict is Verdict.DIFFERS
    # Table 4.4: T_L beside the thesis' own simulation of the same model
    sim = r["flight_1 T_L vs thesis sim."]
    assert sim.kind is RowKind.THESIS_SIMULATION
    assert sim.ours == pytest.approx(thesis_value("table_4_4", "flight_1.T_L.sim").value,
                                     rel=0.025)
    # Table 4.7: T_L of all four cases within 3.5 % for both aerostats, incl. ze 60 / az 60
    for c in ("case_1", "case_2", "case_3", "case_4"):
        for shape in ("sphere", "streamlined"):
            row = r[f"{c} {shape} T_L"]
            assert abs(row.delta) < 0.035, row
    assert report.verdict is Verdict.PARTIAL


def test_table_4_7_height_iteration_puts_U_at_the_aerostat(results):
    v = results["table_4_7/case_3/sphere"].values
    assert v["U_height_m"] == pytest.approx(v["cm"][2], abs=0.05)
    assert v["max_residual_N"] < 1e-3


def test_a_failed_case_is_named(results, tmp_path):
    broken = dict(results)
    c = broken["table_4_2/flight_2"].case
    broken["table_4_2/flight_2"] = CaseResult(c, None, error="SlackTetherError: tether 3")
    report = STUDY.aggregate(broken, tmp_path)
    assert any("table_4_2/flight_2" in n and "SlackTetherError" in n for n in report.notes)
    assert not any(r.label.startswith("flight_2 ") for r in report.tables[0].rows)
