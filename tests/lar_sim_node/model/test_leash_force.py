"""model/leash_force.py: eq. 4.2 geometry, the prescribed series and the steady estimate."""

from __future__ import annotations

import numpy as np
import pytest

from lar_sim_node.model.leash_force import force_at, leash_force, steady_leash_force


def test_eq_4_2_points_along_the_chord_with_the_measured_magnitude() -> None:
    r_p = np.array([0.0, 0.0, 100.0])
    r_a = np.array([30.0, 40.0, 220.0])  # chord (30, 40, 120), length 130
    w = leash_force(1300.0, r_a, r_p)
    np.testing.assert_allclose(w, [300.0, 400.0, 1200.0], rtol=1e-14)
    # vectorised: one row per sample, the same numbers
    W = leash_force(np.array([1300.0, 650.0]), np.vstack([r_a, r_a]), np.vstack([r_p, r_p]))
    np.testing.assert_allclose(W, [[300.0, 400.0, 1200.0], [150.0, 200.0, 600.0]], rtol=1e-14)
    assert np.all(np.isnan(leash_force(100.0, r_p, r_p)))  # coincident ends: undefined


def test_force_series_interpolates_and_holds_outside() -> None:
    wt = np.array([0.0, 1.0, 3.0])
    wv = np.array([[0.0, 0.0, 100.0], [10.0, 0.0, 200.0], [10.0, -20.0, 200.0]])
    w = force_at(np.array([-1.0, 0.5, 2.0, 9.0]), wt, wv)
    np.testing.assert_allclose(w, [[0, 0, 100], [5, 0, 150], [10, -10, 200], [10, -20, 200]])
    np.testing.assert_array_equal(force_at(np.array([4.0, 5.0]), np.zeros(1), wv[:1]),
                                  np.repeat(wv[:1], 2, axis=0))


def test_steady_leash_force_is_lift_plus_drag(scenario) -> None:
    sc = scenario("symmetric")
    np.testing.assert_array_equal(steady_leash_force(sc, np.zeros(3)),
                                  [0.0, 0.0, sc.aerostat.net_lift])
    U = np.array([6.0, 0.0, 0.0])
    w = steady_leash_force(sc, U)
    assert w[0] == pytest.approx(0.5 * sc.environment.rho_air * sc.aerostat.drag_area * 36.0)
    assert w[1] == 0.0 and w[2] == sc.aerostat.net_lift
