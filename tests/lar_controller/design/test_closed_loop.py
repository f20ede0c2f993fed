"""Closed-loop matrices reproduce the controllers step by step; modes from eigenvalues."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg
from ctrl_toys import LEASH_EQ, PLATFORM_MASS, SETPOINT, WINCHES, make_measurement, toy_tether_model

from lar_controller.design.augment import augment_winch
from lar_controller.design.closed_loop import discrete_modes, lqg_closed_loop, pid_closed_loop
from lar_controller.design.discretize import c2d_zoh
from lar_controller.design.pipeline import design_gains
from lar_controller.errors import DesignError
from lar_controller.interface import ControllerContext
from lar_controller.registry import make_controller
from lar_sim_node.studies.thesis import thesis_value

MODEL = toy_tether_model(k=500.0, c=10.0)
FREE = ControllerContext(WINCHES, SETPOINT, 10.0, 1e9, 1e9)  # limits out of the way


def _plant() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    At, Bt, _, Ct = augment_winch(*MODEL)
    Ad, Bd = c2d_zoh((At, Bt), 10.0)
    return Ad, Bd, Ct


def _run(controller, x0: np.ndarray, steps: int) -> np.ndarray:
    Ad, Bd, Ct = _plant()
    iu, iud = 6 + 2 + 3 * np.arange(3), 6 + 1 + 3 * np.arange(3)
    x = x0.copy()

    def meas():
        return make_measurement(SETPOINT + Ct @ x, x[iu], x[iud], leash_force=LEASH_EQ)

    controller.activate(meas())
    us = []
    for _ in range(steps):
        u = controller.update(meas(), 0.1)
        us.append(u)
        x = Ad @ x + Bd @ u
    return np.array(us)


def test_lqg_closed_loop_matches_controller() -> None:
    A, B, G, C = MODEL
    gains = design_gains("lqg", A=A, B=B, G=G, C=C, rate_hz=10.0, platform_position=SETPOINT,
                         leash_force=LEASH_EQ, platform_mass=PLATFORM_MASS,
                         winch_positions=WINCHES, Q_y=1e3 * np.eye(3))
    c = make_controller("lqg")
    c.configure(FREE, {"gains": gains})
    x0 = np.zeros(15)
    x0[[1, 3, 5]] = [0.01, -0.005, 0.02]  # platform displaced
    x0[[7, 8]] = [0.01, 0.002]  # winch 1 moving
    us = _run(c, x0, 40)
    M = lqg_closed_loop(gains, A, B, G, C)
    n_e = gains.Ad.shape[0]
    xe = np.zeros(n_e)
    xe[[7, 8]] = x0[[7, 8]]  # activate() puts the measured payout and rate in the prior
    s = np.concatenate([x0, xe])
    Kx = np.hstack([gains.K, np.zeros((3, n_e - gains.K.shape[1]))])
    for k in range(40):
        xh = s[15:] + gains.M @ (gains.Cz[:, :15] @ s[:15] - gains.Cz @ s[15:])
        np.testing.assert_allclose(-Kx @ xh, us[k], atol=1e-12)
        s = M @ s
    assert np.max(np.abs(np.linalg.eigvals(M))) < 1.0


def test_pid_closed_loop_matches_controller() -> None:
    A, B, G, C = MODEL
    c = make_controller("pid")
    c.configure(FREE, {"integral_limit": 1e9})
    x0 = np.zeros(15)
    x0[[1, 3, 5]] = [1e-5, -2e-5, 3e-5]  # small: the linearisation of eq. 3.23 holds
    us = _run(c, x0, 60)
    M = pid_closed_loop(A, B, G, C, winch_positions=WINCHES, platform_position=SETPOINT,
                        rate_hz=10.0)
    N = (SETPOINT - WINCHES) / np.linalg.norm(SETPOINT - WINCHES, axis=1)[:, None]
    e0 = -N @ x0[[1, 3, 5]]
    s = np.concatenate([x0, -0.3 * e0, np.zeros(3), e0])  # bumpless integral, filter at rest
    Ct = augment_winch(*MODEL).C
    for k in range(60):
        e = -N @ Ct @ s[:15]
        d = (0.2 / 0.3) * s[18:21] + (1 - 0.2 / 0.3) / 0.1 * (e - s[21:])
        u = 0.3 * e + 0.05 * d + s[15:18]
        np.testing.assert_allclose(u, us[k], rtol=1e-4, atol=1e-10)
        s = M @ s


def test_pid_gain_limits_stability() -> None:
    A, B, G, C = MODEL
    kw = {"winch_positions": WINCHES, "platform_position": SETPOINT, "rate_hz": 10.0}
    stable = pid_closed_loop(A, B, G, C, **kw)
    assert np.max(np.abs(np.linalg.eigvals(stable))) < 1.0
    unstable = pid_closed_loop(A, B, G, C, kp=25.0, **kw)
    assert np.max(np.abs(np.linalg.eigvals(unstable))) > 1.0


def test_discrete_modes_recover_frequency_and_damping() -> None:
    f_table = thesis_value("table_5_4", "frequency").value  # the bounce mode of Table 5.4
    wn, zeta, fs = 2 * np.pi * f_table, thesis_value("table_5_4", "damping_ratio").value, 10.0
    Ad = scipy.linalg.expm(np.array([[-2 * zeta * wn, -wn**2], [1.0, 0.0]]) / fs)
    z, f, d = discrete_modes(Ad, fs)
    np.testing.assert_allclose(f, [f_table, f_table], rtol=1e-10)
    np.testing.assert_allclose(d, [zeta, zeta], rtol=1e-10)
    assert np.all(np.abs(z) < 1.0)


def test_lqg_closed_loop_refuses_other_sizes() -> None:
    A, B, G, C = MODEL
    gains = design_gains("ff_pid", A=A, B=B, G=G, C=C, rate_hz=10.0, platform_position=SETPOINT,
                         leash_force=LEASH_EQ, platform_mass=PLATFORM_MASS)
    with pytest.raises(DesignError, match="needs an LQG design, got 'ff_pid'"):
        lqg_closed_loop(gains, A, B, G, C)


@pytest.mark.parametrize("kind", ["lqg", "ff_lqg"])
def test_command_std_predicts_the_simulated_loop(kind: str) -> None:
    # GPS noise and a first-order Gauss-Markov leash disturbance on the toy loop: the
    # Lyapunov prediction of sigma(u_c) and of its change per period against a long
    # simulation of the controller class (no limits)
    from ctrl_toys import gm_record, simulate_linear

    from lar_controller.design.closed_loop import lqg_command_std
    from lar_controller.design.gauss_markov import GaussMarkov

    nan = float("nan")
    tau, sig = (1.0, 1.0, 0.5), (0.3, 0.3, 1.0)
    shaping = [GaussMarkov(1, s**2, t, nan, nan) for s, t in zip(sig, tau, strict=True)]
    A, B, G, C = MODEL
    gains = design_gains(kind, A=A, B=B, G=G, C=C, rate_hz=10.0, platform_position=SETPOINT,
                         leash_force=LEASH_EQ, platform_mass=PLATFORM_MASS,
                         winch_positions=WINCHES, shaping=shaping, Q_y=1e3 * np.eye(3),
                         sigma_gps=0.01)
    pred = lqg_command_std(gains, A, B, G, C, sigma_gps=0.005, sigma_u=0.0, shaping=shaping)
    c = make_controller(kind)
    c.configure(FREE, {"gains": gains})
    w = gm_record(np.random.default_rng(3), 200_000, 0.01, tau=tau, sigma=sig)
    out = simulate_linear(c, MODEL, w, dt_plant=0.01, sigma_gps=0.005,
                          rng=np.random.default_rng(4))
    cmd = out["cmd"][100:]
    np.testing.assert_allclose(cmd.std(axis=0), pred["command_mps"], rtol=0.1)
    np.testing.assert_allclose(np.diff(cmd, axis=0).std(axis=0) * 10.0, pred["change_mps2"],
                               rtol=0.1)
    # and without the disturbance the prediction is the noise part alone, smaller
    quiet = lqg_command_std(gains, A, B, G, C, sigma_gps=0.005, sigma_u=0.0)
    assert np.all(quiet["command_mps"] < pred["command_mps"])
