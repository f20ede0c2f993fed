"""Winch augmentation (eqs. 6.3–6.8): shapes, the winch block's transfer function, errors."""

from __future__ import annotations

import control
import numpy as np
import pytest
from ctrl_toys import toy_tether_model

from lar_controller.design.augment import augment_winch, winch_model
from lar_controller.errors import DesignError

ZETA, WN = 0.44, 200.0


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


