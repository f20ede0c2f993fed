"""RK4 step choice against the Jacobian spectrum (docs/integrator.md)."""

from __future__ import annotations

import pytest

from lar_sim_node.analysis.stability import stability_report
from lar_sim_node.plant import Plant


def test_step_is_inside_the_rk4_region_and_the_limit_is_the_damping(scenario) -> None:
    plant = Plant(scenario("symmetric", "aerostat.model=prescribed"), duration=1)
    lu = plant.system.E[0, 0]
    rows = stability_report(plant, (0.0, 10.0 - lu))
    eq, short = rows
    # the overdamped axial modes: real, about −2450 1/s, limit ≈ 1.1 ms at 43.6 m elements
    assert eq["max_abs_eig"] == pytest.approx(-eq["min_real_eig"], rel=1e-6)
    assert 2300 < eq["max_abs_eig"] < 2600
    assert eq["rk4_limit_step_ms"] == pytest.approx(1.125, abs=0.075)
    # a 10 m bottom element halves the limit; the plant then takes more sub-steps
    assert 0.4 < short["rk4_limit_step_ms"] < 0.6
    assert short["substeps"] > eq["substeps"]
    for r in rows:
        assert plant.dt / r["substeps"] * 1e3 <= r["rk4_limit_step_ms"]
        assert r["max_amplification"] <= 1.0 + 1e-7
        assert r["gershgorin_bound"] >= r["max_abs_eig"]  # the bound is an upper bound
