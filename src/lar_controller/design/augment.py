"""The winch-augmented linear model of chapter 6 (eqs. 6.3–6.8).

The tether model's inputs are payouts u [m]; the real input is the commanded payout
rate u̇_c [m/s] through each winch's second-order velocity loop (eq. 6.4). This module
cascades that loop and an integrator with each input: ``x̃ = [x; ü₁ u̇₁ u₁ …]``.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from lar_controller.design.checks import check_shape
from lar_controller.errors import DesignError

__all__ = ["AugmentedModel", "augment_winch", "winch_model"]


class AugmentedModel(NamedTuple):
    """Winch-augmented linear model of eq. 6.8 (``x̃' = A x̃ + B u̇_c + G w``, ``y = C x̃``)."""

    A: np.ndarray
    B: np.ndarray
    G: np.ndarray
    C: np.ndarray


def winch_model(
    n: int, *, zeta: float = 0.44, omega_n: float = 200.0
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """State space of ``n`` winches, eqs. 6.5–6.6.

    Each winch is ``u(s)/u̇_c(s) = ω_n²/(s³ + 2ζω_n s² + ω_n² s)`` (eq. 6.4) with states
    ``[ü, u̇, u]``.

    Parameters
    ----------
    n : int
        Number of winches.
    zeta : float, keyword-only
        Damping ratio of the velocity loop [-] (0.44, section 6.2.1).
    omega_n : float, keyword-only
        Natural frequency of the velocity loop [rad/s] (200, section 6.2.1).

    Returns
    -------
    Aw, Bw, Cw : numpy.ndarray
        Shapes (3n, 3n), (3n, n), (n, 3n); ``Cw`` picks the payouts ``u_i`` [m].
    """
    if n < 1 or not zeta > 0.0 or not omega_n > 0.0:
        msg = f"winch_model: need n >= 1, zeta > 0, omega_n > 0, got {n}, {zeta}, {omega_n}"
        raise DesignError(msg)
    a = np.array([[-2.0 * zeta * omega_n, -omega_n**2, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    eye = np.eye(n)
    return (np.kron(eye, a), np.kron(eye, np.array([[omega_n**2], [0.0], [0.0]])),
            np.kron(eye, np.array([[0.0, 0.0, 1.0]])))


def augment_winch(
    A: object, B: object, G: object, C: object, *, zeta: float = 0.44, omega_n: float = 200.0
) -> AugmentedModel:
    """Cascade winch dynamics with a tether model whose inputs are payouts (eqs. 6.7–6.8).

    Parameters
    ----------
    A : array_like, shape (n_x, n_x)
        Tether-model state matrix (168 × 168 for 3×10 tethers, eq. 6.1).
    B : array_like, shape (n_x, m)
        Input matrix for the payouts ``u`` [m].
    G : array_like, shape (n_x, p)
        Disturbance input matrix (eq. 6.2: ``1/m_p`` on the platform velocity rows).
    C : array_like, shape (q, n_x)
        Output matrix (platform position).
    zeta, omega_n : float, keyword-only
        Winch model of eq. 6.3 [-], [rad/s].

    Returns
    -------
    AugmentedModel
        ``Ã = [[A, B*], [0, A_w]]``, ``B̃ = [0; B_w]``, ``G̃ = [G; 0]``, ``C̃ = [C, 0]``
        with ``B*`` the columns of ``B`` placed on the ``u_i`` states (3rd, 6th, 9th);
        ``n_x + 3m`` states (177 for 168 + 9).

    Notes
    -----
    Eqs. 6.3–6.8.
    """
    A = check_shape("A", A, square=True)
    n_x = A.shape[0]
    B = check_shape("B", B, n_x)
    G = check_shape("G", G, n_x)
    C = check_shape("C", C, None, n_x)
    m = B.shape[1]
    Aw, Bw, Cw = winch_model(m, zeta=zeta, omega_n=omega_n)
    At = np.block([[A, B @ Cw], [np.zeros((3 * m, n_x)), Aw]])
    Bt = np.vstack([np.zeros((n_x, m)), Bw])
    Gt = np.vstack([G, np.zeros((3 * m, G.shape[1]))])
    Ct = np.hstack([C, np.zeros((C.shape[0], 3 * m))])
    return AugmentedModel(At, Bt, Gt, Ct)

