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


@pytest.mark.parametrize("kind", ["lqg", "ff_lqg"])
def test_gain_designer_reuses_its_stages_without_changing_a_bit(kind) -> None:
    """The GPS-noise detuning designs several filters on one GainDesigner, from several
    threads: each gain set must be the one a fresh design_gains call gives, bit for bit."""
    from concurrent.futures import ThreadPoolExecutor

    from lar_controller.design.pipeline import GainDesigner
    from lar_controller.gains import _ARRAYS

    A, B, G, C = toy_tether_model()
    common = dict(A=A, B=B, G=G, C=C, rate_hz=10.0, platform_position=SETPOINT,
                  leash_force=[0.0, 0.0, 2000.0], platform_mass=PLATFORM_MASS,
                  winch_positions=WINCHES, Q_y=1e4 * np.eye(3), payout_noise=1e-6)
    sigmas = [0.005, 0.02, 0.01, 0.04]
    designer = GainDesigner(kind, **common)
    with ThreadPoolExecutor(2) as pool:
        reused = list(pool.map(lambda s: designer.design(sigma_gps=s), sigmas))
    for s, g in zip(sigmas, reused, strict=True):
        fresh = design_gains(kind, **common, sigma_gps=s)
        for name in _ARRAYS:
            np.testing.assert_array_equal(getattr(g, name), getattr(fresh, name), err_msg=name)
        assert g.sigma_gps == s and g.notes == fresh.notes
    assert not np.array_equal(reused[0].M, reused[1].M)  # the noise does reach the filter
