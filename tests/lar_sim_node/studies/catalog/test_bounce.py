"""The bounce study: Table 5.4's mode on the complete model, Figure 5.1's peaks."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from lar_sim_node.studies.base import CaseResult, RowKind
from lar_sim_node.studies.catalog import bounce, get_study
from lar_sim_node.studies.thesis import thesis_value

STUDY = bounce.STUDY


def _run(cases):
    out = {}
    for c in cases:
        try:
            out[c.key] = CaseResult(c, STUDY.run_case(c))
        except Exception as exc:  # the engine's behaviour: record and go on
            out[c.key] = CaseResult(c, None, f"{type(exc).__name__}: {exc}")
    return out


def test_registered_and_cases_cover_the_sweep():
    assert get_study("bounce") is STUDY
    fast, full = STUDY.cases(1, True), STUDY.cases(1, False)
    assert len(full) > len(fast) >= 9
    winds = {c.option("wind_mps") for c in full}
    assert min(winds) == 0.0 and max(winds) == 7.0
    assert {c.option("base_radius_m") for c in full} == {364.0, 400.0}
    assert sum(bool(c.option("bode")) for c in full) == 1
    assert len({c.key for c in full}) == len(full)


def test_mode_bode_and_a_failed_case_named(tmp_path):
    u = thesis_value("figure_3_8", "wind_speed").value
    keep = {bounce._key(u, 400.0), bounce._key(2.0, 400.0)}
    cases = [c for c in STUDY.cases(1, True) if c.key in keep]
    bad = dataclasses.replace(cases[0], key="broken", overrides=("wind.speed_mps=-3",))
    results = _run([*cases, bad])
    assert not results["broken"].ok
    report = STUDY.aggregate(results, tmp_path)
    assert any("broken" in n for n in report.notes)
    ref = results[bounce._key(u, 400.0)].values
    # the bounce of our model at 5 m/s: mostly vertical, in the band seen in flight
    assert 0.11 < ref["freq_hz"] < 0.2
    assert abs(ref["phase_zp_minus_zA_deg"]) < 30.0
    assert 0.4 < ref["zp_over_zA"] < 1.0
    assert ref["eigenvector"]["platform"]["z"][0] < 0.0  # Table 5.4's sign convention
    # aerodynamic damping grows with the wind
    assert ref["damping_ratio"] > results[bounce._key(2.0, 400.0)].values["damping_ratio"]
    b = ref["bode"]
    assert abs(b["peak_low_z_hz"] - ref["freq_hz"]) < 0.02  # the Bode peak is the mode
    # the high vertical peak is a true interior maximum of the 1-3 Hz search band (not its
    # edge) and lies within the study's ±25 % of the thesis' model peak (Figure 5.1: 2 Hz)
    f, mag_z = np.asarray(b["f_hz"]), np.asarray(b["mag"][2])
    k = int(np.argmin(np.abs(f - b["peak_high_z_hz"])))
    assert f[k - 1] > 1.0 and f[k + 1] < f[-1]
    assert mag_z[k] > mag_z[k - 1] and mag_z[k] > mag_z[k + 1]
    assert mag_z[k] > 2.0 * mag_z[np.argmin(np.abs(f - 1.0))]  # a resonance, not a slope
    f_high = thesis_value("figure_5_1", "vertical_high_peak_model").value
    assert abs(b["peak_high_z_hz"] / f_high - 1.0) < 0.25
    t54 = report.tables[0]
    assert all(r.kind is RowKind.THESIS_SIMULATION and r.reference is not None
               for r in t54.rows if "phase" not in r.label)
    fig51 = next(t for t in report.tables if t.title.startswith("Figure 5.1"))
    assert fig51.rows[0].kind is RowKind.VALIDATION
    assert {p.name for p in report.figures} == {"bounce_vs_wind.png", "figure_5_1_bode.png"}
    assert all(p.stat().st_size > 10_000 for p in report.figures)


@pytest.mark.slow
def test_fast_sweep(tmp_path):
    results = _run(STUDY.cases(1, True))
    assert all(r.ok for r in results.values())
    report = STUDY.aggregate(results, tmp_path)
    f = {k: r.values["freq_hz"] for k, r in results.items()}
    assert all(0.1 < v < 0.2 for v in f.values())
    # the stiffer 364 m circle gives a higher bounce frequency than 400 m at every wind
    for u in bounce.WINDS_FAST:
        assert f[bounce._key(u, 364.0)] > f[bounce._key(u, 400.0)]
    assert "Hz" in report.headline
