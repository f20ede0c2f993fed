"""ZOH discretisation (eq. 6.15) against scipy, and the Van Loan noise covariance."""

from __future__ import annotations

import control
import numpy as np
import pytest
import scipy.integrate
import scipy.linalg
import scipy.signal
from ctrl_toys import toy_tether_model

from lar_controller.design.augment import augment_winch
from lar_controller.design.discretize import c2d_zoh, noise_covariance_zoh
from lar_controller.errors import DesignError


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


