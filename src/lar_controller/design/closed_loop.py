"""Closed-loop matrices of the discrete controllers on a linear model: stability and modes.

Chapter 6 judges every controller by the eigenvalues of its closed loop (section 6.3.1;
eq. 6.36 for non-local gains) and chapter 5 by the vertical bounce mode that a too-high
PID gain destabilises (Figure 5.4, Table 5.4). These functions build the sampled-data
closed loop — the continuous plant with the eq. 6.3 winches under zero-order hold at the
control rate, and the controller exactly as :mod:`lar_controller.laws.lqg` /
:mod:`lar_controller.laws.pid` run it, without the drive limits — and turn its eigenvalues
into frequencies and damping ratios, or (:func:`lqg_command_std`) predict the command
statistics that measurement noise and a Gauss–Markov disturbance cause.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
import scipy.linalg

from lar_controller.design.augment import augment_winch
from lar_controller.design.checks import check_shape
from lar_controller.design.discretize import noise_covariance_zoh, zoh_matrices
from lar_controller.design.gauss_markov import GaussMarkov, shaping_filter
from lar_controller.errors import DesignError
from lar_controller.gains import GainSet

__all__ = [
    "LoopPlant",
    "discrete_modes",
    "loop_plant",
    "lqg_closed_loop",
    "lqg_command_std",
    "pid_closed_loop",
]


def lqg_closed_loop(gains: GainSet, A: object, B: object, G: object, C: object) -> np.ndarray:
    """Discrete closed loop of the LQG of ``gains`` on the model ``A, B, G, C``.

    The plant may differ from the one the gains were designed on (eq. 6.36: local
    plant, non-local gains). State ``[x̃; x̂⁻]``::

        x̂_k     = x̂⁻_k + M (C_z,p x̃_k − C_z x̂⁻_k)
        u̇_k     = −[K 0] x̂_k          (K on x̃, or on x̃ and the shaping states)
        x̃_{k+1} = A_D,p x̃_k + B_D,p u̇_k,     x̂⁻_{k+1} = A_D x̂_k + B_D u̇_k

    Parameters
    ----------
    gains : GainSet
        An ``lqg`` or ``ff_lqg`` design (feedforward does not change the loop).
    A, B, G, C : array_like
        Tether-only model of the plant (eq. 6.1), augmented here with the gains' winch
        model and discretised at ``gains.rate_hz``.

    Returns
    -------
    numpy.ndarray, shape (n_aug + n_e, n_aug + n_e)
    """
    return _lqg_loop(gains, A, B, G, C)[0]


class LoopPlant(NamedTuple):
    """The plant side of the LQG loop, discretised once for several gain sets.

    ``A_p, B_p, G_p``: the winch-augmented tether model (eq. 6.8) under ZOH at the
    control rate (eq. 6.15); with a shaping filter, its discrete model ``F_D`` and the
    factor ``L_n`` of its noise covariance (``Q_D = L_n L_nᵀ``) and ``C_s``. Built by
    :func:`loop_plant`; the GPS-noise detuning evaluates four gain sets on one.
    """

    A_p: np.ndarray
    B_p: np.ndarray
    G_p: np.ndarray
    rate_hz: float
    zeta: float
    omega_n: float
    F_d: np.ndarray | None = None
    L_n: np.ndarray | None = None
    C_s: np.ndarray | None = None


def loop_plant(A: object, B: object, G: object, C: object, *, rate_hz: float, zeta: float,
               omega_n: float, shaping: Sequence[GaussMarkov] | None = None,
               discrete: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None) -> LoopPlant:
    """:class:`LoopPlant` of the tether-only model ``A, B, G, C`` (eq. 6.1).

    ``discrete``: its ZOH matrices ``(A_D, B_D, G_D)`` at ``rate_hz`` with this winch
    model, when already computed (``lar_controller.design.pipeline.GainDesigner`` has
    them); ``A, B, G, C`` are then not used.
    """
    if discrete is None:
        model = augment_winch(A, B, G, C, zeta=zeta, omega_n=omega_n)
        m = model.B.shape[1]
        BG = np.hstack([model.B, model.G])
        Ap, BGp = zoh_matrices(model.A, BG, 1.0 / rate_hz)
        Bp, Gp = BGp[:, :m], BGp[:, m:]
    else:
        Ap, Bp, Gp = discrete
    if not shaping:
        return LoopPlant(Ap, Bp, Gp, float(rate_hz), float(zeta), float(omega_n))
    F, H, Cs, Qs = shaping_filter(shaping)
    Fd = scipy.linalg.expm(F / rate_hz)
    Qd = noise_covariance_zoh(F, H @ Qs @ H.T, rate_hz)
    ev, V = np.linalg.eigh(0.5 * (Qd + Qd.T))
    Ln = V * np.sqrt(np.clip(ev, 0.0, None))  # Qd = Ln Lnᵀ
    return LoopPlant(Ap, Bp, Gp, float(rate_hz), float(zeta), float(omega_n), Fd, Ln, Cs)


def _lqg_loop(gains: GainSet, A: object, B: object, G: object, C: object,
              shaping: Sequence[GaussMarkov] | None = None, ff_scale: float = 1.0,
              plant: LoopPlant | None = None,
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The LQG loop as ``s' = Φ s + Γ v + Γ_n n``, ``u̇ = Ψ s + D v``.

    ``s = [x̃; x̂⁻]``, or ``[x̃; x̂⁻; d]`` with ``shaping``: then the true disturbance
    ``w = C_s d`` is the output of that Gauss–Markov filter (discretised at the control
    rate, ``d' = F_D d + n``, returned ``Γ_n`` already scaled so that ``n`` has unit
    covariance) and drives the plant through ``G``; the feedforward ``−ff_scale·K_ff w``
    is added for a design that has one. ``v`` is the measurement noise added to ``z``.
    ``plant`` (from :func:`loop_plant` with the gains' rate and winch model, and
    ``shaping``) replaces ``A, B, G, C`` and ``shaping``.
    """
    if not gains.has_estimator or gains.K.size == 0:
        msg = f"lqg_closed_loop: needs an LQG design, got {gains.controller!r}"
        raise DesignError(msg)
    if plant is None:
        plant = loop_plant(A, B, G, C, rate_hz=gains.rate_hz, zeta=gains.winch_zeta,
                           omega_n=gains.winch_omega_n, shaping=shaping)
    elif (plant.rate_hz, plant.zeta, plant.omega_n) != (
            gains.rate_hz, gains.winch_zeta, gains.winch_omega_n):
        msg = (f"lqg_closed_loop: plant at {plant.rate_hz} Hz, zeta {plant.zeta}, omega_n "
               f"{plant.omega_n}; gains at {gains.rate_hz} Hz, {gains.winch_zeta}, "
               f"{gains.winch_omega_n}")
        raise DesignError(msg)
    Ap, Bp, Gp = plant.A_p, plant.B_p, plant.G_p
    n, m = Bp.shape
    if n != gains.n_aug or m != gains.K.shape[0]:
        msg = (f"lqg_closed_loop: plant has {n} augmented states and {m} winches, the gains "
               f"{gains.n_aug} and {gains.K.shape[0]}")
        raise DesignError(msg)
    n_e = gains.Ad.shape[0]
    Czp = gains.Cz[:, :n]
    Kx = np.hstack([gains.K, np.zeros((m, n_e - gains.K.shape[1]))])  # K on x̃ [and ŝ]
    # x̂ = T_p x̃ + T_e x̂⁻ + M v
    T_p = gains.M @ Czp
    T_e = np.eye(n_e) - gains.M @ gains.Cz
    U_p, U_e, U_v = -Kx @ T_p, -Kx @ T_e, -Kx @ gains.M
    top = np.hstack([Ap + Bp @ U_p, Bp @ U_e])
    bottom = np.hstack([gains.Ad @ T_p + gains.Bd @ U_p, gains.Ad @ T_e + gains.Bd @ U_e])
    Phi = np.vstack([top, bottom])
    Gamma = np.vstack([Bp @ U_v, gains.Ad @ gains.M + gains.Bd @ U_v])
    Psi = np.hstack([U_p, U_e])
    if plant.F_d is None or plant.L_n is None or plant.C_s is None:
        return Phi, Gamma, np.zeros((Phi.shape[0], 0)), Psi, U_v
    Fd, Ln, Cs = plant.F_d, plant.L_n, plant.C_s
    k = Fd.shape[0]
    U_w = (-ff_scale * gains.Kff @ Cs) if gains.has_feedforward else np.zeros((m, k))
    Phi = np.block([[Phi, np.vstack([Gp @ Cs + Bp @ U_w, gains.Bd @ U_w])],
                    [np.zeros((k, Phi.shape[1])), Fd]])
    Gamma = np.vstack([Gamma, np.zeros((k, Gamma.shape[1]))])
    Gamma_n = np.vstack([np.zeros((n + n_e, k)), Ln])
    return Phi, Gamma, Gamma_n, np.hstack([Psi, U_w]), U_v


def lqg_command_std(gains: GainSet, A: object, B: object, G: object, C: object, *,
                    sigma_gps: float, sigma_u: float,
                    shaping: Sequence[GaussMarkov] | None = None,
                    ff_scale: float = 1.0, window_s: float = 0.1,
                    plant: LoopPlant | None = None) -> dict[str, np.ndarray]:
    """Steady-state standard deviations of each winch command of the LQG loop.

    White, zero-mean noise of ``sigma_gps`` on each platform coordinate and ``sigma_u`` on
    each payout (eq. 6.16) enters through the measurement update; with ``shaping``, the
    leash disturbance is that Gauss–Markov process (e.g. Table 6.3) acting on the plant,
    plus its feedforward for an FF+LQG design. The covariance of the loop state is the
    solution of the discrete Lyapunov equation ``Σ = Φ Σ Φᵀ + Γ R_v Γᵀ + Γ_n Γ_nᵀ``
    (SciPy), the command's ``Ψ Σ Ψᵀ + D R_v Dᵀ``. Its change over ``N`` periods
    (``N = max(1, round(window_s·f))``),
    ``Ψ(Φᴺ − I)s_k + Σ_j ΨΦᴺ⁻¹⁻ʲ(Γ v_{k+j} + Γ_n n_{k+j}) − D v_k + D v_{k+N}``, divided by
    ``N/f`` is the sustained acceleration the rate limiter sees (over one period at
    10 Hz; averaged over 0.1 s at higher rates, where sample-to-sample jitter is clipped
    harmlessly). The drive limits are left out: this is what the linear loop asks for.
    ``plant`` (:func:`loop_plant`, same shaping) saves discretising the plant again when
    several gain sets are checked on one model (``A, B, G, C`` and ``shaping`` are then
    not used).

    Returns
    -------
    dict
        ``command_mps`` σ of ``u̇_c`` [m/s] and ``change_mps2`` σ of ``(u̇_c,k+N −
        u̇_c,k)·f/N`` [m/s²], each shape (m,), for the sources together.

    Raises
    ------
    DesignError
        The loop is not stable (no steady state).
    """
    Phi, Gamma, Gamma_n, Psi, D = _lqg_loop(gains, A, B, G, C, shaping, ff_scale, plant)
    rho = float(np.max(np.abs(np.linalg.eigvals(Phi))))
    if not rho < 1.0:
        msg = f"lqg_command_std: the closed loop is not stable (max |eig| = {rho:.6f})"
        raise DesignError(msg)
    m = gains.K.shape[0]
    Rv = np.diag([float(sigma_gps) ** 2] * 3 + [float(sigma_u) ** 2] * m)
    S = scipy.linalg.solve_discrete_lyapunov(Phi, Gamma @ Rv @ Gamma.T + Gamma_n @ Gamma_n.T)
    cov = Psi @ S @ Psi.T + D @ Rv @ D.T
    N = max(1, round(window_s * gains.rate_hz))
    powers = [Psi]  # Ψ Φ^i, i = 0 … N
    for _ in range(N):
        powers.append(powers[-1] @ Phi)
    P1 = powers[N] - Psi
    cov_d = P1 @ S @ P1.T + D @ Rv @ D.T
    for j in range(N):  # the noise of period k + j reaches u̇_c,k+N through Ψ Φ^(N-1-j)
        Ev = powers[N - 1 - j] @ Gamma - (D if j == 0 else 0.0)
        En = powers[N - 1 - j] @ Gamma_n
        cov_d = cov_d + Ev @ Rv @ Ev.T + En @ En.T
    scale = gains.rate_hz / N
    return {"command_mps": np.sqrt(np.clip(np.diag(cov), 0.0, None)),
            "change_mps2": scale * np.sqrt(np.clip(np.diag(cov_d), 0.0, None))}


def pid_closed_loop(
    A: object,
    B: object,
    G: object,
    C: object,
    *,
    winch_positions: object,
    platform_position: object,
    rate_hz: float,
    kp: float = 0.3,
    ki: float = 0.05,
    kd: float = 0.05,
    derivative_filter_tau: float = 0.2,
    zeta: float = 0.44,
    omega_n: float = 200.0,
) -> np.ndarray:
    """Discrete closed loop of the field PID (eqs. 3.23–3.24) linearised about ``r_eq``.

    About the operating point ``e_i ≈ −n_iᵀ Δr`` with ``n_i`` the unit vector winch →
    platform. State ``[x̃; I; d; e_prev]`` (integral term [m/s], filtered derivative
    [m/s], previous error [m]), the update of :class:`~lar_controller.laws.pid.PidController`::

        e_k = −N C x̃_k,   d_k = α d_{k−1} + (1−α)(e_k − e_{k−1})/T_s
        u̇_k = K_P e_k + K_D d_k + I_k,   I_{k+1} = I_k + K_I T_s e_k

    Returns
    -------
    numpy.ndarray, shape (n_aug + 3n, n_aug + 3n)
    """
    model = augment_winch(A, B, G, C, zeta=zeta, omega_n=omega_n)
    m = model.B.shape[1]
    W = check_shape("winch_positions", winch_positions, m, 3)
    r = np.asarray(platform_position, dtype=float).reshape(3)
    if model.C.shape[0] != 3:
        msg = f"pid_closed_loop: C must give the platform position (3 rows), got {model.C.shape}"
        raise DesignError(msg)
    Ts = 1.0 / float(rate_hz)
    Ap, Bp = zoh_matrices(model.A, model.B, Ts)
    N = (r - W) / np.linalg.norm(r - W, axis=1)[:, None]
    E = -N @ model.C  # e = E x̃
    alpha = derivative_filter_tau / (derivative_filter_tau + Ts)
    Z, I_ = np.zeros((m, m)), np.eye(m)
    # d_k = α d + (1−α)/Ts (E x̃ − e_prev)
    D_x, D_d, D_p = (1 - alpha) / Ts * E, alpha * I_, -(1 - alpha) / Ts * I_
    # u = kp E x̃ + kd d_k + I
    U_x, U_I, U_d, U_p = kp * E + kd * D_x, I_, kd * D_d, kd * D_p
    rows = [
        np.hstack([Ap + Bp @ U_x, Bp @ U_I, Bp @ U_d, Bp @ U_p]),
        np.hstack([ki * Ts * E, I_, Z, Z]),
        np.hstack([D_x, Z, D_d, D_p]),
        np.hstack([E, Z, Z, Z]),
    ]
    return np.vstack(rows)


def discrete_modes(M: object, rate_hz: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Eigenvalues of a discrete closed loop as continuous-time modes.

    ``s = ln(z)·f_s``; frequency ``|s|/2π`` [Hz], damping ratio ``−Re(s)/|s|``.

    Returns
    -------
    z : numpy.ndarray
        Eigenvalues, sorted by decreasing ``|z|`` (the least stable first).
    freq_hz : numpy.ndarray
        Natural frequency of each [Hz] (``inf`` for ``z = 0``).
    damping : numpy.ndarray
        Damping ratio of each (negative: growing).
    """
    z = np.linalg.eigvals(check_shape("M", M, square=True))
    z = z[np.argsort(-np.abs(z))]
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.log(z.astype(complex)) * float(rate_hz)
        wn = np.abs(s)
        zeta = np.where(wn > 0, -s.real / wn, 1.0)
    return z, wn / (2 * np.pi), zeta
