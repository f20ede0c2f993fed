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

Each step lives in its own module, one per algorithm family as in python-control:
:mod:`~lar_controller.design.augment`, :mod:`~lar_controller.design.discretize`,
:mod:`~lar_controller.design.lqr`, :mod:`~lar_controller.design.kalman`,
:mod:`~lar_controller.design.feedforward`; this module composes them. Everything is
keyword-only past the matrices, inputs go through
:func:`~lar_controller.design.checks.check_shape` (``np.array(x, ndmin=2, dtype=float)``
at the door), and no Riccati equation is solved by hand. Nothing here imports the plant.
"""


from __future__ import annotations

import json
import threading
from collections.abc import Callable, Sequence

import numpy as np

from lar_controller.design.augment import augment_winch
from lar_controller.design.checks import check_rate, check_shape
from lar_controller.design.discretize import zoh_matrices
from lar_controller.design.feedforward import friedland_feedforward
from lar_controller.design.gauss_markov import TABLE_6_3, GaussMarkov
from lar_controller.design.kalman import (
    KalmanDesign,
    KalmanModel,
    kalman_model,
    kalman_solve,
    measurement_matrix,
    measurement_noise,
)
from lar_controller.design.lqr import lqr_output
from lar_controller.errors import DesignError
from lar_controller.gains import DesignKind, GainSet

__all__ = ["DEFAULT_WEIGHTS", "GainDesigner", "design_gains"]

DEFAULT_WEIGHTS: dict[DesignKind, float] = {DesignKind.LQR: 1e6, DesignKind.LQG: 1e6,
                                            DesignKind.FF_LQG: 1e3, DesignKind.FF_PID: 1e2}
"""Default output weight ``Q_y = q·I`` per design (sections 6.3.2, 6.4.1, 6.4.2); R = I."""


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
    return GainDesigner(
        kind, A=A, B=B, G=G, C=C, rate_hz=rate_hz, platform_position=platform_position,
        leash_force=leash_force, platform_mass=platform_mass, winch_positions=winch_positions,
        scenario=scenario, geometry_hash=geometry_hash, Q_y=Q_y, R=R, shaping=shaping,
        zeta=zeta, omega_n=omega_n, payout_noise=payout_noise, accel_weight=accel_weight,
        disturbance_feedback=disturbance_feedback,
    ).design(sigma_gps=sigma_gps, sigma_u=sigma_u)


class GainDesigner:
    """:func:`design_gains` in two stages, for designs that differ only in their noise.

    The constructor does everything that does not depend on the measurement noise
    ``(σ_GPS, σ_u)`` of eq. 6.16 — winch augmentation (6.8), ZOH (6.15), the LQR (6.9),
    the feedforward (6.33), the shaping-augmented estimator model with its discrete
    process noise (6.21–6.23) — and :meth:`design` only the Kalman filter and the gain
    set. The GPS-noise detuning of ``lar_sim_node.design.gain_design`` designs up to four
    filters on one model; each :meth:`design` gives the same numbers, bit for bit, as a
    :func:`design_gains` call with the same arguments (the same operations on the same
    arrays). :meth:`design` may be called from several threads at once: the shared parts
    (:meth:`regulator`, :meth:`estimator_model`) are computed once, by whichever thread
    needs them first, and only read after; NumPy and LAPACK release the GIL, so two
    threads can run :meth:`regulator` and a first Kalman filter side by side.

    Parameters are those of :func:`design_gains` less ``sigma_gps`` and ``sigma_u``.
    """

    def __init__(
        self,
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
        zeta: float = 0.44,
        omega_n: float = 200.0,
        payout_noise: float = 1e-4,
        accel_weight: float = 0.0,
        disturbance_feedback: bool = True,
    ) -> None:
        kind = DesignKind.parse(kind)
        model = augment_winch(A, B, G, C, zeta=zeta, omega_n=omega_n)
        n_aug, m = model.B.shape
        q = model.C.shape[0]
        Q_y = DEFAULT_WEIGHTS[kind] * np.eye(q) if Q_y is None else check_shape("Q_y", Q_y, q, q)
        R = np.eye(m) if R is None else check_shape("R", R, m, m)
        Ts = 1.0 / check_rate(rate_hz)
        BG = np.hstack([model.B, model.G])
        Ad, BGd = zoh_matrices(model.A, BG, Ts)
        Bd, Gd = BGd[:, :m], BGd[:, m:]
        Qx = np.zeros((n_aug, n_aug))
        ia = n_aug - 3 * m + 3 * np.arange(m)  # the ü_i winch states
        Qx[ia, ia] = accel_weight
        self.kind, self.rate_hz = kind, float(rate_hz)
        self.model, self.Ad, self.Bd, self.Gd = model, Ad, Bd, Gd
        self._tether = (A, B, G, C)
        self._Qx, self._Q_y, self._R = Qx, Q_y, R
        self._shaping, self._m, self._n_aug = shaping, m, n_aug
        self._payout_noise, self._accel_weight = payout_noise, accel_weight
        self._disturbance_feedback = disturbance_feedback
        self._platform_position, self._leash_force = platform_position, leash_force
        self._platform_mass, self._winch_positions = platform_mass, winch_positions
        self._scenario, self._geometry_hash = scenario, geometry_hash
        self._zeta, self._omega_n = zeta, omega_n
        self._lock = {"regulator": threading.Lock(), "estimator": threading.Lock(),
                      "df": threading.Lock()}
        self._done: dict[str, object] = {}

    def _once(self, name: str, compute: Callable[[], object]) -> object:
        """``compute()`` the first time, its result after (thread-safe: one computes)."""
        with self._lock[name]:
            if name not in self._done:
                self._done[name] = compute()
            return self._done[name]

    def regulator(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(K, E, K_ff, K_ff_payout)``: the LQR of eq. 6.9 on the ZOH model, its
        closed-loop eigenvalues, and the feedforward gains of eq. 6.33 (computed once)."""
        return self._once("regulator", self._regulator)  # type: ignore[return-value]

    def _regulator(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        kind, model, m = self.kind, self.model, self._m
        Ad, Bd, Gd = self.Ad, self.Bd, self.Gd
        K, _, E = lqr_output(Ad, Bd, model.C, self._Q_y, self._R, Q_x=self._Qx, discrete=True)
        if np.max(np.abs(E)) >= 1.0:
            msg = f"LQR closed loop is not stable (max |eig| = {np.max(np.abs(E)):.6f})"
            raise DesignError(msg)
        Kff = np.zeros((0, 0))
        Kff_payout = np.zeros((0, 0))
        if kind.feeds_forward:
            Kff = friedland_feedforward(Ad, Bd, Gd, model.C, K, discrete=True)
        if not kind.has_state_feedback:
            A, B, G, C = self._tether
            n_x = model.A.shape[0] - 3 * m
            Kff_payout = friedland_feedforward(A, B, G, C, np.zeros((m, n_x)))
        return K, E, Kff, Kff_payout

    def estimator_model(self) -> KalmanModel | None:
        """The noise-independent part of the Kalman design (computed once; ``None`` for
        a design without a filter)."""
        return self._once("estimator", self._estimator)  # type: ignore[return-value]

    def _estimator(self) -> KalmanModel | None:
        if not self.kind.estimates:
            return None
        model, m, n_aug = self.model, self._m, self._n_aug
        Cz = measurement_matrix(self._tether[3], m)
        Wu = np.zeros((n_aug, n_aug))
        iu = n_aug - 3 * m + 2 + 3 * np.arange(m)  # the u_i winch states
        Wu[iu, iu] = self._payout_noise
        return kalman_model(model.A, model.B, model.G, Cz, shaping=self._shaping,
                            state_noise=Wu, rate_hz=self.rate_hz)

    def design(self, *, sigma_gps: float = 0.005, sigma_u: float = 0.001) -> GainSet:
        """The gain set for measurement noise ``σ_GPS``, ``σ_u`` [m] (eq. 6.16)."""
        kind, m, n_aug, shaping = self.kind, self._m, self._n_aug, self._shaping
        est: KalmanDesign | None = None
        km = self.estimator_model()
        if km is not None:
            est = kalman_solve(km, measurement_noise(m, sigma_gps=sigma_gps, sigma_u=sigma_u))
        K, E, Kff, Kff_payout = self.regulator()
        if (est is not None and kind is DesignKind.LQG and self._disturbance_feedback
                and est.A.shape[0] > n_aug):
            K = self._once("df", lambda: _disturbance_feedback_gain(
                est, self.model.C, self._Q_y, self._R, self._Qx, K))  # type: ignore[assignment]
        shaping_notes = [{k: (None if isinstance(v, float) and np.isnan(v) else v)
                          for k, v in vars(s).items()} for s in shaping] if shaping else None
        notes = {"shaping": shaping_notes,
                 "lqr_max_abs_eig": float(np.max(np.abs(E))),
                 "payout_noise": self._payout_noise, "accel_weight": self._accel_weight,
                 "disturbance_feedback": bool(K.shape[1] > n_aug)}
        r_op = np.asarray(self._platform_position, dtype=float).reshape(3)
        f_op = np.asarray(self._leash_force, dtype=float).reshape(3)
        W = (np.zeros((0, 0)) if self._winch_positions is None
             else np.asarray(self._winch_positions, float))
        return GainSet(
            controller=kind.value, rate_hz=self.rate_hz,
            K=K if kind.has_state_feedback else np.zeros((0, 0)), Kff=Kff,
            Kff_payout=Kff_payout,
            Ad=est.A if est else np.zeros((0, 0)), Bd=est.B if est else np.zeros((0, 0)),
            Cz=est.C if est else np.zeros((0, 0)), M=est.M if est else np.zeros((0, 0)),
            P=est.P if est else np.zeros((0, 0)),
            platform_position=r_op, leash_force=f_op, platform_mass=float(self._platform_mass),
            winch_positions=W, Q_y=self._Q_y, R=self._R, scenario=self._scenario,
            geometry_hash=self._geometry_hash, sigma_gps=sigma_gps, sigma_u=sigma_u,
            winch_zeta=self._zeta, winch_omega_n=self._omega_n, n_aug=n_aug,
            notes=json.dumps(notes),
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
