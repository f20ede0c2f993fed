"""Gauss–Markov shaping filter: closed forms, fit on seeded synthetic records."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg

from lar_controller.design.discretize import noise_covariance_zoh
from lar_controller.design.gauss_markov import (
    TABLE_6_3,
    GaussMarkov,
    autocorrelation,
    fit_disturbance,
    fit_gauss_markov,
    shaping_filter,
)
from lar_controller.errors import DesignError


def _simulate(model: GaussMarkov, dt: float, n: int, rng: np.random.Generator) -> np.ndarray:
    """Exact discrete-time sample path of a GM process (ZOH-free: white noise integrated)."""
    F, H, C = model.state_space()
    Ad = scipy.linalg.expm(F * dt)
    Qd = noise_covariance_zoh(F, H @ H.T * model.Q, 1.0 / dt)
    Lq = np.linalg.cholesky(Qd)
    P = scipy.linalg.solve_continuous_lyapunov(F, -H @ H.T * model.Q)
    x = np.linalg.cholesky(P) @ rng.standard_normal(F.shape[0])
    e = rng.standard_normal((n, F.shape[0])) @ Lq.T
    out = np.empty(n)
    for k in range(n):
        x = Ad @ x + e[k]
        out[k] = (C @ x)[0]
    return out


@pytest.mark.parametrize("model", [GaussMarkov(order=1, sigma2=1.15, tau=3.0),
                                   GaussMarkov(order=2, sigma2=3.26, zeta=0.1, omega_n=1.1),
                                   GaussMarkov(order=2, sigma2=0.5, zeta=0.4, omega_n=3.0)])
def test_variance_and_autocorrelation_closed_forms(model) -> None:
    F, H, C = model.state_space()
    P = scipy.linalg.solve_continuous_lyapunov(F, -H @ H.T * model.Q)
    assert (C @ P @ C.T)[0, 0] == pytest.approx(model.sigma2, rel=1e-10)  # eq. 6.20 → σ²
    lags = np.linspace(0.0, 20.0, 41)
    ref = [(C @ scipy.linalg.expm(F * t) @ P @ C.T)[0, 0] for t in lags]
    np.testing.assert_allclose(model.autocorrelation(lags), ref, atol=1e-10 * model.sigma2)


def test_table_6_3_intensities() -> None:
    wx, wy, wz = TABLE_6_3
    q_z = wz.Q
    assert q_z == pytest.approx(0.888, abs=1e-3)  # Q = 2σ²/τ as printed
    assert wy.Q == 1.0
    a, b, c = wy.abc
    assert b == pytest.approx(a * wy.omega_n)
    assert c / a == pytest.approx(0.0227 / 0.0255)  # the ratio of Table 6.3's a and c
    assert wx.tau == 120.0


@pytest.mark.parametrize(("model", "rel"), [
    (GaussMarkov(order=1, sigma2=1.5, tau=2.0), 0.1),
    (GaussMarkov(order=2, sigma2=2.0, zeta=0.15, omega_n=1.5), 0.1),
])
def test_fit_recovers_parameters(model, rel) -> None:
    rng = np.random.default_rng(20050527)
    dt = 0.1
    x = _simulate(model, dt, 100_000, rng)
    fit = fit_gauss_markov(x, dt, order=model.order, max_lag=15.0)
    assert fit.order == model.order
    assert fit.sigma2 == pytest.approx(model.sigma2, rel=rel)
    if model.order == 1:
        assert fit.tau == pytest.approx(model.tau, rel=rel)
    else:
        assert fit.zeta == pytest.approx(model.zeta, rel=2 * rel)
        assert fit.omega_n == pytest.approx(model.omega_n, rel=rel)


def test_fit_errors() -> None:
    with pytest.raises(DesignError, match=r"need >= 16 finite samples, got 3"):
        fit_gauss_markov(np.ones(3), 0.1)
    with pytest.raises(DesignError, match="order must be 1 or 2, got 3"):
        fit_gauss_markov(np.arange(100.0), 0.1, order=3)
    with pytest.raises(DesignError, match="dt must be > 0 s, got 0"):
        fit_gauss_markov(np.arange(100.0), 0)
    with pytest.raises(DesignError, match="constant"):
        fit_gauss_markov(np.ones(100), 0.1)
    with pytest.raises(DesignError, match="tau must be > 0 s, got -1"):
        GaussMarkov(order=1, sigma2=1.0, tau=-1.0)


def test_sample_autocorrelation_white_noise() -> None:
    x = np.random.default_rng(1).standard_normal(50_000)
    acf = autocorrelation(x, 10)
    assert acf[0] == pytest.approx(1.0, rel=0.02)
    assert np.max(np.abs(acf[1:])) < 0.02


def test_shaping_filter_structure() -> None:
    F, H, Cw, Qn = shaping_filter(TABLE_6_3)
    assert F.shape == (4, 4) and H.shape == (4, 3) and Cw.shape == (3, 4)
    # eq. 6.22 with the stable sign: −1/τ on the first-order states
    assert F[0, 0] == pytest.approx(-1 / 120.0) and F[3, 3] == pytest.approx(-1 / 15.0)
    np.testing.assert_array_equal(Cw, [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 0, 1]])
    np.testing.assert_allclose(np.diag(Qn), [m.Q for m in TABLE_6_3])
    assert np.all(np.linalg.eigvals(F).real < 0.0)


def test_fit_disturbance_per_column() -> None:
    rng = np.random.default_rng(3)
    x = _simulate(GaussMarkov(order=1, sigma2=1.0, tau=1.0), 0.1, 20_000, rng)
    y = _simulate(GaussMarkov(order=2, sigma2=1.0, zeta=0.2, omega_n=2.0), 0.1, 20_000, rng)
    models = fit_disturbance(np.column_stack([x, y, x[::-1]]), 0.1, max_lag=10.0)
    assert [m.order for m in models] == [1, 2, 1]
    assert models[1].omega_n == pytest.approx(2.0, rel=0.1)
    with pytest.raises(DesignError, match=r"record must have shape \(k, 3\) to match orders "
                                          r"\(1, 2, 1\), got \(100,\)"):
        fit_disturbance(np.zeros(100), 0.1)
