"""Zero-order-hold discretisation of a model and of its process noise (eq. 6.15).

The discrete designs of chapter 6 run at the control rate (10 Hz): ``A_D = e^{A T_s}``,
``B_D = ∫₀^{T_s} e^{A t} dt B`` by one matrix exponential, and the process-noise
covariance by Van Loan's method made safe for the stiff tether model.
"""

from __future__ import annotations

import control
import numpy as np
import scipy.linalg

from lar_controller.design.checks import check_rate, check_shape
from lar_controller.errors import DesignError

__all__ = ["c2d_zoh", "noise_covariance_zoh", "zoh_matrices"]


def c2d_zoh(sys: object, rate_hz: float) -> object:
    """Zero-order-hold discretisation at ``rate_hz`` (eq. 6.15).

    ``A_D = e^{A T_s}``, ``B_D = ∫₀^{T_s} e^{A t} dt B`` (computed with one matrix
    exponential of ``[[A, B], [0, 0]] T_s``, valid for singular ``A``).

    Parameters
    ----------
    sys : control.StateSpace or tuple
        A continuous python-control system, or ``(A, B)`` / ``(A, B, C, D)`` arrays.
    rate_hz : float
        Sampling rate ``1/T_s`` [Hz].

    Returns
    -------
    control.StateSpace or tuple
        Of the same kind as ``sys``: a discrete ``StateSpace`` with ``dt = T_s``, or
        the tuple with ``A, B`` replaced by ``A_D, B_D``.
    """
    Ts = 1.0 / check_rate(rate_hz)
    if isinstance(sys, control.StateSpace):
        if sys.isdtime(strict=True):
            msg = "c2d_zoh: the system is already discrete"
            raise DesignError(msg)
        Ad, Bd = zoh_matrices(np.asarray(sys.A), np.asarray(sys.B), Ts)
        return control.ss(Ad, Bd, sys.C, sys.D, Ts)
    if not isinstance(sys, tuple | list) or len(sys) not in (2, 4):
        msg = f"c2d_zoh: sys must be a StateSpace or (A, B[, C, D]), got {type(sys).__name__}"
        raise DesignError(msg)
    A = check_shape("A", sys[0], square=True)
    B = check_shape("B", sys[1], A.shape[0])
    Ad, Bd = zoh_matrices(A, B, Ts)
    return (Ad, Bd, *sys[2:])


def zoh_matrices(A: np.ndarray, B: np.ndarray, Ts: float) -> tuple[np.ndarray, np.ndarray]:
    """``(A_D, B_D)`` of ``(A, B)`` held over ``Ts`` [s] (eq. 6.15), arrays already checked."""
    n, m = B.shape
    E = scipy.linalg.expm(np.block([[A, B], [np.zeros((m, n + m))]]) * Ts)
    return E[:n, :n], E[:n, n:]


def noise_covariance_zoh(A: object, W: object, rate_hz: float) -> np.ndarray:
    """Covariance of the discrete process noise of ``ẋ = A x + n``, ``E[n nᵀ] = W δ``.

    ``Q_D = ∫₀^{T_s} e^{A t} W e^{Aᵀ t} dt`` by Van Loan's method, applied over a step
    ``h = T_s/2^k`` short enough that ``e^{−A h}`` stays small (``|Re λ|·h ≤ 5`` for every
    eigenvalue λ of ``A``; a stiff tether model has λ near −3000 1/s, and ``e^{300}``
    would overflow), then doubled ``k`` times with ``Q(2h) = Q(h) + e^{A h} Q(h) e^{Aᵀ h}``.
    """
    A = check_shape("A", A, square=True)
    W = check_shape("W", W, A.shape[0], A.shape[0], symmetric=True)
    n = A.shape[0]
    Ts = 1.0 / check_rate(rate_hz)
    stiff = max(0.0, -float(np.min(np.linalg.eigvals(A).real))) * Ts / 5.0
    k = int(np.ceil(np.log2(stiff))) if stiff > 1.0 else 0
    h = Ts / 2**k
    E = scipy.linalg.expm(np.block([[-A, W], [np.zeros((n, n)), A.T]]) * h)
    Ad = E[n:, n:].T
    Qd = Ad @ E[:n, n:]
    for _ in range(k):
        Qd = Qd + Ad @ Qd @ Ad.T
        Ad = Ad @ Ad
    return 0.5 * (Qd + Qd.T)

