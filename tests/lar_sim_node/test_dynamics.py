"""Dynamics of the tethered structure: energy, slack, payout, force steps, integrator."""

from __future__ import annotations

from itertools import pairwise

import numpy as np
import pytest

from lar_sim_node.errors import NumericalInstabilityError
from lar_sim_node.kernels import tethers as kn
from lar_sim_node.kernels.records import Held, Scratch
from lar_sim_node.kernels.workspace import structure_of
from lar_sim_node.model import layout
from lar_sim_node.plant import Plant
from lar_sim_node.statics.equilibrium import solve_static_for_lengths

LOSSLESS = ("tether={name: plasma_5mm, damping_bl_Ns: 0.0, drag_coefficient: 0.0}",
            "leash={name: leash_12mm, length_m: 160, damping_bl_Ns: 0.0, drag_coefficient: 0.0}",
            "platform.drag_coefficient=0")


def _energy(plant: Plant) -> float:
    """Kinetic + gravitational + elastic energy − work potential of the constant w [J]."""
    s = plant.system
    x = plant.state
    ws = plant.workspace(x, still_air=True, force=np.zeros(3))
    ws.node_forces(x)
    pos, vel, mass = ws.scratch.pos, ws.scratch.vel, ws.scratch.mass
    g = s.C[layout.C_G]
    m = mass[: s.n_free]
    kin = 0.5 * np.sum(m * np.sum(vel[: s.n_free] ** 2, axis=1))
    grav = np.sum(m * g * pos[: s.n_free, 2])
    l = np.linalg.norm(pos[s.EI[:, 1]] - pos[s.EI[:, 0]], axis=1)
    lu = s.E[:, layout.E_LU0]
    eps = np.maximum((l - lu) / lu, 0.0)
    elastic = np.sum(0.5 * s.E[:, layout.E_EA] * lu * eps**2)
    top = int(s.C[layout.C_FNODE])
    work = -np.dot(plant.equilibrium.top_force, pos[top])
    return float(kin + grav + elastic + work)


def _kick(plant: Plant, dx: float = 0.05) -> None:
    """Displace the platform by dx in x, y and z (the test of Figure 3.8)."""
    x = plant.state
    p = plant.system.platform_node
    x[6 * p + 1] += dx
    x[6 * p + 3] += dx
    x[6 * p + 5] += dx
    plant.set_state(x)


def _run(plant: Plant, seconds: float, u=None, ud=None):
    n = round(seconds / plant.dt)
    z = np.zeros((n, plant.n_tethers))
    return plant.advance(z if u is None else u, z if ud is None else ud)


def _lossless_drift(scenario, n_sub: int) -> tuple[float, float]:
    plant = Plant(scenario("calm", *LOSSLESS), duration=5, n_sub_min=n_sub)
    e_eq = _energy(plant)
    _kick(plant)
    e0 = _energy(plant)
    energies = []
    for _ in range(10):
        _run(plant, 0.3)
        energies.append(_energy(plant))
    return float(np.max(np.abs(np.array(energies) - e0))), e0 - e_eq


def test_energy_is_conserved_without_drag_and_damping(scenario) -> None:
    """Lossless model: energy is constant but for RK4's own (h⁵) numerical dissipation of
    the stiff axial modes — 0.25 % of the kick's energy in 3 s at one sub-step per ms,
    ~30× less at two."""
    d1, excitation = _lossless_drift(scenario, 1)
    d2, _ = _lossless_drift(scenario, 2)
    assert excitation > 10.0  # joules put in by the 5 cm kick
    assert d1 < 5e-3 * excitation
    assert d2 < 2e-4 * excitation
    assert d1 / d2 > 16.0  # the error is the integrator's (≥ 4th order), not the model's


def test_energy_is_dissipated_with_drag_and_damping(scenario) -> None:
    plant = Plant(scenario("calm"), duration=5)
    e_eq = _energy(plant)
    _kick(plant)
    e = [_energy(plant) - e_eq]
    for _ in range(6):
        _run(plant, 0.5)
        e.append(_energy(plant) - e_eq)
    assert e[-1] < 0.5 * e[0]
    assert all(b <= a + 1e-6 * e[0] for a, b in pairwise(e)), e


def test_slack_element_carries_no_compression(scenario) -> None:
    plant = Plant(scenario("calm"), duration=1)
    s = plant.system
    x = plant.state
    # pull the first internal node of tether 1 down onto its anchor: the bottom element
    # is shorter than its unstretched length
    j = s.tether_node(0, 1)
    anchor = s.anchors[0]
    x[6 * j + 1], x[6 * j + 3], x[6 * j + 5] = anchor + 0.5 * (x[6 * j + 1:6 * j + 6:2] - anchor)
    nt = s.n_tethers
    nn = s.n_free + nt + 1
    pos = np.zeros((nn, 3))
    pos[s.n_free:s.n_free + nt] = s.anchors
    ten = np.zeros(s.EI.shape[0])
    force = np.zeros((nn, 3))
    mass = np.zeros(nn)
    st = structure_of(s)
    sc = Scratch(pos, np.zeros((nn, 3)), force, mass, ten, np.zeros(3))
    n_slack = kn.element_tensions(x, np.zeros(nt), np.zeros(nt), st, sc)
    assert n_slack == 1
    assert ten[s.bottom_elements[0]] == 0.0
    assert ten[1] > 0.0
    # and a node whose only pull is from taut elements feels no push from the slack one
    still = Held(np.zeros((s.EI.shape[0], 3)), np.zeros(3), np.zeros(3), np.zeros(1),
                 np.zeros((1, 3)))
    kn.node_forces(0.0, x, np.zeros(nt), np.zeros(nt), st, still, sc)
    q = pos[s.tether_node(0, 2)] - pos[j]
    # the node is pulled up along the second element (plus its weight), never pushed
    assert np.dot(force[j], q) > 0


def test_payout_ramp_moves_the_platform_as_the_statics_predict(scenario) -> None:
    sc = scenario("calm")
    plant = Plant(sc, duration=40)
    L0 = plant.equilibrium.tether_lengths.copy()
    n_ramp, n_hold = 2000, 28000
    rate = np.zeros((n_ramp + n_hold, 3))
    rate[:n_ramp, 0] = -0.1  # reel tether 1 in by 0.2 m over 2 s
    u = np.concatenate([[np.zeros(3)], np.cumsum(rate * plant.dt, axis=0)[:-1]])
    out = plant.advance(u, rate)
    final = out.platform_position[-5000:].mean(axis=0)
    moved = final - plant.equilibrium.platform_position
    assert np.linalg.norm(moved) > 0.1
    L1 = L0.copy()
    L1[0] -= 0.2
    predicted = solve_static_for_lengths(sc, L1, wind=plant.wind.mean_velocity).platform_position
    np.testing.assert_allclose(final, predicted, atol=0.01)
    # and the rigid-tripod kinematics (d_i · Δr = Δu_i) gives the direction to ~10 %
    d = (plant.equilibrium.platform_position - plant.equilibrium.winch_positions)
    d /= np.linalg.norm(d, axis=1)[:, None]
    kin = np.linalg.solve(d, np.array([-0.2, 0.0, 0.0]))
    assert np.dot(kin, moved) / (np.linalg.norm(kin) * np.linalg.norm(moved)) > 0.99


def test_force_step_settles_on_the_new_static_equilibrium(scenario, tmp_path) -> None:
    """A leash-force step (2178.2 → 2400 N at 0.5 s) in still air: the platform settles
    where the forward static solve puts it for the new force and the same lengths.
    (A sideways step would also work but the 160 m leash swings for minutes in still
    air before it settles.)"""
    series = tmp_path / "step.csv"
    series.write_text("t_s,wx_N,wy_N,wz_N\n0,0,0,2178.2\n0.5,0,0,2178.2\n0.501,0,0,2400\n"
                      "100,0,0,2400\n")
    sc0 = scenario("calm")
    start = Plant(sc0, duration=1).equilibrium  # equilibrium under w(0)
    plant = Plant(scenario("calm", f"leash_force.series_file={series}"), duration=30,
                  static=start)
    out = _run(plant, 30.0)
    before = out.platform_position[400]
    np.testing.assert_allclose(before, start.platform_position, atol=1e-6)
    final = out.platform_position[-10000:].mean(axis=0)  # the bounce decays slowly in still air
    predicted = solve_static_for_lengths(sc0, start.tether_lengths,
                                         wind=plant.wind.mean_velocity,
                                         top_force=np.array([0.0, 0.0, 2400.0]))
    assert final[2] - start.platform_position[2] > 0.05  # the platform rose
    np.testing.assert_allclose(final, predicted.platform_position, atol=1.5e-3)
    np.testing.assert_allclose(out.tether_tension_top[-10000:].mean(axis=0),
                               predicted.tether_tension_top, rtol=1e-3)


def test_rk4_step_is_converged_against_half_steps(scenario) -> None:
    """Above the stability limit the tension-only clamp hides the instability as bounded
    chatter, so compare with a run at twice the sub-steps, not merely for NaN."""
    sc = scenario("symmetric", "aerostat.model=prescribed")
    a = Plant(sc, duration=3)
    b = Plant(sc, duration=3, n_sub_min=2)
    _kick(a)
    _kick(b)
    oa, ob = _run(a, 2.0), _run(b, 2.0)
    assert ob.substeps.min() >= 2 * oa.substeps.max() or ob.substeps.min() >= 2
    np.testing.assert_allclose(oa.platform_position, ob.platform_position, atol=1e-5)
    # the kick's first milliseconds ring the stiffest axial modes; after 0.1 s they are
    # damped out and the tensions agree closely
    np.testing.assert_allclose(oa.tether_tension_top[100:], ob.tether_tension_top[100:],
                               rtol=1e-4)


def test_sub_steps_follow_the_bottom_element_length(scenario) -> None:
    plant = Plant(scenario("calm"), duration=1)
    n = 10
    rest = plant.advance(np.zeros((n, 3)), np.zeros((n, 3))).substeps
    short = plant.system.E[0, layout.E_LU0] - 10.0  # bottom elements reeled in to 10 m
    u = np.full((n, 3), -short)
    lam10 = kn.stability_bound(plant.system.EI, plant.system.E, plant.system.C, u[0], 1e-6)
    lam0 = kn.stability_bound(plant.system.EI, plant.system.E, plant.system.C, np.zeros(3),
                              1e-6)
    assert lam10 > 2.0 * lam0
    assert int(np.ceil(plant.dt * lam10 / 2.6)) > rest.max()


def test_non_finite_state_raises_a_named_error(scenario) -> None:
    plant = Plant(scenario("calm"), duration=1)
    x = plant.state
    x[6 * plant.system.platform_node + 4] = np.inf
    plant.set_state(x)
    with pytest.raises(NumericalInstabilityError, match=r"non-finite state at t = "):
        _run(plant, 0.01)
