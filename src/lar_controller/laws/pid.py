"""The field PID controller of eqs. 3.23–3.24: one independent loop per tether.

Each winch is driven by the error of its own tether length, estimated from the straight
line between winch and platform (the sag is neglected, section 3.5):

.. math::

    e_i = \\lVert r_d - r_{Wi} \\rVert - \\lVert r - r_{Wi} \\rVert, \\qquad
    \\dot u_i = K_D \\dot e_i + K_P e_i + K_I \\int e_i \\, dt

Sign convention. ``u̇ > 0`` pays tether *out*. If the platform is farther from winch
``i`` than desired, ``‖r − r_Wi‖ > ‖r_d − r_Wi‖`` so ``e_i < 0`` and ``u̇_i < 0``: winch
``i`` reels in and pulls the platform back toward itself. With this convention positive
gains stabilise the loop (checked on a quasi-static toy plant in the tests).

Implementation choices (documented here, not in the thesis):

* **derivative on measurement** — with a fixed set point ``ė_i = −d‖r − r_Wi‖/dt``; the
  rate is a backward difference of the GPS-derived lengths passed through a first-order
  low-pass filter of time constant ``derivative_filter_tau`` (backward Euler,
  ``α = τ/(τ + dt)``); a set-point change therefore gives no derivative kick;
* **integral term stored in m/s** (``I = ∫K_I e dt``), so changing ``K_I`` at run time
  does not step the output; it is bounded by ``min(integral_limit, max_speed)``;
* **anti-windup** when the limited command differs from the raw one: ``clamp``
  (conditional integration: no integration while the error pushes further into the
  limit) or ``back_calculation`` (``İ = K_I e + (u_lim − u_raw)/T_t``);
* **limits** — output clipped to ±``max_speed`` and rate-limited by ``max_accel·dt``;
* **bumpless activate** — the integral is initialised so that the first command equals
  the current payout rate (normally 0);
* **GPS dropout** (non-finite platform position) — the last command is held, the
  integral and the derivative filter are frozen; the next rate uses the time since the
  last fix. Activated without a fix, the PID starts as if on target.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from lar_controller.errors import ControllerConfigError
from lar_controller.interface import ControllerContext, Measurement
from lar_controller.limits import limit_command
from lar_controller.params import (
    PID_PARAMS,
    AntiWindup,
    ParamSpec,
    validate_param,
    validate_params,
)

__all__ = ["PidController", "tether_length_error"]


def tether_length_error(
    r: np.ndarray, r_d: np.ndarray, winch_positions: np.ndarray
) -> np.ndarray:
    """Straight-line tether length errors of eq. 3.23.

    Parameters
    ----------
    r : numpy.ndarray, shape (3,)
        Platform position [m].
    r_d : numpy.ndarray, shape (3,)
        Desired platform position [m].
    winch_positions : numpy.ndarray, shape (n, 3)
        Winch positions ``r_Wi`` [m].

    Returns
    -------
    numpy.ndarray, shape (n,)
        ``e_i = ‖r_d − r_Wi‖ − ‖r − r_Wi‖`` [m]; negative when the platform is too far
        from winch ``i`` (that winch must reel in, ``u̇_i < 0``).
    """
    W = np.asarray(winch_positions, dtype=float)
    return np.linalg.norm(np.asarray(r_d) - W, axis=1) - np.linalg.norm(np.asarray(r) - W, axis=1)


class PidController:
    """Field PID of eq. 3.24 with filtered derivative on measurement and anti-windup.

    Parameters are in :data:`lar_controller.params.PID_PARAMS` (``kp`` [1/s], ``ki``
    [1/s²], ``kd`` [-], ``derivative_filter_tau`` [s], ``anti_windup``,
    ``tracking_tau`` [s], ``integral_limit`` [m/s]); defaults are the field gains of
    Table 5.2 (K_P = 0.3 s⁻¹, K_I = 0.05 s⁻², K_D = 0.05).

    Notes
    -----
    Eqs. 3.23–3.24. See the module docstring for the sign convention and the
    discretisation.
    """

    name = "pid"
    schema: tuple[ParamSpec, ...] = PID_PARAMS

    def __init__(self) -> None:
        self._ctx: ControllerContext | None = None
        self._p: dict[str, object] = {}
        self._setpoint = np.zeros(3)
        self._length_d = np.zeros(0)
        self._integral = np.zeros(0)
        self._rate_f = np.zeros(0)
        self._length_prev = np.zeros(0)
        self._u_prev = np.zeros(0)
        self._since_fix = 0.0
        self._active = False

    # --- configuration -------------------------------------------------------------------
    def configure(self, context: ControllerContext, params: Mapping[str, object]) -> None:
        """Validate ``params`` (see :data:`PID_PARAMS`) and store the rig context."""
        self._p = validate_params(self.schema, self._own(params), owner=self.name)
        W = np.asarray(context.winch_positions, dtype=float)
        if W.ndim != 2 or W.shape[1] != 3 or W.shape[0] < 1:
            msg = f"{self.name}: winch_positions must have shape (n, 3), got {W.shape}"
            raise ControllerConfigError(msg)
        for field in ("rate_hz", "max_speed", "max_accel"):
            value = float(getattr(context, field))
            if not value > 0.0:
                msg = f"{self.name}: context.{field} must be > 0, got {value!r}"
                raise ControllerConfigError(msg)
        self._ctx = context
        self.set_setpoint(context.setpoint)
        self.reset()

    def _own(self, params: Mapping[str, object]) -> Mapping[str, object]:
        """The subset of ``params`` this class validates (subclasses add their own)."""
        return params

    def set_params(self, params: Mapping[str, object]) -> None:
        """Change parameters at run time (validated one by one, applied all or none).

        Raises
        ------
        ControllerConfigError
            Unknown name, wrong type or bad value (e.g. a negative gain).
        """
        checked = {k: validate_param(self.schema, k, v, owner=self.name) for k, v in params.items()}
        self._p.update(checked)

    @property
    def params(self) -> dict[str, object]:
        """Current parameter values (a copy)."""
        return dict(self._p)

    def set_setpoint(self, setpoint: np.ndarray) -> None:
        """Change the desired platform position ``r_d`` [m] (no derivative kick)."""
        r_d = np.asarray(setpoint, dtype=float).reshape(-1)
        if r_d.shape != (3,) or not np.all(np.isfinite(r_d)):
            msg = f"{self.name}: setpoint must be 3 finite numbers [m], got {setpoint!r}"
            raise ControllerConfigError(msg)
        self._setpoint = r_d
        W = self._context.winch_positions
        self._length_d = np.linalg.norm(r_d - np.asarray(W, dtype=float), axis=1)

    @property
    def _context(self) -> ControllerContext:
        if self._ctx is None:
            msg = f"{self.name}: configure() must be called first"
            raise ControllerConfigError(msg)
        return self._ctx

    # --- lifecycle -----------------------------------------------------------------------
    def reset(self) -> None:
        """Zero the integral, the derivative filter and the previous command."""
        n = self._context.n_tethers
        self._integral = np.zeros(n)
        self._rate_f = np.zeros(n)
        self._length_prev = np.full(n, np.nan)
        self._u_prev = np.zeros(n)
        self._active = False

    def activate(self, m: Measurement) -> None:
        """Start bumplessly: the first command equals the current payout rate.

        The integral term absorbs ``u̇_now − K_P e − u_ff`` (bounded by the integral
        limit), the derivative filter starts at rest at the current lengths.
        """
        ctx = self._context
        self.reset()
        lengths = self._lengths(m)
        u_now = np.clip(np.asarray(m.payout_rate, dtype=float), -ctx.max_speed, ctx.max_speed)
        u_now = np.nan_to_num(u_now)
        u_ff = self._feedforward(m)
        lim = self._integral_limit()
        # without a GPS fix yet, start as if on target (e = 0); the P term acts on the first fix
        e = self._length_d - lengths if np.all(np.isfinite(lengths)) else 0.0
        kp = float(self._p["kp"])  # type: ignore[arg-type]
        self._integral = np.clip(u_now - kp * e - u_ff, -lim, lim)
        self._length_prev = lengths
        self._since_fix = 0.0
        self._u_prev = u_now
        self._active = True

    def deactivate(self) -> None:
        """Stop; keep nothing for the next activation."""
        self._active = False

    # --- control law ---------------------------------------------------------------------
    def update(self, m: Measurement, dt: float) -> np.ndarray:
        """One control tick: return the limited payout-velocity commands [m/s].

        Parameters
        ----------
        m : Measurement
            Current measurements (only ``platform_position`` is used by the PID;
            feedforward subclasses also use ``leash_force``).
        dt : float
            Time since the previous update [s], > 0.
        """
        ctx = self._context
        if not dt > 0.0:
            msg = f"{self.name}: dt must be > 0 s, got {dt!r}"
            raise ControllerConfigError(msg)
        if not self._active:
            self.activate(m)
        kp, ki, kd = (float(self._p[k]) for k in ("kp", "ki", "kd"))  # type: ignore[arg-type]
        lengths = self._lengths(m)
        self._since_fix += dt
        if not np.all(np.isfinite(lengths)):
            # GPS dropout: hold the last command, freeze the integral and the filter
            self._u_prev = limit_command(self._u_prev, self._u_prev, max_speed=ctx.max_speed,
                                         max_accel=ctx.max_accel, dt=dt)
            return self._u_prev.copy()
        e = self._length_d - lengths
        tau = float(self._p["derivative_filter_tau"])  # type: ignore[arg-type]
        alpha = tau / (tau + dt)
        if np.all(np.isfinite(self._length_prev)):  # derivative on measurement
            e_dot = -(lengths - self._length_prev) / self._since_fix
            self._rate_f = alpha * self._rate_f + (1.0 - alpha) * e_dot
        self._length_prev = lengths
        self._since_fix = 0.0

        u_raw = kp * e + kd * self._rate_f + self._integral + self._feedforward(m)
        u = limit_command(u_raw, self._u_prev, max_speed=ctx.max_speed,
                          max_accel=ctx.max_accel, dt=dt)
        self._integrate(ki * e, u - u_raw, dt)
        self._u_prev = u
        return u

    def _integrate(self, ki_e: np.ndarray, excess: np.ndarray, dt: float) -> None:
        """Advance the integral term with anti-windup; ``excess = u_lim − u_raw``."""
        mode = AntiWindup(self._p["anti_windup"])
        if mode is AntiWindup.CLAMP:
            pushing = (np.abs(excess) > 1e-12) & (np.sign(ki_e) == -np.sign(excess))
            self._integral = self._integral + np.where(pushing, 0.0, ki_e * dt)
        elif mode is AntiWindup.BACK_CALCULATION:
            t_t = float(self._p["tracking_tau"])  # type: ignore[arg-type]
            self._integral = self._integral + (ki_e + excess / t_t) * dt
        else:
            self._integral = self._integral + ki_e * dt
        lim = self._integral_limit()
        self._integral = np.clip(self._integral, -lim, lim)

    def _integral_limit(self) -> float:
        return min(float(self._p["integral_limit"]), self._context.max_speed)  # type: ignore[arg-type]

    def _lengths(self, m: Measurement) -> np.ndarray:
        r = np.asarray(m.platform_position, dtype=float)
        if r.shape != (3,):
            msg = f"{self.name}: platform_position must have shape (3,) [m], got {r.shape}"
            raise ControllerConfigError(msg)
        return np.linalg.norm(r - np.asarray(self._context.winch_positions, dtype=float), axis=1)

    def _feedforward(self, m: Measurement) -> np.ndarray:
        """Additive feedforward command [m/s]; zero for the plain PID."""
        return np.zeros(self._context.n_tethers)

    # --- diagnostics ---------------------------------------------------------------------
    @property
    def integral(self) -> np.ndarray:
        """Integral term ``∫K_I e dt`` per tether [m/s] (a copy)."""
        return self._integral.copy()

    @property
    def last_command(self) -> np.ndarray:
        """Last limited command [m/s] (a copy)."""
        return self._u_prev.copy()
