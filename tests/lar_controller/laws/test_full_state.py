"""Full-state LQR / FF+LQR (sections 6.3.2, 6.4.1) on the toy three-tether model."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg
from ctrl_toys import LEASH_EQ, PLATFORM_MASS, SETPOINT, WINCHES, toy_tether_model

from lar_controller.design.augment import augment_winch
from lar_controller.design.pipeline import design_gains
from lar_controller.errors import ControllerConfigError
from lar_controller.gains import GainSet
from lar_controller.laws.full_state import FullStateLqr

MODEL = toy_tether_model(k=500.0, c=10.0)
RATE = 10.0


def _gains(kind: str) -> GainSet:
    A, B, G, C = MODEL
    return design_gains(kind, A=A, B=B, G=G, C=C, rate_hz=RATE, platform_position=SETPOINT,
                        leash_force=LEASH_EQ, platform_mass=PLATFORM_MASS,
                        winch_positions=WINCHES, scenario="toy", shaping=None)


def _discrete_model() -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    A, B, G, C = MODEL
    m = augment_winch(A, B, G, C)
    n, k = m.B.shape
    BG = np.hstack([m.B, m.G])
    E = scipy.linalg.expm(np.block([[m.A, BG], [np.zeros((BG.shape[1], n + BG.shape[1]))]])
                          / RATE)
    return E[:n, :n], E[:n, n:n + k], E[:n, n + k:], m.C


def test_unlimited_command_is_minus_K_x() -> None:
    g = _gains("lqr")
    law = FullStateLqr(g)
    x = np.random.default_rng(1).standard_normal(law.n_states)
    np.testing.assert_allclose(law.update(x, np.array([5.0, -3.0, 40.0]), 0.1), -g.K @ x,
                               rtol=1e-12)


def test_limits_act_and_reset_restarts_from_rest() -> None:
    law = FullStateLqr(_gains("lqr"), max_speed=0.23, max_accel=5.0)
    x = 1e3 * np.ones(law.n_states)  # a huge error: the raw command is far beyond 0.23 m/s
    u1 = law.update(x, np.zeros(3), 0.01)
    assert np.max(np.abs(u1)) == pytest.approx(5.0 * 0.01)  # rate limit from rest
    for _ in range(20):
        u = law.update(x, np.zeros(3), 0.1)
    assert np.max(np.abs(u)) == pytest.approx(0.23)  # speed clip
    np.testing.assert_array_equal(law.last_command, u)
    law.reset()
    np.testing.assert_allclose(law.update(x, np.zeros(3), 0.01), u1)


def test_feedforward_cancels_a_constant_leash_force() -> None:
    """Eq. 6.33: with u = -K x - K_ff w/m_p the platform comes back to zero offset."""
    Ad, Bd, Gd, C = _discrete_model()
    w = np.array([30.0, -20.0, 150.0])  # constant leash-force deviation [N]
    offsets = {}
    for ff in (False, True):
        law = FullStateLqr(_gains("ff_lqg"), feedforward=ff)
        x = np.zeros(Ad.shape[0])
        for _ in range(600):
            x = Ad @ x + Bd @ law.update(x, w, 0.1) + Gd @ (w / PLATFORM_MASS)
        offsets[ff] = float(np.linalg.norm(C @ x))
    assert offsets[False] > 1e-4  # the LQR alone is a finite stiffness
    assert offsets[True] < 1e-6 * offsets[False] + 1e-12


def test_errors_name_the_missing_gain() -> None:
    with pytest.raises(ControllerConfigError, match=r"ff_lqr: needs a gain set with a "
                                                    r"feedforward gain \(ff_lqg\)"):
        FullStateLqr(_gains("lqr"), feedforward=True)
    with pytest.raises(ControllerConfigError, match=r"lqr: needs a gain set with a feedback "
                                                    r"gain K"):
        FullStateLqr(_gains("ff_pid"))
    law = FullStateLqr(_gains("lqr"))
    with pytest.raises(ControllerConfigError, match=rf"lqr: state must have shape "
                                                    rf"\({law.n_states},\), got \(2,\)"):
        law.update(np.zeros(2), np.zeros(3), 0.1)
