"""Kalman filter (eqs. 6.10–6.23): scalar closed form, discrete consistency, filtering, errors."""

from __future__ import annotations

import numpy as np
import pytest
from ctrl_toys import toy_tether_model

from lar_controller.design.augment import augment_winch
from lar_controller.design.discretize import noise_covariance_zoh
from lar_controller.design.kalman import kalman_design, measurement_matrix, measurement_noise
from lar_controller.errors import DesignError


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


