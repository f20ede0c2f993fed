"""Design functions against closed forms and SciPy, on toy models (no plant needed)."""

from __future__ import annotations

import control
import numpy as np
import pytest
import scipy.integrate
import scipy.linalg
import scipy.signal
from ctrl_toys import PLATFORM_MASS, SETPOINT, WINCHES, toy_tether_model

from lar_controller.design.pipeline import (
    augment_winch,
    c2d_zoh,
    design_gains,
    friedland_feedforward,
    kalman_design,
    lqr_output,
    measurement_matrix,
    measurement_noise,
    noise_covariance_zoh,
    winch_model,
)
from lar_controller.errors import DesignError

ZETA, WN = 0.44, 200.0


# --- LQR ----------------------------------------------------------------------------------
@pytest.mark.parametrize(("a", "q", "r"), [(0.0, 4.0, 1.0), (0.0, 1e6, 2.0), (-1.0, 3.0, 0.5),
                                           (0.7, 2.0, 1.0)])
def test_scalar_lqr_closed_form(a, q, r) -> None:
    # 2 a S - S²/r + q = 0  ->  S = r (a + sqrt(a² + q/r)), K = S/r; a = 0: S = sqrt(q r)
    K, S, E = lqr_output([[a]], [[1.0]], [[1.0]], [[q]], [[r]])
    S_ref = r * (a + np.sqrt(a**2 + q / r))
    np.testing.assert_allclose(S, [[S_ref]], rtol=1e-10)
    np.testing.assert_allclose(K, [[S_ref / r]], rtol=1e-10)
    np.testing.assert_allclose(E, [a - S_ref / r], rtol=1e-10)
    if a == 0.0:
        np.testing.assert_allclose(S, [[np.sqrt(q * r)]], rtol=1e-10)


def test_output_weighting_equals_state_weighting() -> None:
    A, B, _, C = toy_tether_model()
    Qy, R = np.diag([1e3, 1e3, 1e4]), np.eye(3)
    K, S, _ = lqr_output(A, B, C, Qy, R)
    K2, _, _ = control.lqr(A, B, C.T @ Qy @ C, R)
    np.testing.assert_allclose(K, K2, rtol=1e-8)
    # the Riccati residual vanishes
    res = A.T @ S + S @ A - S @ B @ np.linalg.solve(R, B.T) @ S + C.T @ Qy @ C
    assert np.max(np.abs(res)) < 1e-6 * np.max(np.abs(S))


def test_discrete_scalar_lqr() -> None:
    a, b, q, r = 1.0, 0.1, 2.0, 1.0  # an integrator sampled at 10 Hz
    K, S, E = lqr_output([[a]], [[b]], [[1.0]], [[q]], [[r]], discrete=True)
    s = S[0, 0]
    assert s == pytest.approx(a * a * s - (a * s * b) ** 2 / (r + b * s * b) + q, rel=1e-10)
    assert abs(E[0]) < 1.0
    np.testing.assert_allclose(E, [a - b * K[0, 0]])


def test_lqr_input_errors() -> None:
    with pytest.raises(DesignError, match=r"B must have shape \(2, 1\), got \(3, 1\)"):
        lqr_output(np.eye(2), np.ones((3, 1)), np.eye(2), np.eye(2), np.eye(1))
    with pytest.raises(DesignError, match="R must be positive definite"):
        lqr_output(np.eye(2), np.ones((2, 1)), np.eye(2), np.eye(2), [[0.0]])
    with pytest.raises(DesignError, match="Q_y must be symmetric"):
        lqr_output(np.eye(2), np.ones((2, 1)), np.eye(2), [[1.0, 1.0], [0.0, 1.0]], [[1.0]])
    with pytest.raises(DesignError, match="LQR design failed"):  # unstable, uncontrollable
        lqr_output(np.eye(2), [[1.0], [0.0]], np.eye(2), np.eye(2), [[1.0]])
    with pytest.raises(DesignError, match="A contains NaN or inf"):
        lqr_output([[np.nan]], [[1.0]], [[1.0]], [[1.0]], [[1.0]])


# --- winch augmentation --------------------------------------------------------------------
def test_augment_reference_shapes() -> None:
    rng = np.random.default_rng(0)
    A = rng.standard_normal((168, 168))
    B, G, C = rng.standard_normal((168, 3)), np.zeros((168, 3)), np.zeros((3, 168))
    At, Bt, Gt, Ct = augment_winch(A, B, G, C)
    assert (At.shape, Bt.shape, Gt.shape, Ct.shape) == ((177, 177), (177, 3), (177, 3), (3, 177))
    np.testing.assert_array_equal(At[:168, :168], A)
    # B* = B on the u_i states (3rd, 6th, 9th winch states), nothing on ü, u̇
    np.testing.assert_array_equal(At[:168, 168 + np.array([2, 5, 8])], B)
    assert not np.any(At[:168, 168 + np.array([0, 1, 3, 4, 6, 7])])
    assert not np.any(At[168:, :168])
    np.testing.assert_array_equal(Bt[168 + np.array([0, 3, 6])], WN**2 * np.eye(3))
    assert np.count_nonzero(Bt) == 3


def test_winch_block_transfer_function() -> None:
    # eq. 6.4: u(s)/u̇_c(s) = ω²/(s³ + 2ζω s² + ω² s)
    Aw, Bw, Cw = winch_model(3, zeta=ZETA, omega_n=WN)
    A, B, G, C = toy_tether_model()
    At, Bt, _, _ = augment_winch(A, B, G, C, zeta=ZETA, omega_n=WN)
    Cu = np.hstack([np.zeros((3, 6)), Cw])  # payout states of the augmented model
    for w in [0.1, 1.0, 30.0, 200.0, 2000.0]:
        s = 1j * w
        ref = WN**2 / (s**3 + 2 * ZETA * WN * s**2 + WN**2 * s)
        H = Cu @ np.linalg.solve(s * np.eye(15) - At, Bt)
        np.testing.assert_allclose(H, ref * np.eye(3), rtol=1e-9, atol=1e-12 * abs(ref))
        Hw = Cw @ np.linalg.solve(s * np.eye(9) - Aw, Bw)
        np.testing.assert_allclose(Hw, ref * np.eye(3), rtol=1e-9, atol=1e-12 * abs(ref))
    # velocity loop of eq. 6.3: the u̇ state over the command
    sys = control.ss(Aw[:2, :2], Bw[:2, :1], [[0.0, 1.0]], 0)
    assert control.dcgain(sys) == pytest.approx(1.0)
    wn, zeta, _ = control.damp(sys, doprint=False)
    np.testing.assert_allclose(wn, [WN, WN])
    np.testing.assert_allclose(zeta, [ZETA, ZETA])


def test_augment_errors() -> None:
    with pytest.raises(DesignError, match=r"A must be square, got shape \(2, 3\)"):
        augment_winch(np.zeros((2, 3)), np.zeros((2, 1)), np.zeros((2, 1)), np.zeros((1, 2)))
    with pytest.raises(DesignError, match=r"C must have shape \(1, 2\), got \(1, 3\)"):
        augment_winch(np.eye(2), np.zeros((2, 1)), np.zeros((2, 1)), np.zeros((1, 3)))


# --- discretisation -----------------------------------------------------------------------
@pytest.mark.parametrize("rate_hz", [10.0, 100.0, 2000.0])
def test_c2d_matches_scipy(rate_hz) -> None:
    A, B, G, C = toy_tether_model()
    At, Bt, _, Ct = augment_winch(A, B, G, C)
    Ad, Bd = c2d_zoh((At, Bt), rate_hz)
    Ad2, Bd2, *_ = scipy.signal.cont2discrete((At, Bt, Ct, np.zeros((3, 3))), 1 / rate_hz, "zoh")
    np.testing.assert_allclose(Ad, Ad2, atol=1e-10)
    np.testing.assert_allclose(Bd, Bd2, atol=1e-12)
    np.testing.assert_allclose(Ad, scipy.linalg.expm(At / rate_hz), atol=1e-10)


def test_c2d_statespace() -> None:
    A, B, _, C = toy_tether_model()
    sysd = c2d_zoh(control.ss(A, B, C, 0), 10.0)
    assert isinstance(sysd, control.StateSpace)
    assert sysd.dt == pytest.approx(0.1)
    ref = control.c2d(control.ss(A, B, C, 0), 0.1, "zoh")
    np.testing.assert_allclose(sysd.A, ref.A, atol=1e-10)
    with pytest.raises(DesignError, match="already discrete"):
        c2d_zoh(sysd, 10.0)
    with pytest.raises(DesignError, match=r"rate_hz must be a finite number > 0 Hz, got -1"):
        c2d_zoh((A, B), -1)


def test_noise_covariance_van_loan() -> None:
    A, _, G, _ = toy_tether_model()
    W = G @ np.diag([1.0, 2.0, 3.0]) @ G.T
    Ts = 0.1
    ts = np.linspace(0.0, Ts, 201)
    vals = np.array([scipy.linalg.expm(A * t) @ W @ scipy.linalg.expm(A.T * t) for t in ts])
    ref = scipy.integrate.simpson(vals, x=ts, axis=0)
    np.testing.assert_allclose(noise_covariance_zoh(A, W, 10.0), ref, atol=1e-7)


# --- Kalman filter ------------------------------------------------------------------------
def test_scalar_kalman_closed_form() -> None:
    # ẋ = a x + n, z = x + v:  2 a P − P²/r + q = 0
    a, q, r = -0.5, 2.0, 0.1
    kd = kalman_design([[a]], [[1.0]], [[1.0]], [[1.0]], R_v=[[r]], shaping=None, Q_n=[[q]])
    P = r * (a + np.sqrt(a**2 + q / r))
    np.testing.assert_allclose(kd.P, [[P]], rtol=1e-10)
    np.testing.assert_allclose(kd.L, [[P / r]], rtol=1e-10)


def test_discrete_kalman_gains_consistent() -> None:
    A, B, G, C = toy_tether_model()
    At, Bt, Gt, _ = augment_winch(A, B, G, C)
    Cz = measurement_matrix(C, 3)
    Wu = np.zeros((15, 15))
    Wu[[8, 11, 14], [8, 11, 14]] = 1e-4  # fictitious noise on the payout states
    kd0 = kalman_design(At, Bt, Gt, Cz, R_v=measurement_noise(3), rate_hz=10.0)
    # without it the payout integrators are never corrected: estimator poles at z = 1
    assert np.sum(np.abs(np.abs(kd0.E) - 1.0) < 1e-6) == 3
    kd = kalman_design(At, Bt, Gt, Cz, R_v=measurement_noise(3), state_noise=Wu, rate_hz=10.0)
    n_e = 15 + 4  # w_x, w_z first order, w_y second order (Table 6.3)
    assert kd.A.shape == (n_e, n_e) and kd.M.shape == (n_e, 6)
    np.testing.assert_allclose(kd.L, kd.A @ kd.M, atol=1e-9)  # predictor gain = A_D M
    assert np.max(np.abs(kd.E)) < 1.0
    np.testing.assert_allclose(np.sort(np.abs(kd.E)),
                               np.sort(np.abs(np.linalg.eigvals(kd.A - kd.L @ kd.C))), atol=1e-9)


def test_kalman_filters_noisy_position() -> None:
    # simulate the toy plant driven by a Gauss–Markov disturbance, measured with noise
    rng = np.random.default_rng(42)
    A, B, G, C = toy_tether_model()
    At, Bt, Gt, _ = augment_winch(A, B, G, C)
    Cz = measurement_matrix(C, 3)
    Rv = measurement_noise(3)
    kd = kalman_design(At, Bt, Gt, Cz, R_v=Rv, rate_hz=10.0)
    Qd = noise_covariance_zoh(kd.A, _noise_w(kd), 10.0)
    Lq = np.linalg.cholesky(Qd + 1e-18 * np.eye(Qd.shape[0]))
    x, xh = np.zeros(kd.A.shape[0]), np.zeros(kd.A.shape[0])
    err_est, err_raw = [], []
    for _ in range(3000):
        x = kd.A @ x + Lq @ rng.standard_normal(x.size)
        z = kd.C @ x + np.sqrt(np.diag(Rv)) * rng.standard_normal(6)
        xh = xh + kd.M @ (z - kd.C @ xh)
        err_est.append((kd.C @ (xh - x))[:3])
        err_raw.append((z - kd.C @ x)[:3])
        xh = kd.A @ xh
    est, raw = np.std(err_est[500:], axis=0), np.std(err_raw[500:], axis=0)
    assert np.all(est < raw)  # better than the raw 5 mm GPS


def _noise_w(kd) -> np.ndarray:
    """Continuous noise intensity of the shaping states (Table 6.3) in the estimator model."""
    from lar_controller.design.gauss_markov import TABLE_6_3, shaping_filter

    _, H, _, Qn = shaping_filter(TABLE_6_3)
    n = kd.A.shape[0]
    Gn = np.vstack([np.zeros((n - H.shape[0], 3)), H])
    return Gn @ Qn @ Gn.T


def test_kalman_shaping_count_error() -> None:
    A, B, G, C = toy_tether_model()
    with pytest.raises(DesignError, match=r"need one model per disturbance column \(3\), got 1"):
        from lar_controller.design.gauss_markov import TABLE_6_3

        kalman_design(A, B, G, C, R_v=np.eye(3), shaping=TABLE_6_3[:1])


# --- Friedland feedforward ----------------------------------------------------------------
def test_friedland_cancels_constant_disturbance_continuous() -> None:
    A, B, G, C = toy_tether_model()
    At, Bt, Gt, Ct = augment_winch(A, B, G, C)
    K, _, _ = lqr_output(At, Bt, Ct, 1e3 * np.eye(3), np.eye(3))
    Kff = friedland_feedforward(At, Bt, Gt, Ct, K)
    Acl = At - Bt @ K
    w = np.array([0.3, -0.2, 1.0])
    y_ff = -Ct @ np.linalg.solve(Acl, (Gt - Bt @ Kff) @ w)
    y_fb = -Ct @ np.linalg.solve(Acl, Gt @ w)
    assert np.max(np.abs(y_ff)) < 1e-12
    assert np.max(np.abs(y_fb)) > 1e-4  # feedback alone leaves a static error


def test_friedland_discrete_step_response() -> None:
    A, B, G, C = toy_tether_model()
    At, Bt, Gt, Ct = augment_winch(A, B, G, C)
    Ad, BGd = c2d_zoh((At, np.hstack([Bt, Gt])), 10.0)
    Bd, Gd = BGd[:, :3], BGd[:, 3:]
    K, _, _ = lqr_output(Ad, Bd, Ct, 1e3 * np.eye(3), np.eye(3), discrete=True)
    Kff = friedland_feedforward(Ad, Bd, Gd, Ct, K, discrete=True)
    w = np.array([0.0, 0.0, 1.0])
    for kff, small in ((Kff, True), (np.zeros_like(Kff), False)):
        x = np.zeros(15)
        for _ in range(600):
            x = Ad @ x + Bd @ (-K @ x - kff @ w) + Gd @ w
        assert bool(np.max(np.abs(Ct @ x)) < 1e-9) is small


# --- full design --------------------------------------------------------------------------
@pytest.mark.parametrize("kind", ["lqr", "lqg", "ff_lqg", "ff_pid"])
def test_design_gains_toy(kind) -> None:
    A, B, G, C = toy_tether_model()
    gs = design_gains(kind, A=A, B=B, G=G, C=C, rate_hz=10.0, platform_position=SETPOINT,
                      leash_force=[0.0, 0.0, 2000.0], platform_mass=PLATFORM_MASS,
                      winch_positions=WINCHES, scenario="toy", geometry_hash="abc")
    assert gs.controller == kind and gs.rate_hz == 10.0 and gs.n_aug == 15
    assert gs.has_feedforward == kind.startswith("ff")
    assert gs.has_estimator == (kind in ("lqg", "ff_lqg"))
    if kind == "lqg":  # disturbance feedback: K = [K_x K_s] on the estimator's [x~; s]
        assert gs.K.shape == (3, gs.Ad.shape[0]) and gs.Ad.shape[0] > 15
    elif kind != "ff_pid":
        assert gs.K.shape == (3, 15)
    if gs.has_estimator:
        # closed loop plant + current estimator + LQR is stable (separation principle)
        n_e = gs.Ad.shape[0]
        Kx = np.hstack([gs.K, np.zeros((3, n_e - gs.K.shape[1]))])
        Acl = np.block([[gs.Ad, -gs.Bd @ Kx @ gs.M @ gs.Cz],
                        [gs.M @ gs.Cz @ gs.Ad, gs.Ad - gs.Bd @ Kx @ gs.M @ gs.Cz
                         - gs.M @ gs.Cz @ gs.Ad]])
        assert np.max(np.abs(np.linalg.eigvals(Acl))) < 1.0


def test_design_gains_errors() -> None:
    A, B, G, C = toy_tether_model()
    with pytest.raises(DesignError, match=r"design kind must be one of .*'lqg'.*got 'mpc'"):
        design_gains("mpc", A=A, B=B, G=G, C=C, rate_hz=10.0, platform_position=SETPOINT,
                     leash_force=np.zeros(3), platform_mass=PLATFORM_MASS)
