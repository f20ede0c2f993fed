"""The chapter6-core study: Tables 6.1, 6.2, 6.4, 6.5 on the linear model."""

from __future__ import annotations

import dataclasses

import pytest

from lar_sim_node.studies.base import CaseResult, RowKind, Verdict
from lar_sim_node.studies.catalog import chapter6_core, get_study
from lar_sim_node.studies.thesis import thesis_value

STUDY = chapter6_core.STUDY


def _case(key_prefix, duration, seed=0):
    c = next(c for c in STUDY.cases(max(1, seed + 1), True)
             if c.key.startswith(key_prefix) and c.seed == seed)
    return dataclasses.replace(c, duration_s=duration)


def test_cases_spread_over_controller_rate_preset_seed():
    assert get_study("chapter6-core") is STUDY and not STUDY.fast
    full, fast = STUDY.cases(2, False), STUDY.cases(1, True)
    assert len(full) == 2 * len(chapter6_core.CASES)
    assert len({c.key for c in full}) == len(full)
    assert all(c.option("rate_hz") < chapter6_core.SLOW_RATE_HZ for c in fast)
    assert max(c.duration_s for c in fast) < min(c.duration_s for c in full
                                                  if c.option("rate_hz") < 2000)


def test_none_and_pid_rows_and_honest_labels(tmp_path):
    cases = [_case("none_10hz_v0", 60.0), _case("pid_10hz_v0", 60.0)]
    results = {c.key: CaseResult(c, STUDY.run_case(c)) for c in cases}
    none, pid = (results[c.key].values for c in cases)
    assert pid["sigma_mm"][2] < 0.8 * none["sigma_mm"][2]  # the PID does something
    assert pid["max_command_mps"] < 0.23
    assert pid["closed_loop_max_abs_eig"] < 1.0
    # a disturbance-feedback LQG row (values from a stub) and a failed case
    df = _case("lqg_10hz_df", 60.0)
    results[df.key] = CaseResult(df, {**pid, "sigma_mm": [2.0, 7.0, 12.0]})
    bad = _case("ff_lqg_10hz_noisy", 60.0)
    results[bad.key] = CaseResult(bad, None, "LarError: design failed")
    report = STUDY.aggregate(results, tmp_path)
    assert any(bad.key in n for n in report.notes)
    rows = {(t.title.split(":")[0], r.label): r for t in report.tables for r in t.rows}
    r = rows[("Table 6.1", "σ_z, none 10 Hz (v0)")]
    assert r.reference == thesis_value("table_6_1", "none.sigma_z").value
    assert r.kind is RowKind.THESIS_SIMULATION and r.delta is not None
    d = rows[("Table 6.4", "σ_z, lqg 10 Hz (df)")]
    assert d.kind is RowKind.SELF_CONSISTENCY and d.delta is None
    assert d.verdict is Verdict.MISSING_INPUT and "NOT the thesis' controller" in d.note
    assert report.figures and report.figures[0].exists()


def test_seed_gives_a_new_realisation_of_table_6_3():
    import numpy as np

    from lar_controller.design.gauss_markov import TABLE_6_3
    from lar_sim_node.config.loader import load_scenario
    from lar_sim_node.studies.chapter6 import gauss_markov_record

    sc = load_scenario(chapter6_core.SCENARIO)
    a, b, c = (chapter6_core._record(sc, k, 60.0) for k in range(3))
    assert abs(a.w[:, 2].mean() - b.w[:, 2].mean()) < 50.0  # same mean force [N]
    assert not (len(a.t) == len(b.t) and (a.w == b.w).all())
    assert not np.allclose(b.w, c.w)
    # not the stream of the run's measurement noise (simulate_linear: default_rng(seed))
    same_stream = gauss_markov_record(TABLE_6_3, duration=70.0, rate_hz=10.0,
                                      mass=sc.platform.mass, mean_N=sc.leash_force.steady,
                                      rng=np.random.default_rng(1), fade_in_s=20.0)
    assert same_stream.w.shape == b.w.shape and not np.allclose(same_stream.w, b.w)


def test_default_ensemble_gives_sigma_rows_an_interval(tmp_path):
    assert STUDY.default_seeds == 3
    assert len(STUDY.cases(STUDY.default_seeds, True)) == 3 * len(STUDY.cases(1, True))
    stub = {"sigma_mm": [2.0, 3.0, 40.0], "max_command_mps": 0.0,
            "closed_loop_max_abs_eig": None}
    results = {}
    for seed, sz in enumerate((38.0, 40.0, 42.0)):
        c = _case("none_10hz_v0", 60.0, seed=seed)
        results[c.key] = CaseResult(c, {**stub, "sigma_mm": [2.0, 3.0, sz]})
    report = STUDY.aggregate(results, tmp_path)
    r = next(r for t in report.tables for r in t.rows if r.label == "σ_z, none 10 Hz (v0)")
    assert r.ours == pytest.approx(40.0) and r.ci95 is not None
    lo, hi = r.ci95
    assert lo < 38.0 and hi > 42.0  # t(2) = 4.30: half-width 4.30 · 2/√3 ≈ 4.97 mm
    assert hi - lo == pytest.approx(2 * 4.302653 * 2.0 / 3 ** 0.5, rel=1e-5)


@pytest.mark.slow
def test_lqg_thesis_structure_case_runs():
    c = _case("lqg_10hz_plant", 60.0)
    v = STUDY.run_case(c)
    assert v["closed_loop_max_abs_eig"] < 1.0 and v["max_command_mps"] <= 0.23 + 1e-9
