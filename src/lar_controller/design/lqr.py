"""Linear quadratic regulator with output weighting (eq. 6.9), python-control's ``lqr``/``dlqr``.

MATLAB's ``lqry`` form used by the thesis: the output weight ``Q_y`` on ``y = C x`` is
turned into the state weight ``Cᵀ Q_y C``; no Riccati equation is solved by hand.
"""

from __future__ import annotations

import control
import numpy as np

from lar_controller.design.checks import check_shape
from lar_controller.errors import DesignError

__all__ = ["lqr_output"]


def lqr_output(
    A: object,
    B: object,
    C: object,
    Q_y: object,
    R: object,
    *,
    N: object | None = None,
    Q_x: object | None = None,
    discrete: bool = False,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Linear quadratic regulator with output weighting (eq. 6.9, ``lqry``-style).

    .. math:: J = \\int (y^T Q_y y + u^T R u) \\, dt, \\qquad y = C x, \\quad u = -K x

    solved as the state-weighted problem with ``Q = Cᵀ Q_y C`` (and cross term
    ``Cᵀ N``) by python-control's ``lqr`` (continuous) or ``dlqr`` (``discrete=True``,
    the sum over samples).

    Parameters
    ----------
    A, B, C : array_like
        System matrices, shapes (n, n), (n, m), (q, n).
    Q_y : array_like, shape (q, q)
        Output weight [1/m²], symmetric positive semidefinite.
    R : array_like, shape (m, m)
        Input weight [s²/m²], symmetric positive definite.
    N : array_like, shape (q, m), optional, keyword-only
        Output–input cross weight.
    Q_x : array_like, shape (n, n), optional, keyword-only
        Extra state weight added to ``Cᵀ Q_y C`` (e.g. on the winch accelerations).
    discrete : bool, keyword-only
        ``A, B`` are a discrete-time model.

    Returns
    -------
    K : numpy.ndarray, shape (m, n)
        State feedback gain.
    S : numpy.ndarray, shape (n, n)
        Solution of the Riccati equation.
    E : numpy.ndarray, shape (n,)
        Closed-loop eigenvalues (of ``A − B K``).

    Notes
    -----
    Eq. 6.9; the closed loop is stable if ``(A, B)`` is stabilisable and
    ``(Q_y^{1/2} C, A)`` detectable (section 6.3.1).
    """
    A = check_shape("A", A, square=True)
    n = A.shape[0]
    B = check_shape("B", B, n)
    C = check_shape("C", C, None, n)
    Q_y = check_shape("Q_y", Q_y, C.shape[0], C.shape[0], symmetric=True)
    R = check_shape("R", R, B.shape[1], B.shape[1], symmetric=True)
    if np.min(np.linalg.eigvalsh(R)) <= 0.0:
        msg = "R must be positive definite"
        raise DesignError(msg)
    Q = C.T @ Q_y @ C
    if Q_x is not None:
        Q = Q + check_shape("Q_x", Q_x, n, n, symmetric=True)
    Q = 0.5 * (Q + Q.T)  # exactly symmetric (python-control checks it)
    Nx = None if N is None else C.T @ check_shape("N", N, C.shape[0], B.shape[1])
    solve = control.dlqr if discrete else control.lqr
    try:
        if Nx is None:
            K, S, E = solve(A, B, Q, R)
        else:
            K, S, E = solve(A, B, Q, R, Nx)
    except (ValueError, np.linalg.LinAlgError, control.ControlArgument) as exc:
        msg = f"LQR design failed: {exc}"
        raise DesignError(msg) from None
    return np.asarray(K), np.asarray(S), np.asarray(E)

