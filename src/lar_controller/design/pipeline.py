"""Design of the model-based controllers of chapter 6 from a linear model given as data.

The pipeline (``lar design`` calls :func:`design_gains`):

1. :func:`augment_winch` — cascade a second-order winch velocity loop and an integrator
   with each control input (eqs. 6.3–6.8): ``x̃ = [x; ü₁ u̇₁ u₁ …]``, input ``u̇_c``;
2. :func:`c2d_zoh` — zero-order-hold discretisation at the control rate (eq. 6.15);
3. :func:`lqr_output` — LQR with output weighting ``J = Σ yᵀQ_y y + u̇_cᵀR u̇_c``
   (eq. 6.9, like MATLAB's ``lqry``), via python-control ``lqr``/``dlqr``;
4. :func:`kalman_design` — discrete Kalman filter of the augmented model with the
   Gauss–Markov shaping filter of the leash disturbance (eqs. 6.16–6.23), measurement
   ``z = [platform position; payouts]``, via python-control ``lqe``/``dlqe``;
5. :func:`friedland_feedforward` — the feedforward gain of eq. 6.33 (continuous) or its
   discrete-time counterpart, for LQR/LQG and, with a lighter fictitious LQR, for the
   PID (section 6.4.2).

Everything is keyword-only past the matrices, inputs go through :func:`_check_shape`
(``np.array(x, ndmin=2, dtype=float)`` at the door), and no Riccati equation is solved
by hand. Nothing here imports the plant.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from typing import NamedTuple

import control
import numpy as np
import scipy.linalg

from lar_controller.design.gauss_markov import TABLE_6_3, GaussMarkov, shaping_filter
from lar_controller.errors import DesignError
from lar_controller.gains import GainSet

__all__ = [
    "DEFAULT_WEIGHTS",
    "AugmentedModel",
    "KalmanDesign",
    "augment_winch",
    "c2d_zoh",
    "design_gains",
    "friedland_feedforward",
    "kalman_design",
    "lqr_output",
    "measurement_matrix",
    "measurement_noise",
    "noise_covariance_zoh",
    "winch_model",
]

DEFAULT_WEIGHTS: dict[str, float] = {"lqr": 1e6, "lqg": 1e6, "ff_lqg": 1e3, "ff_pid": 1e2}
"""Default output weight ``Q_y = q·I`` per design (sections 6.3.2, 6.4.1, 6.4.2); R = I."""


class AugmentedModel(NamedTuple):
    """Winch-augmented linear model of eq. 6.8 (``x̃' = A x̃ + B u̇_c + G w``, ``y = C x̃``)."""

    A: np.ndarray
    B: np.ndarray
    G: np.ndarray
    C: np.ndarray


class KalmanDesign(NamedTuple):
    """Stationary Kalman filter of the (shaping-augmented) model.

    ``A, B, C`` are the estimator model (discrete if ``rate_hz`` was given), ``L`` the
    predictor gain (``x̂⁻' = A x̂ + B u + L(z − C x̂⁻)``), ``M`` the innovation gain of the
    current estimator (``x̂ = x̂⁻ + M(z − C x̂⁻)``, discrete only), ``P`` the prior
    error covariance and ``E`` the estimator eigenvalues.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    L: np.ndarray
    M: np.ndarray
    P: np.ndarray
    E: np.ndarray


def _check_shape(
    name: str,
    x: object,
    rows: int | None = None,
    cols: int | None = None,
    *,
    square: bool = False,
    symmetric: bool = False,
) -> np.ndarray:
    """Convert ``x`` to a finite 2-D float array and check its shape.

    Raises
    ------
    DesignError
        Naming the matrix, the expected and the actual shape.
    """
    try:
        M = np.array(x, ndmin=2, dtype=float)
    except (TypeError, ValueError) as exc:
        msg = f"{name} must be a numeric matrix ({exc})"
        raise DesignError(msg) from None
    if M.ndim != 2:
        msg = f"{name} must be 2-D, got shape {M.shape}"
        raise DesignError(msg)
    want = (rows if rows is not None else M.shape[0], cols if cols is not None else M.shape[1])
    if M.shape != want:
        msg = f"{name} must have shape {want}, got {M.shape}"
        raise DesignError(msg)
    if square and M.shape[0] != M.shape[1]:
        msg = f"{name} must be square, got shape {M.shape}"
        raise DesignError(msg)
    if not np.all(np.isfinite(M)):
        msg = f"{name} contains NaN or inf"
        raise DesignError(msg)
    if symmetric and not np.allclose(M, M.T, rtol=1e-10, atol=1e-12 * max(1.0, np.abs(M).max())):
        msg = f"{name} must be symmetric"
        raise DesignError(msg)
    return M


def _check_rate(rate_hz: float) -> float:
    if not (isinstance(rate_hz, int | float) and np.isfinite(rate_hz) and rate_hz > 0.0):
        msg = f"rate_hz must be a finite number > 0 Hz, got {rate_hz!r}"
        raise DesignError(msg)
    return float(rate_hz)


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
    A = _check_shape("A", A, square=True)
    n_x = A.shape[0]
    B = _check_shape("B", B, n_x)
    G = _check_shape("G", G, n_x)
    C = _check_shape("C", C, None, n_x)
    m = B.shape[1]
    Aw, Bw, Cw = winch_model(m, zeta=zeta, omega_n=omega_n)
    At = np.block([[A, B @ Cw], [np.zeros((3 * m, n_x)), Aw]])
    Bt = np.vstack([np.zeros((n_x, m)), Bw])
    Gt = np.vstack([G, np.zeros((3 * m, G.shape[1]))])
    Ct = np.hstack([C, np.zeros((C.shape[0], 3 * m))])
    return AugmentedModel(At, Bt, Gt, Ct)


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
    Ts = 1.0 / _check_rate(rate_hz)
    if isinstance(sys, control.StateSpace):
        if sys.isdtime(strict=True):
            msg = "c2d_zoh: the system is already discrete"
            raise DesignError(msg)
        Ad, Bd = _zoh(np.asarray(sys.A), np.asarray(sys.B), Ts)
        return control.ss(Ad, Bd, sys.C, sys.D, Ts)
    if not isinstance(sys, tuple | list) or len(sys) not in (2, 4):
        msg = f"c2d_zoh: sys must be a StateSpace or (A, B[, C, D]), got {type(sys).__name__}"
        raise DesignError(msg)
    A = _check_shape("A", sys[0], square=True)
    B = _check_shape("B", sys[1], A.shape[0])
    Ad, Bd = _zoh(A, B, Ts)
    return (Ad, Bd, *sys[2:])


def _zoh(A: np.ndarray, B: np.ndarray, Ts: float) -> tuple[np.ndarray, np.ndarray]:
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
    A = _check_shape("A", A, square=True)
    W = _check_shape("W", W, A.shape[0], A.shape[0], symmetric=True)
    n = A.shape[0]
    Ts = 1.0 / _check_rate(rate_hz)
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
    A = _check_shape("A", A, square=True)
    n = A.shape[0]
    B = _check_shape("B", B, n)
    C = _check_shape("C", C, None, n)
    Q_y = _check_shape("Q_y", Q_y, C.shape[0], C.shape[0], symmetric=True)
    R = _check_shape("R", R, B.shape[1], B.shape[1], symmetric=True)
    if np.min(np.linalg.eigvalsh(R)) <= 0.0:
        msg = "R must be positive definite"
        raise DesignError(msg)
    Q = C.T @ Q_y @ C
    if Q_x is not None:
        Q = Q + _check_shape("Q_x", Q_x, n, n, symmetric=True)
    Q = 0.5 * (Q + Q.T)  # exactly symmetric (python-control checks it)
    Nx = None if N is None else C.T @ _check_shape("N", N, C.shape[0], B.shape[1])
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


def measurement_matrix(C: object, n_winches: int, *, n_extra: int = 0) -> np.ndarray:
    """Measurement matrix of ``z = [platform position; payouts]`` on ``[x̃; extra]``.

    Parameters
    ----------
    C : array_like, shape (3, n_x)
        Platform-position output of the *tether* model (before augmentation).
    n_winches : int
        Number of winches (3 states each appended by :func:`augment_winch`).
    n_extra : int, keyword-only
        States appended after the winch states (shaping filter), not measured.

    Returns
    -------
    numpy.ndarray, shape (3 + n_winches, n_x + 3 n_winches + n_extra)
        ``[[C, 0, 0], [0, C_w, 0]]`` (section 6.3.3, LQG implementation).
    """
    C = _check_shape("C", C)
    _, _, Cw = winch_model(n_winches)
    top = np.hstack([C, np.zeros((C.shape[0], 3 * n_winches + n_extra))])
    bottom = np.hstack([np.zeros((n_winches, C.shape[1])), Cw, np.zeros((n_winches, n_extra))])
    return np.vstack([top, bottom])


def measurement_noise(n_winches: int, *, sigma_gps: float = 0.005,
                      sigma_u: float = 0.001) -> np.ndarray:
    """Measurement noise covariance ``R_k`` of eq. 6.16 [m²].

    ``diag(σ_GPS², σ_GPS², σ_GPS², σ_u², …)``; σ_GPS = 5 mm, σ_u = 1 mm (section 6.3.5).
    """
    if not (sigma_gps > 0.0 and sigma_u > 0.0):
        msg = f"noise standard deviations must be > 0 m, got {sigma_gps}, {sigma_u}"
        raise DesignError(msg)
    return np.diag([sigma_gps**2] * 3 + [sigma_u**2] * n_winches)


def kalman_design(
    A: object,
    B: object,
    G: object,
    C: object,
    *,
    R_v: object,
    shaping: Sequence[GaussMarkov] | None = TABLE_6_3,
    Q_n: object | None = None,
    state_noise: object | None = None,
    rate_hz: float | None = None,
) -> KalmanDesign:
    """Stationary Kalman filter, optionally with a Gauss–Markov shaping filter.

    With ``shaping`` the disturbance ``w`` entering through ``G`` is modelled as the
    output of the shaping filter driven by white noise of intensity ``Q_n = diag(Q_i)``
    (eqs. 6.21–6.23)::

        [x̃; s]' = [[A, G C_s], [0, F*]] [x̃; s] + [B; 0] u + [0; H*] n
        z       = [C, 0] [x̃; s] + v

    Without it, ``w`` itself is taken as white with intensity ``Q_n`` (eq. 6.13).

    Parameters
    ----------
    A, B, G : array_like
        Continuous augmented model (eq. 6.8), shapes (n, n), (n, m), (n, p).
    C : array_like, shape (n_z, n)
        Measurement matrix (:func:`measurement_matrix`).
    R_v : array_like, shape (n_z, n_z), keyword-only
        Measurement noise covariance (eq. 6.16) [m²].
    shaping : sequence of GaussMarkov or None, keyword-only
        One model per column of ``G`` (default Table 6.3).
    Q_n : array_like, optional, keyword-only
        Noise intensity; default ``diag(Q_i)`` of the shaping models, or ``I``.
    state_noise : array_like, shape (n, n), optional, keyword-only
        Extra white-noise intensity added directly on the states of ``A`` (not in the
        thesis). :func:`design_gains` puts a small one on the payout states so that the
        winch integrators are corrected by the encoders instead of being trusted open
        loop (without it their estimator poles sit at ``z = 1`` and any drive mismatch,
        e.g. a rate limit, accumulates in the estimate).
    rate_hz : float, optional, keyword-only
        Design a discrete filter at this rate (ZOH model, Van Loan noise covariance,
        ``R_v`` per sample); continuous (``lqe``) if omitted.

    Returns
    -------
    KalmanDesign

    Notes
    -----
    Eqs. 6.10–6.23. python-control ``dlqe``/``lqe`` solve the Riccati equations.
    """
    A = _check_shape("A", A, square=True)
    n = A.shape[0]
    B = _check_shape("B", B, n)
    G = _check_shape("G", G, n)
    C = _check_shape("C", C, None, n)
    R_v = _check_shape("R_v", R_v, C.shape[0], C.shape[0], symmetric=True)
    if shaping:
        if len(shaping) != G.shape[1]:
            msg = (f"shaping: need one model per disturbance column ({G.shape[1]}), "
                   f"got {len(shaping)}")
            raise DesignError(msg)
        F, H, Cs, Qs = shaping_filter(shaping)
        k = F.shape[0]
        A = np.block([[A, G @ Cs], [np.zeros((k, n)), F]])
        B = np.vstack([B, np.zeros((k, B.shape[1]))])
        G = np.vstack([np.zeros((n, H.shape[1])), H])
        C = np.hstack([C, np.zeros((C.shape[0], k))])
        Qn = Qs if Q_n is None else _check_shape("Q_n", Q_n, G.shape[1], G.shape[1])
    else:
        Qn = np.eye(G.shape[1]) if Q_n is None else _check_shape("Q_n", Q_n, G.shape[1], G.shape[1])
    W = G @ Qn @ G.T
    if state_noise is not None:
        Wx = _check_shape("state_noise", state_noise, n, n, symmetric=True)
        W[:n, :n] += Wx
    try:
        if rate_hz is None:
            L, P, E = control.lqe(A, np.eye(A.shape[0]), C, W, R_v)
            return KalmanDesign(A, B, C, np.asarray(L), np.zeros((0, 0)), np.asarray(P),
                                np.asarray(E))
        Ad, Bd = _zoh(A, B, 1.0 / _check_rate(rate_hz))
        Qd = noise_covariance_zoh(A, W, rate_hz)
        L, P, E = control.dlqe(Ad, np.eye(A.shape[0]), C, Qd, R_v)
    except (ValueError, np.linalg.LinAlgError, control.ControlArgument) as exc:
        msg = f"Kalman design failed: {exc}"
        raise DesignError(msg) from None
    P = np.asarray(P)
    M = np.linalg.solve(C @ P @ C.T + R_v, C @ P).T
    return KalmanDesign(Ad, Bd, C, np.asarray(L), M, P, np.asarray(E))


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
    A = _check_shape("A", A, square=True)
    n = A.shape[0]
    B = _check_shape("B", B, n)
    G = _check_shape("G", G, n)
    C = _check_shape("C", C, B.shape[1], n)
    K = _check_shape("K", K, B.shape[1], n)
    Acl = A - B @ K - (np.eye(n) if discrete else 0.0)
    try:
        XB = np.linalg.solve(Acl, B)
        XG = np.linalg.solve(Acl, G)
        return np.linalg.solve(C @ XB, C @ XG)
    except np.linalg.LinAlgError:
        msg = "friedland_feedforward: C (A - BK)^-1 B is singular (is K stabilising?)"
        raise DesignError(msg) from None


def design_gains(
    kind: str,
    *,
    A: object,
    B: object,
    G: object,
    C: object,
    rate_hz: float,
    platform_position: object,
    leash_force: object,
    platform_mass: float,
    winch_positions: object | None = None,
    scenario: str = "",
    geometry_hash: str = "",
    Q_y: object | None = None,
    R: object | None = None,
    shaping: Sequence[GaussMarkov] | None = TABLE_6_3,
    sigma_gps: float = 0.005,
    sigma_u: float = 0.001,
    zeta: float = 0.44,
    omega_n: float = 200.0,
    payout_noise: float = 1e-4,
    accel_weight: float = 0.0,
    disturbance_feedback: bool = True,
) -> GainSet:
    """Design a controller of chapter 6 from the tether-only linear model.

    Parameters
    ----------
    kind : {"lqr", "lqg", "ff_lqg", "ff_pid"}
        ``lqr``: state feedback only; ``lqg``: + Kalman filter; ``ff_lqg``: + Friedland
        feedforward; ``ff_pid``: feedforward gain from a fictitious, lightly weighted
        LQR (section 6.4.2) for use with the field PID, plus the payout-level gain
        ``Kff_payout`` (eq. 6.33 with ``K = 0`` on the tether-only model, see
        :mod:`lar_controller.laws.feedforward`).
    A, B, G, C : array_like, keyword-only
        Tether-only model of eq. 6.1 (inputs: payouts [m]; disturbance: leash force per
        platform mass [m/s²]; output: platform position [m]).
    rate_hz : float, keyword-only
        Control rate [Hz]; the design is discrete (eq. 6.15).
    platform_position, leash_force : array_like, shape (3,), keyword-only
        Operating point: equilibrium platform position [m] and leash force [N].
    platform_mass : float, keyword-only
        Platform mass m_p [kg] (17.9).
    winch_positions, scenario, geometry_hash : keyword-only
        Provenance stored in the gain set.
    Q_y, R : array_like, optional, keyword-only
        Weights of eq. 6.9; default ``DEFAULT_WEIGHTS[kind]·I`` and ``I``.
    shaping : sequence of GaussMarkov or None, keyword-only
        Disturbance shaping filter (default Table 6.3).
    sigma_gps, sigma_u : float, keyword-only
        Measurement noise [m] (eq. 6.16).
    zeta, omega_n : float, keyword-only
        Winch model (eq. 6.3).
    payout_noise : float, keyword-only
        Intensity of the fictitious process noise on each payout state [m²/s] of the
        Kalman model (see ``state_noise`` of :func:`kalman_design`); 0 disables it.
    accel_weight : float, keyword-only
        Weight on each winch acceleration state ``ü_i`` [s⁴/m²] added to the LQR cost
        (not in the thesis; 0 by default). Aggressive designs at 100 Hz and above react
        to GPS noise with accelerations beyond the 5 m/s² drive limit, and the
        rate-limited loop can then lose stability; a small weight keeps the LQR itself
        within the limit.
    disturbance_feedback : bool, keyword-only
        ``lqg`` only (ignored otherwise, and without a shaping filter): solve the LQR on
        the shaping-augmented model ``[x̃; s]`` of eq. 6.21, so that ``K = [K_x K_s]``
        also acts on the estimated disturbance states ``ŝ`` (default True). ``K_x`` is
        the LQR of eq. 6.9 unchanged (the shaping states are not controllable); ``K_s``
        is the optimal response to the disturbance the Kalman filter estimates, a
        feedforward of ``ŵ`` like eq. 6.33 built from the estimate instead of the load
        cells. Not spelled out in the thesis (Matlab's ``lqgreg`` with a plant-only
        ``K``); without it our 10 Hz LQG is a proportional regulator of finite static
        stiffness against the quasi-static w_z of Table 6.3 (τ = 15 s) and does worse
        than the field PID (docs/chapter6.md). False gives the plant-only ``K``.

    Returns
    -------
    GainSet
    """
    if kind not in DEFAULT_WEIGHTS:
        msg = f"design kind must be one of {sorted(DEFAULT_WEIGHTS)}, got {kind!r}"
        raise DesignError(msg)
    model = augment_winch(A, B, G, C, zeta=zeta, omega_n=omega_n)
    n_aug, m = model.B.shape
    q = model.C.shape[0]
    Q_y = DEFAULT_WEIGHTS[kind] * np.eye(q) if Q_y is None else _check_shape("Q_y", Q_y, q, q)
    R = np.eye(m) if R is None else _check_shape("R", R, m, m)
    Ts = 1.0 / _check_rate(rate_hz)
    BG = np.hstack([model.B, model.G])
    Ad, BGd = _zoh(model.A, BG, Ts)
    Bd, Gd = BGd[:, :m], BGd[:, m:]
    Qx = np.zeros((n_aug, n_aug))
    ia = n_aug - 3 * m + 3 * np.arange(m)  # the ü_i winch states
    Qx[ia, ia] = accel_weight
    K, _, E = lqr_output(Ad, Bd, model.C, Q_y, R, Q_x=Qx, discrete=True)
    if np.max(np.abs(E)) >= 1.0:
        msg = f"LQR closed loop is not stable (max |eig| = {np.max(np.abs(E)):.6f})"
        raise DesignError(msg)
    Kff = np.zeros((0, 0))
    Kff_payout = np.zeros((0, 0))
    if kind in ("ff_lqg", "ff_pid"):
        Kff = friedland_feedforward(Ad, Bd, Gd, model.C, K, discrete=True)
    if kind == "ff_pid":
        n_x = model.A.shape[0] - 3 * m
        Kff_payout = friedland_feedforward(A, B, G, C, np.zeros((m, n_x)))
    est: KalmanDesign | None = None
    if kind in ("lqg", "ff_lqg"):
        Cz = measurement_matrix(C, m)
        Wu = np.zeros((n_aug, n_aug))
        iu = n_aug - 3 * m + 2 + 3 * np.arange(m)  # the u_i winch states
        Wu[iu, iu] = payout_noise
        est = kalman_design(model.A, model.B, model.G, Cz,
                            R_v=measurement_noise(m, sigma_gps=sigma_gps, sigma_u=sigma_u),
                            shaping=shaping, state_noise=Wu, rate_hz=rate_hz)
        if kind == "lqg" and disturbance_feedback and est.A.shape[0] > n_aug:
            K = _disturbance_feedback_gain(est, model.C, Q_y, R, Qx, K)
    shaping_notes = [{k: (None if isinstance(v, float) and np.isnan(v) else v)
                      for k, v in vars(s).items()} for s in shaping] if shaping else None
    notes = {"shaping": shaping_notes,
             "lqr_max_abs_eig": float(np.max(np.abs(E))), "payout_noise": payout_noise,
             "accel_weight": accel_weight,
             "disturbance_feedback": bool(K.shape[1] > n_aug)}
    r_op = np.asarray(platform_position, dtype=float).reshape(3)
    f_op = np.asarray(leash_force, dtype=float).reshape(3)
    W = np.zeros((0, 0)) if winch_positions is None else np.asarray(winch_positions, float)
    return GainSet(
        controller=kind, rate_hz=float(rate_hz),
        K=np.zeros((0, 0)) if kind == "ff_pid" else K, Kff=Kff, Kff_payout=Kff_payout,
        Ad=est.A if est else np.zeros((0, 0)), Bd=est.B if est else np.zeros((0, 0)),
        Cz=est.C if est else np.zeros((0, 0)), M=est.M if est else np.zeros((0, 0)),
        P=est.P if est else np.zeros((0, 0)),
        platform_position=r_op, leash_force=f_op, platform_mass=float(platform_mass),
        winch_positions=W, Q_y=Q_y, R=R, scenario=scenario, geometry_hash=geometry_hash,
        sigma_gps=sigma_gps, sigma_u=sigma_u, winch_zeta=zeta, winch_omega_n=omega_n,
        n_aug=n_aug, notes=json.dumps(notes),
    )


def _disturbance_feedback_gain(est: KalmanDesign, C: np.ndarray, Q_y: np.ndarray,
                               R: np.ndarray, Q_x: np.ndarray, K_x: np.ndarray) -> np.ndarray:
    """LQR gain ``[K_x K_s]`` on the shaping-augmented discrete model of the estimator.

    The cost is the one of eq. 6.9 (``Q_x`` on the winch states); the shaping states are
    unweighted and uncontrollable but stable, so python-control's ``dlqr`` has a
    stabilising solution whose plant block is the plant-only ``K_x`` (checked).
    Units: ``K_x`` maps x̃ (m, m/s, …) to u̇_c [m/s]; ``K_s`` is in s for the first-order
    shaping states (w* in m/s², eq. 6.17) and in the states' units of eq. 6.19 otherwise.
    """
    n = K_x.shape[1]
    k = est.A.shape[0] - n
    Ce = np.hstack([C, np.zeros((C.shape[0], k))])
    Qe = np.zeros((n + k, n + k))
    Qe[:n, :n] = Q_x
    Ke, _, _ = lqr_output(est.A, est.B, Ce, Q_y, R, Q_x=Qe, discrete=True)
    drift = float(np.max(np.abs(Ke[:, :n] - K_x)) / max(float(np.max(np.abs(K_x))), 1e-300))
    if drift > 1e-6:
        msg = (f"disturbance feedback: the augmented LQR changed the plant gain by "
               f"{drift:.1e} (relative); the model is ill-conditioned")
        raise DesignError(msg)
    return np.hstack([K_x, Ke[:, n:]])
