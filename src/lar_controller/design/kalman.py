"""Stationary Kalman filter of the augmented model with the Gauss–Markov shaping filter.

Measurement ``z = [platform position; payouts]`` (section 6.3.3), noise ``R_k`` of
eq. 6.16, and the leash disturbance modelled as the output of the shaping filter of
Table 6.3 (eqs. 6.17–6.23); python-control ``lqe``/``dlqe`` solve the Riccati equations.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import control
import numpy as np

from lar_controller.design.augment import winch_model
from lar_controller.design.checks import check_rate, check_shape
from lar_controller.design.discretize import noise_covariance_zoh, zoh_matrices
from lar_controller.design.gauss_markov import TABLE_6_3, GaussMarkov, shaping_filter
from lar_controller.errors import DesignError

__all__ = ["KalmanDesign", "KalmanModel", "kalman_design", "kalman_model", "kalman_solve",
           "measurement_matrix", "measurement_noise"]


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
    C = check_shape("C", C)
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
    model = kalman_model(A, B, G, C, shaping=shaping, Q_n=Q_n, state_noise=state_noise,
                         rate_hz=rate_hz)
    return kalman_solve(model, R_v)


class KalmanModel(NamedTuple):
    """The part of a Kalman design that does not depend on the measurement noise.

    ``A, B, C`` the (shaping-augmented) continuous estimator model, ``W`` its process
    noise intensity; with a rate, ``Ad, Bd`` its ZOH model and ``Qd`` the discrete
    process-noise covariance (Van Loan), else empty. Built once by :func:`kalman_model`
    and solved for several ``R_v`` by :func:`kalman_solve` (the GPS-noise detuning of
    ``lar_sim_node.design.gain_design`` designs four filters on one model).
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    W: np.ndarray
    Ad: np.ndarray
    Bd: np.ndarray
    Qd: np.ndarray
    rate_hz: float | None


def kalman_model(
    A: object,
    B: object,
    G: object,
    C: object,
    *,
    shaping: Sequence[GaussMarkov] | None = TABLE_6_3,
    Q_n: object | None = None,
    state_noise: object | None = None,
    rate_hz: float | None = None,
) -> KalmanModel:
    """Estimator model of :func:`kalman_design` (eqs. 6.21–6.23) without its solution.

    Same parameters as :func:`kalman_design` less ``R_v``; the ZOH matrices and the
    discrete noise covariance (eq. 6.15) are computed here, once.
    """
    A = check_shape("A", A, square=True)
    n = A.shape[0]
    B = check_shape("B", B, n)
    G = check_shape("G", G, n)
    C = check_shape("C", C, None, n)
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
        Qn = Qs if Q_n is None else check_shape("Q_n", Q_n, G.shape[1], G.shape[1])
    else:
        Qn = np.eye(G.shape[1]) if Q_n is None else check_shape("Q_n", Q_n, G.shape[1], G.shape[1])
    W = G @ Qn @ G.T
    if state_noise is not None:
        Wx = check_shape("state_noise", state_noise, n, n, symmetric=True)
        W[:n, :n] += Wx
    if rate_hz is None:
        empty = np.zeros((0, 0))
        return KalmanModel(A, B, C, W, empty, empty, empty, None)
    try:
        Ad, Bd = zoh_matrices(A, B, 1.0 / check_rate(rate_hz))
        Qd = noise_covariance_zoh(A, W, rate_hz)
    except (ValueError, np.linalg.LinAlgError) as exc:
        msg = f"Kalman design failed: {exc}"
        raise DesignError(msg) from None
    return KalmanModel(A, B, C, W, Ad, Bd, Qd, float(rate_hz))


def kalman_solve(model: KalmanModel, R_v: object) -> KalmanDesign:
    """Stationary Kalman filter of ``model`` for the measurement noise ``R_v`` [m²].

    python-control ``dlqe`` (discrete model) or ``lqe`` solves the Riccati equation;
    ``M`` is the innovation gain of the current estimator (discrete only).
    """
    A, C = model.A, model.C
    R_v = check_shape("R_v", R_v, C.shape[0], C.shape[0], symmetric=True)
    try:
        if model.rate_hz is None:
            L, P, E = control.lqe(A, np.eye(A.shape[0]), C, model.W, R_v)
            return KalmanDesign(A, model.B, C, np.asarray(L), np.zeros((0, 0)),
                                np.asarray(P), np.asarray(E))
        L, P, E = control.dlqe(model.Ad, np.eye(A.shape[0]), C, model.Qd, R_v)
    except (ValueError, np.linalg.LinAlgError, control.ControlArgument) as exc:
        msg = f"Kalman design failed: {exc}"
        raise DesignError(msg) from None
    P = np.asarray(P)
    M = np.linalg.solve(C @ P @ C.T + R_v, C @ P).T
    return KalmanDesign(model.Ad, model.Bd, C, np.asarray(L), M, P, np.asarray(E))
