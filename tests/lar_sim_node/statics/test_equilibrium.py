"""Static equilibrium (section 3.7): balance at every node, symmetry, errors, CLI keys."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from lar_sim_node.errors import SlackTetherError, UnreachableGeometryError
from lar_sim_node.model.tether import chain_forces
from lar_sim_node.plant import build_scenario_wind
from lar_sim_node.statics.equilibrium import solve_static


def _solve(sc, **kw):
    wind = build_scenario_wind(sc, duration=1.0, steady=True)
    return solve_static(sc, wind=wind.mean_velocity, **kw), wind


@pytest.mark.parametrize("name", ["calm", "symmetric", "flight_2004_03_11", "flight_2004_03_23",
                                  "flight_2004_04_21", "flight_2004_06_15", "flight_2005_05_06",
                                  "flight_2005_05_27"])
def test_every_node_is_in_balance(scenario, name) -> None:
    sc = scenario(name)
    sol, wind = _solve(sc)
    # the compiled kernel's net force on every free node at rest
    assert sol.max_residual_N < 1e-4
    # and independently, the NumPy chain forces of each tether at its internal nodes
    N = sc.discretization.tether_elements
    for i in range(sc.geometry.n_tethers):
        P = sol.tether_nodes[i]
        F, T = chain_forces(P, np.full(N, sol.tether_lengths[i] / N), sc.tether,
                            sc.environment.rho_air, sc.environment.g,
                            wind.mean_velocity(0.5 * (P[1:] + P[:-1])))
        assert np.max(np.abs(F[1:-1])) < 1e-4
        assert np.all(T > 0)
    np.testing.assert_allclose(sol.platform_position, sc.geometry.platform_target(), atol=1e-9)


def test_symmetric_calm_tensions_are_equal_and_vertical_balance_holds(scenario) -> None:
    sc = scenario("calm")
    sol, _ = _solve(sc)
    T = sol.tether_tension_top
    np.testing.assert_allclose(T, T[0], rtol=1e-9)
    # vertical balance of the platform: Σ T_i sin(elev_i) = leash pull − weights lumped
    d = sol.tether_nodes[:, -2] - sol.tether_nodes[:, -1]
    down = -(d[:, 2] / np.linalg.norm(d, axis=1)) * T
    leash_pull = sol.leash_force_platform[2]
    # half of each top element and of the bottom leash element sit on the platform node
    half_leash = 0.5 * sc.leash.linear_density * sc.leash_length / 2 * sc.environment.g
    total_lumped = sc.platform.mass * sc.environment.g + np.sum(
        0.5 * sc.tether.linear_density * sol.tether_lengths / 10 * sc.environment.g) + half_leash
    assert down.sum() == pytest.approx(leash_pull - total_lumped, rel=1e-9)


def test_rotating_the_winches_rotates_the_tensions(scenario) -> None:
    """Winches rotated by 120° under the same wind: the tensions cycle with them; winches
    and wind rotated together: nothing changes."""
    base = scenario("symmetric")
    sol0, _ = _solve(base)
    assert np.ptp(sol0.tether_tension_top) > 100.0  # the wind makes them differ
    # bearings 140°, 20°, −100°: new winch 1 stands where winch 3 stood, and so on
    rot = scenario("symmetric", "geometry.first_winch_bearing_deg=140")
    sol1, _ = _solve(rot)
    np.testing.assert_allclose(sol1.tether_tension_top, np.roll(sol0.tether_tension_top, 1),
                               rtol=1e-6)
    both = scenario("symmetric", "geometry.first_winch_bearing_deg=140",
                    "wind.direction_deg=300")
    sol2, _ = _solve(both)
    np.testing.assert_allclose(sol2.tether_tension_top, sol0.tether_tension_top, rtol=1e-6)


def test_wind_loads_the_upwind_tether(scenario) -> None:
    sc = scenario("symmetric", "wind.direction_deg=200")  # blows away from winch 1 (20°)
    sol, _ = _solve(sc)
    bearings = np.degrees(np.arctan2(sol.winch_positions[:, 1], sol.winch_positions[:, 0]))
    upwind = int(np.argmin(np.abs(((bearings - 20.0) + 180) % 360 - 180)))
    # the tether anchored upwind (opposite to where the wind blows) is the tightest
    assert upwind == int(np.argmax(sol.tether_tension_top))


@pytest.mark.parametrize("n", [4, 5, 6])
def test_more_tethers_share_by_minimum_norm(scenario, n) -> None:
    sc = scenario("calm", f"geometry.n_tethers={n}")
    sol, _ = _solve(sc)
    assert sol.max_residual_N < 1e-4
    T = sol.tether_tension_top
    np.testing.assert_allclose(T, T.mean(), rtol=1e-6)  # symmetric: minimum norm = equal
    assert len(T) == n


def test_slack_tether_is_named(scenario) -> None:
    sc = scenario("flight_2004_03_23", "aerostat.net_lift_N=900", "wind.speed_mps=7")
    with pytest.raises(SlackTetherError, match=r"tether 3 would be slack"):
        _solve(sc)


def test_unreachable_point_is_reported(scenario) -> None:
    sc = scenario("calm", "geometry.base_radius_m=120", "geometry.zenith_deg=60")
    with pytest.raises(UnreachableGeometryError, match=r"outside the winch circle"):
        _solve(sc)


def test_cli_json_keys_and_exit_codes(tmp_path) -> None:
    out = subprocess.run([sys.executable, "-m", "lar_sim_node.cli", "static", "calm", "--json"],
                         capture_output=True, text=True, check=True)
    data = json.loads(out.stdout)
    for key in ("winch_positions_m", "platform_position_m", "tether_unstretched_length_m",
                "tether_tension_top_N", "tether_tension_bottom_N", "leash_tension_N",
                "max_residual_N", "tether_EA_N", "tether_linear_density_kg_m"):
        assert key in data
    assert np.shape(data["winch_positions_m"]) == (3, 3)
    assert data["tether_EA_N"] == pytest.approx(38e9 * np.pi * 0.0025**2)
    bad = subprocess.run([sys.executable, "-m", "lar_sim_node.cli", "static", "calm", "--set",
                          "geometry.base_radius_m=120", "--set", "geometry.zenith_deg=60"],
                         capture_output=True, text=True)
    assert bad.returncode == 2  # the scenario's target is outside the workspace: user error
    assert "configuration error" in bad.stderr and "outside the winch circle" in bad.stderr
    assert "Traceback" not in bad.stderr
    typo = subprocess.run([sys.executable, "-m", "lar_sim_node.cli", "static", "calm", "--set",
                           "wind.sped_mps=3"], capture_output=True, text=True)
    assert typo.returncode == 2
    assert "speed_mps" in typo.stderr
