"""Friedland's feedforward gain of a measured disturbance (eq. 6.33).

Used for FF+LQG (section 6.4.1) and, with a lighter fictitious LQR or ``K = 0`` on the
tether-only model, for FF+PID (section 6.4.2); the law that applies it is
:mod:`lar_controller.laws.feedforward`.
"""

from __future__ import annotations

import numpy as np

from lar_controller.design.checks import check_shape
from lar_controller.errors import DesignError

__all__ = ["friedland_feedforward"]


def friedland_feedforward(
    A: object, B: object, G: object, C: object, K: object, *, discrete: bool = False
) -> np.ndarray:
    """Feedforward gain of the measured disturbance, eq. 6.33 (after Friedland).

    With ``u = −K_ff w − K x`` the steady output for a constant ``w`` is zero:

    .. math:: K_{ff} = [C (A - BK)^{-1} B]^{-1} C (A - BK)^{-1} G

    For a discrete model (``discrete=True``: ``A, B, G`` are ``A_D, B_D, G_D``) the
    steady state is ``x = A_D x + B_D u + G_D w`` and ``A − BK`` becomes
    ``A_D − B_D K − I``.

    Parameters
    ----------
    A, B, G, C : array_like
        Augmented model, shapes (n, n), (n, m), (n, p), (m, n) — as many outputs as
        inputs so that ``C (A − BK)⁻¹ B`` is square.
    K : array_like, shape (m, n)
        Feedback gain (stabilising).
    discrete : bool, keyword-only
        See above.

    Returns
    -------
    numpy.ndarray, shape (m, p)
        ``K_ff`` [s] for ``w`` in m/s² and ``u̇`` in m/s.

    Notes
    -----
    Eqs. 6.24–6.34.
    """
    A = check_shape("A", A, square=True)
    n = A.shape[0]
    B = check_shape("B", B, n)
    G = check_shape("G", G, n)
    C = check_shape("C", C, B.shape[1], n)
    K = check_shape("K", K, B.shape[1], n)
    Acl = A - B @ K - (np.eye(n) if discrete else 0.0)
    try:
        XB = np.linalg.solve(Acl, B)
        XG = np.linalg.solve(Acl, G)
        return np.linalg.solve(C @ XB, C @ XG)
    except np.linalg.LinAlgError:
        msg = "friedland_feedforward: C (A - BK)^-1 B is singular (is K stabilising?)"
        raise DesignError(msg) from None

