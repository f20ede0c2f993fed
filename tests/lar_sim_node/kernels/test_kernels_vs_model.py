"""The compiled kernel (kernels/tethers.py) against the NumPy references of model/: the
per-node forces and the right-hand side on random but physical states.

Tolerances: float round-off (1e-9 of the largest force) for tension, damping, weight,
platform drag and the prescribed force. The kernel's loading function f_q takes η from a
9th-order minimax arctangent (|Δη| < 1.1e-5 rad, see ``kernels.tethers._angle``), so
wherever there is drag the bound adds ½ K max|f_q'| · 1.1e-5 per element end.
"""

from __future__ import annotations

import numpy as np
import pytest

from lar_sim_node.analysis.linearize import tether_only
from lar_sim_node.kernels import tethers as kn
from lar_sim_node.model import layout
from lar_sim_node.model.assembly import Mode
from lar_sim_node.model.leash_force import force_at
from lar_sim_node.model.platform import platform_forces
from lar_sim_node.model.tether import RK4_REAL_AXIS_LIMIT, Tether, chain_forces, loading_functions
from lar_sim_node.plant import Plant, build_scenario_wind

ETA_ERR = 1.1e-5  # rad, bound of the kernel's arctangent
_eta = np.linspace(0.0, np.pi / 2, 20001)
FQ_SLOPE = float(np.max(np.abs(np.gradient(loading_functions(_eta)[1], _eta))))


@pytest.fixture(scope="module", params=["top", "platform"])
def plant(request, scenario) -> Plant:
    sc = scenario("symmetric", "aerostat.model=prescribed")
    if request.param == "platform":
        sc = tether_only(sc)
    p = Plant(sc, wind=build_scenario_wind(sc, duration=1.0, steady=True), duration=1.0)
    assert p.mode.value == request.param
    return p


def _lines(plant: Plant):
    """(line params, element indices, node indices, winch index or −1) of every line."""
    s, sc = plant.system, plant.scenario
    for i in range(s.n_tethers):
        els = np.arange(i * s.n_el, (i + 1) * s.n_el)
        yield sc.tether, els, i
    if len(s.leash_elements):
        yield sc.leash, s.leash_elements, -1


def _reference(plant: Plant, x, u, udot, wind_el, wind_p, w):
    """Net node forces [N] and the drag-approximation bound [N] from model/ alone."""
    s, sc = plant.system, plant.scenario
    env = sc.environment
    nf, nt = s.n_free, s.n_tethers
    pos, vel, _ = s.unpack(x)
    P = np.zeros((nf + nt + 1, 3))
    V = np.zeros_like(P)
    P[:nf], V[:nf] = pos, vel
    P[nf:nf + nt] = s.anchors
    F = np.zeros_like(P)
    bound = np.zeros(len(P))
    for line, els, winch in _lines(plant):
        nodes = np.concatenate([[s.EI[els[0], 0]], s.EI[els, 1]])
        lu = s.E[els, layout.E_LU0].copy()
        lu_dot = np.zeros(len(els))
        if winch >= 0:
            lu[0] += u[winch]
            lu_dot[0] = udot[winch]
        Fi, _ = chain_forces(P[nodes], lu, line, env.rho_air, env.g, wind_el[els], V[nodes],
                             lu_dot)
        F[nodes] += Fi
        v = 0.5 * (V[nodes][1:] + V[nodes][:-1]) - wind_el[els]
        K = 0.5 * env.rho_air * line.drag_coefficient * line.diameter * lu * np.sum(v * v, 1)
        half = 0.5 * K * FQ_SLOPE * ETA_ERR
        bound[nodes[:-1]] += half
        bound[nodes[1:]] += half
    p = s.platform_node
    F[p] += platform_forces(V[p], wind_p, sc.platform, env)
    if plant.mode is Mode.TOP:
        F[int(s.C[layout.C_TOP])] += w
    elif plant.mode is Mode.PLATFORM:
        F[p] += w
    return F, bound


def _random_state(plant: Plant, rng: np.random.Generator, moving: bool):
    s = plant.system
    pos, vel, _ = s.unpack(plant.state)
    pos = pos + rng.normal(0.0, 0.05, pos.shape)
    vel = rng.normal(0.0, 0.05, vel.shape) if moving else np.zeros_like(vel)
    x = s.pack(pos, vel)
    u = rng.uniform(-0.5, 0.5, s.n_tethers)
    udot = rng.uniform(-0.3, 0.3, s.n_tethers) if moving else np.zeros(s.n_tethers)
    return x, u, udot


@pytest.mark.parametrize("seed", [1, 2, 3])
@pytest.mark.parametrize("moving", [False, True], ids=["at_rest", "moving"])
def test_node_forces_match_the_model(plant, seed, moving) -> None:
    rng = np.random.default_rng(seed)
    x, u, udot = _random_state(plant, rng, moving)
    w = plant.equilibrium.top_force + rng.normal(0.0, 50.0, 3)
    ws = plant.workspace(x, still_air=not moving, force=w)
    F_kernel = ws.node_forces(x, u, udot)
    F_ref, bound = _reference(plant, x, u, udot, ws.held.wind_el, ws.held.wind_p, w)
    nf = plant.system.n_free
    scale = float(np.max(np.abs(ws.scratch.tension)))
    assert scale > 100.0  # the tethers are taut: the comparison is not trivial
    tol = 1e-9 * scale + bound[:, None]
    err = np.abs(F_kernel - F_ref)[:nf]
    assert np.all(err <= tol[:nf]), float(np.max(err - tol[:nf]))
    if not moving:
        assert np.max(bound) == 0.0  # still air and at rest: no drag at all


def test_rhs_is_force_over_lumped_mass(plant) -> None:
    rng = np.random.default_rng(11)
    x, u, udot = _random_state(plant, rng, moving=True)
    ws = plant.workspace(x)
    xd = plant.rhs(x, u, udot=udot, workspace=ws)
    s = plant.system
    F_ref, bound = _reference(plant, x, u, udot, ws.held.wind_el, ws.held.wind_p,
                              force_at(0.0, ws.held.wt, ws.held.wv)[0])
    m = np.zeros(len(F_ref))
    for e in range(s.EI.shape[0]):
        lu = s.E[e, layout.E_LU0] + (u[s.EI[e, 2]] if s.EI[e, 2] >= 0 else 0.0)
        m[s.EI[e, :2]] += 0.5 * s.E[e, layout.E_MU] * lu
    m[s.platform_node] += plant.scenario.platform.mass
    nf = s.n_free
    acc = xd[: 6 * nf].reshape(nf, 3, 2)
    np.testing.assert_array_equal(acc[:, :, 1], s.unpack(x)[1])  # ṙ = v exactly
    tol = (1e-9 * np.max(np.abs(ws.scratch.tension)) + bound[:nf, None]) / m[:nf, None]
    assert np.all(np.abs(acc[:, :, 0] - F_ref[:nf] / m[:nf, None]) <= tol)


def test_loading_functions_match() -> None:
    eta = np.random.default_rng(5).uniform(0.0, np.pi / 2, 200)
    fp, fq = loading_functions(eta)
    for k in range(len(eta)):
        kp, kq = kn.loading(np.cos(eta[k]), np.sin(eta[k]))
        assert kp == pytest.approx(fp[k], abs=1e-12)
        assert abs(kq - fq[k]) <= FQ_SLOPE * ETA_ERR


def test_prescribed_force_series_matches() -> None:
    wt = np.array([0.0, 0.4, 1.0, 2.5])
    wv = np.random.default_rng(9).normal(0.0, 100.0, (4, 3))
    out = np.empty(3)
    for t in (-1.0, 0.0, 0.2, 0.4, 0.77, 2.5, 4.0):
        kn._force_at(t, wt, wv, out)
        np.testing.assert_allclose(out, force_at(t, wt, wv)[0], rtol=1e-13, atol=1e-12)


def test_stable_step_matches_the_kernel_bound(plant) -> None:
    """The Gershgorin bound of the step loop is the model's, at the fastest node (an
    internal tether node), for a payout that shortens every bottom element."""
    s = plant.system
    u = np.full(s.n_tethers, -10.0)
    lam = kn.stability_bound(s.EI, s.E, s.C, u, 1e-6)
    lu = s.E[: s.n_el, layout.E_LU0].copy()
    lu[0] += u[0]
    h = Tether(plant.scenario.tether, lu, plant.scenario.environment).stable_step()
    assert h == pytest.approx(RK4_REAL_AXIS_LIMIT / lam, rel=1e-12)
