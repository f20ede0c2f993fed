"""design_gains on the toy tether model: every kind, and its errors."""

from __future__ import annotations

import numpy as np
import pytest
from ctrl_toys import PLATFORM_MASS, SETPOINT, WINCHES, toy_tether_model

from lar_controller.design.pipeline import design_gains
from lar_controller.errors import ControllerConfigError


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
    with pytest.raises(ControllerConfigError,
                       match=r"design kind must be one of lqr, lqg, ff_lqg, ff_pid, got 'mpc'"):
        design_gains("mpc", A=A, B=B, G=G, C=C, rate_hz=10.0, platform_position=SETPOINT,
                     leash_force=np.zeros(3), platform_mass=PLATFORM_MASS)
