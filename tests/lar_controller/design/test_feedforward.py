"""Friedland feedforward (eq. 6.33): a constant disturbance is cancelled (continuous, discrete)."""

from __future__ import annotations

import numpy as np
from ctrl_toys import toy_tether_model

from lar_controller.design.augment import augment_winch
from lar_controller.design.discretize import c2d_zoh
from lar_controller.design.feedforward import friedland_feedforward
from lar_controller.design.lqr import lqr_output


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


