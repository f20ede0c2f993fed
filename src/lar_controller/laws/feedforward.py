"""Leash-tension feedforward added to the PID or the LQG (section 6.4, eqs. 6.26, 6.33).

The measured leash force on the platform (``Measurement.leash_force``, eq. 4.2) minus its
equilibrium value, per unit platform mass, is the disturbance ``w`` [m/s²] of eq. 6.1;
the feedforward command is ``u̇_ff = −s·K_ff w`` with ``K_ff`` from the gain set
(Friedland's gain, eq. 6.33, designed with the discrete closed loop) and ``s`` the
``ff_scale`` parameter (1 by default, 0 disables it).

* FF+LQG: ``K_ff`` from the same LQR as the feedback (``Q_y = 10³ I`` by default,
  section 6.4.1). The estimator is fed with the total command actually sent, so its
  model ``x̃' = Ãx̃ + B̃u̇_c + G̃w`` already accounts for the known feedforward part; this
  is equivalent to the ``G̃ − B̃K_ff`` model of eq. 6.35 without treating the
  feedforward's effect as unknown noise.
* FF+PID: section 6.4.2 takes ``K_ff`` from a fictitious, lightly weighted LQR
  (``Q_y = 10² I``) so that it expects little from the slower PID feedback
  (``ff_mode="velocity"``); by default we feed forward at the payout level instead
  (``ff_mode="payout"``), see :class:`FfPidController` for why.

A non-finite leash force (sensor dropout) gives no feedforward for that tick.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from lar_controller.errors import ControllerConfigError
from lar_controller.gains import GainSet, check_compatible
from lar_controller.interface import ControllerContext, Measurement
from lar_controller.laws.lqg import LqgController, resolve_gains
from lar_controller.laws.pid import PidController
from lar_controller.params import FF_PARAMS, FF_PID_PARAMS, LQG_PARAMS, PID_PARAMS, ParamSpec

__all__ = ["FfLqgController", "FfPidController", "feedforward_command"]


def feedforward_command(gains: GainSet, leash_force: np.ndarray, scale: float = 1.0) -> np.ndarray:
    """``u̇_ff = −scale·K_ff (F_leash − F_eq)/m_p`` [m/s] (eq. 6.26).

    Parameters
    ----------
    gains : GainSet
        Holds ``Kff``, the equilibrium leash force and the platform mass.
    leash_force : numpy.ndarray, shape (3,)
        Measured leash force on the platform [N].
    scale : float
        Multiplier of the feedforward term.
    """
    f = np.asarray(leash_force, dtype=float).reshape(-1)
    n = gains.Kff.shape[0]
    if f.shape != (3,) or not np.all(np.isfinite(f)) or scale == 0.0:
        return np.zeros(n)
    w = (f - gains.leash_force) / gains.platform_mass
    return -scale * (gains.Kff @ w)


class FfLqgController(LqgController):
    """LQG feedback plus leash-force feedforward (section 6.4.1, Table 6.5)."""

    name = "ff_lqg"
    schema: tuple[ParamSpec, ...] = LQG_PARAMS + FF_PARAMS
    needs_feedforward = True

    def _feedforward(self, m: Measurement) -> np.ndarray:
        return feedforward_command(self.gains, m.leash_force, float(self._p["ff_scale"]))  # type: ignore[arg-type]


class FfPidController(PidController):
    """Field PID plus leash-force feedforward (section 6.4.2, Table 6.5).

    Parameters: the PID's (:data:`PID_PARAMS`), ``gains`` (from
    ``design_gains("ff_pid", ...)``), ``geometry_hash``, ``force``, ``ff_scale``,
    ``ff_mode`` and ``ff_filter_tau`` (:data:`FF_PID_PARAMS`). The PID's anti-windup
    and bumpless start see the total (PID + feedforward) command.

    ``ff_mode = "velocity"`` is section 6.4.2 as printed: ``u̇ = PID − K_ff w`` with
    ``K_ff`` from a fictitious LQR (``Q_y = 10² I``). With the LQR that gain is balanced
    by the feedback on the payout states; the PID has no such term, so a persistent
    ``w`` makes the feedforward *ramp* the payouts until the position error grows large
    enough for the PID to cancel it. On our toy three-tether models this made FF+PID
    several times worse than the PID alone.

    ``ff_mode = "payout"`` (default) feeds the disturbance forward at the payout level:
    the target offset ``u_ff = −K_ff,u w`` (eq. 6.33 with ``K = 0`` on the tether-only
    model: the payouts that cancel the static displacement caused by ``w``) is sent as
    its rate, ``u̇_ff,k = (u_ff,k − u_ff,k−1)/dt``. The PID then sees no error from the
    compensated part and does not fight it (toy model: σ halved relative to the PID).
    """

    name = "ff_pid"
    schema: tuple[ParamSpec, ...] = PID_PARAMS + LQG_PARAMS + FF_PID_PARAMS

    def __init__(self) -> None:
        super().__init__()
        self._gains: GainSet | None = None
        self._w_f: np.ndarray | None = None
        self._u_ff_prev: np.ndarray | None = None
        self._dt = 0.0
        self.warnings: list[str] = []

    def configure(self, context: ControllerContext, params: Mapping[str, object]) -> None:
        """Validate, load the feedforward gains and check they fit the rig and rate."""
        super().configure(context, params)
        gains = resolve_gains(self._p["gains"], owner=self.name)
        n = context.n_tethers
        key = "Kff_payout" if self._p["ff_mode"] == "payout" else "Kff"
        gain = getattr(gains, key)
        if gain.shape != (n, 3):
            msg = (f"{self.name}: ff_mode {self._p['ff_mode']!r} needs a ({n}, 3) {key} in the "
                   f"gains, got {gains.controller!r} with shape {gain.shape}")
            raise ControllerConfigError(msg)
        self.warnings = check_compatible(
            gains, str(self._p["geometry_hash"]), context.rate_hz, bool(self._p["force"]),
            winch_positions=context.winch_positions, setpoint=context.setpoint)
        self._gains = gains

    def set_params(self, params: Mapping[str, object]) -> None:
        """Change PID gains or ``ff_scale`` at run time; gains and mode need ``configure``."""
        fixed = {"gains", "geometry_hash", "force", "ff_mode"} & set(params)
        if fixed:
            msg = f"{self.name}: {sorted(fixed)} can only be changed by configure()"
            raise ControllerConfigError(msg)
        super().set_params(params)

    def reset(self) -> None:
        """Reset the PID and the feedforward filter."""
        super().reset()
        self._w_f = None
        self._u_ff_prev = None

    def update(self, m: Measurement, dt: float) -> np.ndarray:
        """One control tick (see :meth:`PidController.update`)."""
        self._dt = dt
        return super().update(m, dt)

    def _feedforward(self, m: Measurement) -> np.ndarray:
        n = self._context.n_tethers
        if self._gains is None:
            return np.zeros(n)
        scale = float(self._p["ff_scale"])  # type: ignore[arg-type]
        if self._p["ff_mode"] == "velocity":
            return feedforward_command(self._gains, m.leash_force, scale)
        f = np.asarray(m.leash_force, dtype=float).reshape(-1)
        if f.shape != (3,) or not np.all(np.isfinite(f)):
            return np.zeros(n)  # dropout: hold the payout offset
        w = (f - self._gains.leash_force) / self._gains.platform_mass
        tau = float(self._p["ff_filter_tau"])  # type: ignore[arg-type]
        if self._w_f is None or self._dt <= 0.0:
            self._w_f = w
        else:
            alpha = tau / (tau + self._dt)
            self._w_f = alpha * self._w_f + (1.0 - alpha) * w
        u_ff = -scale * (self._gains.Kff_payout @ self._w_f)
        prev, self._u_ff_prev = self._u_ff_prev, u_ff
        if prev is None or self._dt <= 0.0:
            return np.zeros(n)  # first call (activate): no rate yet
        return (u_ff - prev) / self._dt
