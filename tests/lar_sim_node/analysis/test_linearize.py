"""Linear model (section 3.8): shapes, structure, and agreement with the nonlinear plant
(the zero-input response of Figure 3.8)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import expm

from lar_sim_node.analysis.linearize import linearize, modes, tether_only
from lar_sim_node.plant import Plant, build_scenario_wind


@pytest.fixture(scope="module")
def sym_linear(scenario):
    return linearize(scenario("symmetric"))


def test_tether_only_model_has_the_eq_6_2_layout(sym_linear) -> None:
    lm = sym_linear
    assert lm.A.shape == (168, 168)
    assert lm.B.shape == (168, 3)
    np.testing.assert_array_equal(lm.platform_rows + 1, [163, 164, 165, 166, 167, 168])
    # position rows integrate velocities: d(x)/dt = ẋ exactly
    for r in range(1, 168, 2):
        row = np.zeros(168)
        row[r - 1] = 1.0
        np.testing.assert_allclose(lm.A[r], row, atol=1e-6)
    # G: only the platform velocity rows, 1/m of the platform node
    nz = np.nonzero(lm.G)[0]
    np.testing.assert_array_equal(nz, [162, 164, 166])
    assert lm.G[162, 0] < 1 / 17.9  # 1/m with 17.9 kg plus half of the adjoining elements
    # stable: every eigenvalue in the left half-plane (beyond FD noise at the origin)
    assert np.max(np.linalg.eigvals(lm.A).real) < 1e-6


def test_linear_and_nonlinear_zero_input_responses_agree(scenario, sym_linear) -> None:
    """Figure 3.8: platform displaced by 5 cm in x, y, z, released, u = 0, steady wind."""
    lm = sym_linear
    sc = tether_only(scenario("symmetric"))
    plant = Plant(sc, wind=build_scenario_wind(sc, duration=1.0, steady=True), duration=1.0)
    x = plant.state
    dx = np.zeros_like(x)
    dx[lm.platform_rows[[1, 3, 5]]] = 0.05
    plant.set_state(x + dx)
    n = 8000
    out = plant.advance(np.zeros((n, 3)), np.zeros((n, 3)))
    nonlin = out.platform_position - lm.C @ lm.x0
    Phi = expm(lm.A * 0.1)  # exact discretisation of the linear model at 10 Hz
    xs = dx.copy()
    lin = []
    for _ in range(80):
        xs = Phi @ xs
        lin.append(lm.C @ xs)
    lin = np.array(lin)
    sampled = nonlin[99::100]
    peak = np.max(np.abs(sampled), axis=0)
    err = np.max(np.abs(sampled - lin), axis=0)
    assert np.all(err < 0.05 * np.maximum(peak, 0.01)), (err, peak)


def test_modes_are_sorted_and_damped(sym_linear) -> None:
    ms = modes(sym_linear, fmax=1.0)
    assert len(ms) > 3
    f = [m["freq_hz"] for m in ms]
    assert f == sorted(f)
    for m in ms:
        assert 0.0 < m["damping_ratio"] < 1.0
        assert sum(m["platform_share_xyz"]) == pytest.approx(1.0)


@pytest.mark.parametrize("full", [False, True], ids=["tether_only", "full"])
def test_linearize_is_the_plain_kernel_central_difference_bit_for_bit(scenario, full) -> None:
    """Plant.jacobian over Plant.workspace changes no bit against the kernel called with a
    workspace assembled here by hand (the pre-issue-10 code of linearize)."""
    from lar_sim_node.kernels import tethers as kn
    from lar_sim_node.kernels.records import Held, Scratch, Structure
    from lar_sim_node.model.assembly import Mode

    sc = scenario("symmetric")
    lm = linearize(sc, full=full)
    model_sc = sc if full else tether_only(sc)
    plant = Plant(model_sc, wind=build_scenario_wind(model_sc, duration=1.0, steady=True),
                  duration=1.0)
    s = plant.system
    nt, nf, ne = s.n_tethers, s.n_free, s.EI.shape[0]
    nn = nf + nt + 1
    pos = np.zeros((nn, 3))
    pos[nf:nf + nt] = s.anchors
    positions, _, body = s.unpack(plant.state)
    allpos = pos.copy()
    allpos[:nf] = positions
    aero = plant.equilibrium.aerostat
    if aero is not None:
        allpos[nf + nt] = aero.attachment
    mid = 0.5 * (allpos[s.EI[:, 0]] + allpos[s.EI[:, 1]])
    wind_el = np.ascontiguousarray(plant.wind.mean_velocity(mid))
    wind_p = np.ascontiguousarray(plant.wind.mean_velocity(positions[s.platform_node])[0])
    wind_cm = (np.ascontiguousarray(plant.wind.mean_velocity(body[1:6:2])[0])
               if body is not None else wind_p.copy())
    P = aero.params if aero is not None else np.zeros(1)
    w = plant.equilibrium.top_force if s.mode is not Mode.BODY else np.zeros(3)
    work = Scratch(pos, np.zeros((nn, 3)), np.zeros((nn, 3)), np.zeros(nn), np.zeros(ne),
                   np.zeros(3))
    held = Held(wind_el, wind_p, wind_cm, np.zeros(1), np.ascontiguousarray(w[None, :]))
    st = Structure(s.EI, s.E, s.C, s.anchors, P, s.top_elements, s.bottom_elements, -1, -1)

    def f(x: np.ndarray, u: np.ndarray) -> np.ndarray:
        xd = np.zeros_like(x)
        kn.rhs(0.0, x, u, np.zeros(nt), st, held, work, xd)
        return xd

    x0, u0, d = plant.state, np.zeros(nt), 1e-6
    for i in (0, 1, s.platform_node * 6 + 4, len(x0) - 1):
        e = np.zeros(len(x0))
        e[i] = d
        np.testing.assert_array_equal(lm.A[:, i], (f(x0 + e, u0) - f(x0 - e, u0)) / (2 * d))
    for j in range(nt):
        e = np.zeros(nt)
        e[j] = d
        np.testing.assert_array_equal(lm.B[:, j], (f(x0, u0 + e) - f(x0, u0 - e)) / (2 * d))


def _winch_ss(lm, ct):
    """The eq. 6.3 winches (ζ = 0.44, ω_n = 200 rad/s) as a python-control system
    from the commands ``udot_c*`` to the payouts ``u*`` (the names of ``to_ss``)."""
    from lar_controller.design.augment import winch_model

    m = lm.B.shape[1]
    Aw, Bw, Cw = winch_model(m)
    return ct.ss(Aw, Bw, Cw, 0, inputs=[f"udot_c{i + 1}" for i in range(m)],
                 outputs=[f"u{i + 1}" for i in range(m)], name="winches")


def test_python_control_loop_of_to_ss_and_compensator_has_the_closed_loop_eigenvalues(
        sym_linear) -> None:
    """The real 168-state model as ``control.StateSpace`` with named signals: winches and
    tethers connected by name, sampled (ZOH), closed with the LQG compensator by
    ``ct.feedback`` — the eigenvalues of ``lqg_closed_loop`` (the project's own check)."""
    import control as ct

    from lar_controller.design.closed_loop import lqg_closed_loop
    from lar_controller.design.pipeline import design_gains
    from lar_sim_node.design.gain_design import design_model

    lm = sym_linear
    P = lm.to_ss()
    assert P.input_labels == ["u1", "u2", "u3", "w_x", "w_y", "w_z"]
    assert P.output_labels == ["x", "y", "z"] and P.nstates == 168 and P.isctime()
    dm = design_model(lm)
    gains = design_gains("ff_lqg", **dm, rate_hz=10.0, platform_position=lm.platform_position,
                         leash_force=lm.w0, platform_mass=lm.platform_mass,
                         Q_y=1e3 * np.eye(3), sigma_gps=0.01)
    m = lm.B.shape[1]
    names_z = ["x", "y", "z"] + [f"u{i + 1}" for i in range(m)]
    plant = ct.interconnect([_winch_ss(lm, ct), P], inputs=[f"udot_c{i + 1}" for i in range(m)],
                            outputs=names_z, ignore_inputs=["w_x", "w_y", "w_z"])
    Pd = ct.c2d(plant, 0.1, method="zoh")
    K = gains.compensator_ss(feedforward=False)
    assert K.dt == pytest.approx(0.1) and K.input_labels[:4] == ["z_x", "z_y", "z_z", "z_u1"]
    loop = ct.feedback(Pd, K, sign=1)  # the compensator's output is already −K x̂
    ours = np.linalg.eigvals(lqg_closed_loop(gains, dm["A"], dm["B"], dm["G"], dm["C"]))
    theirs = np.linalg.eigvals(loop.A)
    assert theirs.shape == ours.shape
    # same spectrum: each of ours has one of theirs within 1e-7 (eigenvalues of a
    # 358-state matrix built two ways; the ZOH differs by the order of summation only)
    d = np.abs(ours[:, None] - theirs[None, :]).min(axis=1)
    assert np.max(d) < 1e-7, np.max(d)
    assert np.max(np.abs(theirs)) < 1.0  # and the loop is stable
    _, zeta, _ = ct.damp(loop, doprint=False)  # python-control reads the modes too
    assert np.all(zeta > 0)
