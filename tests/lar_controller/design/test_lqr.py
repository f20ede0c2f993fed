"""LQR with output weighting (eq. 6.9): closed forms (scalar S = √(QR)), lqry, errors."""

from __future__ import annotations

import control
import numpy as np
import pytest
from ctrl_toys import toy_tether_model

from lar_controller.design.lqr import lqr_output
from lar_controller.errors import DesignError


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


