"""Discrete LQG controller: Kalman estimator with shaping filter + LQR on the augmented model.

The gains come from :func:`lar_controller.design.pipeline.design_gains` as a
:class:`~lar_controller.gains.GainSet` (``params["gains"]``, a GainSet or the path of its
``.npz``). The controller works on deviations from the design operating point stored in
the set: ``z = [r_GPS − r_eq; u]`` (payouts are already deviations, eq. 3.25). At each
tick (current-estimator form of the stationary filter, eqs. 6.11, 6.14, 6.21)::

    x̂   = x̂⁻ + M (z − C_z x̂⁻)            measurement update
    u̇_c = −K x̂ + u̇_ff                   LQR (eq. 6.9) + optional feedforward (eq. 6.26)
    u̇_c ← limits(u̇_c)                    ±max_speed, max_accel·dt
    x̂⁻  = A_D x̂ + B_D u̇_c                prediction with the command actually sent

``K`` acts on the winch-augmented states ``x̃`` (its first ``n_aug`` columns) and,
for an ``lqg`` design with disturbance feedback (the default of
:func:`~lar_controller.design.pipeline.design_gains`), also on the estimated shaping-filter
states ``ŝ`` of eq. 6.21.

Using the current measurement (rather than the one-step predictor) removes a sample of
delay at 10 Hz; feeding the *limited* command to the prediction keeps the estimate right
when the drive limits act. The design rate must equal the control rate (refused
otherwise, see :func:`~lar_controller.gains.check_compatible`).

A GPS dropout (non-finite platform position) skips the measurement update for that tick.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np

from lar_controller.errors import ControllerConfigError
from lar_controller.gains import GainSet, check_compatible
from lar_controller.interface import ControllerContext, Measurement
from lar_controller.limits import limit_command
from lar_controller.params import LQG_PARAMS, ParamSpec, validate_param, validate_params

__all__ = ["LqgController", "resolve_gains"]


def resolve_gains(value: object, *, owner: str) -> GainSet:
    """Return ``value`` as a GainSet (loading it if it is a path)."""
    if isinstance(value, GainSet):
        return value
    if isinstance(value, str | Path) and str(value):
        return GainSet.load(value)
    msg = f"{owner}: parameter 'gains' must be a GainSet or the path of its .npz, got {value!r}"
    raise ControllerConfigError(msg)


class LqgController:
    """LQG regulator of section 6.3.3–6.3.5 on the winch-augmented model.

    Parameters (``configure``) are :data:`lar_controller.params.LQG_PARAMS`: ``gains``
    (required), ``geometry_hash`` and ``force``.
    """

    name = "lqg"
    schema: tuple[ParamSpec, ...] = LQG_PARAMS
    needs_feedforward = False

    def __init__(self) -> None:
        self._ctx: ControllerContext | None = None
        self._gains: GainSet | None = None
        self._p: dict[str, object] = {}
        self._x_prior = np.zeros(0)
        self._u_prev = np.zeros(0)
        self._active = False
        self.warnings: list[str] = []

    # --- configuration -------------------------------------------------------------------
    def configure(self, context: ControllerContext, params: Mapping[str, object]) -> None:
        """Validate parameters, load the gains and check they fit the rig and rate.

        Raises
        ------
        ControllerConfigError
            Missing/invalid gains or parameters.
        GainCompatibilityError
            Gains designed for another rate, geometry or set point (unless ``force``).
        """
        p = validate_params(self.schema, params, owner=self.name)
        gains = resolve_gains(p["gains"], owner=self.name)
        self._check_kind(gains)
        n = int(np.shape(context.winch_positions)[0])
        if gains.K.shape[0] != n:
            msg = f"{self.name}: gains are for {gains.K.shape[0]} winches, the rig has {n}"
            raise ControllerConfigError(msg)
        if gains.K.shape[1] not in (gains.n_aug, gains.Ad.shape[0]):
            msg = (f"{self.name}: K has {gains.K.shape[1]} columns; expected the "
                   f"{gains.n_aug} augmented states or all {gains.Ad.shape[0]} estimator states")
            raise ControllerConfigError(msg)
        self.warnings = check_compatible(
            gains, str(p["geometry_hash"]), context.rate_hz, bool(p["force"]),
            winch_positions=context.winch_positions, setpoint=context.setpoint)
        self._ctx, self._gains, self._p = context, gains, p
        self.reset()

    def _check_kind(self, gains: GainSet) -> None:
        if not gains.has_estimator or gains.K.size == 0:
            msg = (f"{self.name}: needs gains with a Kalman estimator and a feedback gain "
                   f"(design 'lqg' or 'ff_lqg'), got a {gains.controller!r} design")
            raise ControllerConfigError(msg)
        if self.needs_feedforward and not gains.has_feedforward:
            msg = (f"{self.name}: needs gains with a feedforward gain (design 'ff_lqg'), "
                   f"got {gains.controller!r}")
            raise ControllerConfigError(msg)

    def set_params(self, params: Mapping[str, object]) -> None:
        """Change run-time parameters (only ``ff_scale`` for FF+LQG; gains need configure)."""
        fixed = {"gains", "geometry_hash", "force"} & set(params)
        if fixed:
            msg = f"{self.name}: {sorted(fixed)} can only be changed by configure()"
            raise ControllerConfigError(msg)
        checked = {k: validate_param(self.schema, k, v, owner=self.name) for k, v in params.items()}
        self._p.update(checked)

    @property
    def gains(self) -> GainSet:
        """The gain set in use."""
        if self._gains is None or self._ctx is None:
            msg = f"{self.name}: configure() must be called first"
            raise ControllerConfigError(msg)
        return self._gains

    # --- lifecycle -----------------------------------------------------------------------
    def reset(self) -> None:
        """Zero the state estimate and the previous command."""
        g = self.gains
        self._x_prior = np.zeros(g.Ad.shape[0])
        self._u_prev = np.zeros(g.K.shape[0])
        self._active = False

    def activate(self, m: Measurement) -> None:
        """Initialise the estimate from the current measurement (bumpless start).

        The prior holds the measured payouts and payout rates on the winch states and
        zero elsewhere; the first ``update`` corrects it with the full measurement. The
        rate limiter starts from the current payout rate, so the command cannot jump by
        more than ``max_accel·dt``.
        """
        g = self.gains
        ctx = self._ctx
        assert ctx is not None
        self.reset()
        n = g.K.shape[0]
        base = g.n_aug - 3 * n
        rate = np.nan_to_num(np.asarray(m.payout_rate, dtype=float))
        self._x_prior[base + 1 + 3 * np.arange(n)] = rate
        self._x_prior[base + 2 + 3 * np.arange(n)] = np.nan_to_num(np.asarray(m.payout, float))
        self._u_prev = np.clip(rate, -ctx.max_speed, ctx.max_speed)
        self._active = True

    def deactivate(self) -> None:
        """Stop; the next ``activate`` re-initialises the estimate."""
        self._active = False

    # --- control law ---------------------------------------------------------------------
    def update(self, m: Measurement, dt: float) -> np.ndarray:
        """One control tick: estimate, feed back, limit, predict; return u̇_c [m/s]."""
        g = self.gains
        ctx = self._ctx
        assert ctx is not None
        if not dt > 0.0:
            msg = f"{self.name}: dt must be > 0 s, got {dt!r}"
            raise ControllerConfigError(msg)
        if not self._active:
            self.activate(m)
        z = self._measurement_vector(m)
        if np.all(np.isfinite(z)):
            x_hat = self._x_prior + g.M @ (z - g.Cz @ self._x_prior)
        else:
            x_hat = self._x_prior
        u_raw = -g.K @ x_hat[: g.K.shape[1]] + self._feedforward(m)
        u = limit_command(u_raw, self._u_prev, max_speed=ctx.max_speed,
                          max_accel=ctx.max_accel, dt=dt)
        self._x_prior = g.Ad @ x_hat + g.Bd @ u
        self._u_prev = u
        return u

    def _measurement_vector(self, m: Measurement) -> np.ndarray:
        g = self.gains
        r = np.asarray(m.platform_position, dtype=float).reshape(-1)
        u = np.asarray(m.payout, dtype=float).reshape(-1)
        if r.shape != (3,) or u.shape != (g.K.shape[0],):
            msg = (f"{self.name}: measurement needs 3 platform coordinates and "
                   f"{g.K.shape[0]} payouts, got {r.shape} and {u.shape}")
            raise ControllerConfigError(msg)
        return np.concatenate([r - g.platform_position, u])

    def _feedforward(self, m: Measurement) -> np.ndarray:
        """Additive feedforward command [m/s]; zero for the plain LQG."""
        return np.zeros(self.gains.K.shape[0])

    # --- diagnostics ---------------------------------------------------------------------
    @property
    def estimate(self) -> np.ndarray:
        """Current prior state estimate ``x̂⁻`` (deviation from the operating point)."""
        return self._x_prior.copy()

    @property
    def last_command(self) -> np.ndarray:
        """Last limited command [m/s] (a copy)."""
        return self._u_prev.copy()
