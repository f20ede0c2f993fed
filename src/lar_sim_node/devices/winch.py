"""Winch drive bank: the PPC's 500 Hz velocity loop of eq. 6.3 integrated to payout u.

Each drive follows

.. math::

    \\frac{\\dot u(s)}{\\dot u_r(s)} = \\frac{\\omega_n^2}{s^2 + 2\\zeta\\omega_n s + \\omega_n^2}

(eq. 6.3, ζ = 0.44, ω_n = 200 rad/s) cascaded with an integrator (eq. 6.4), in the state
form of eq. 6.5, ``x = [ü, u̇, u]``. The reference ``u̇_r`` is the commanded speed
``u̇_c`` after the drive's set-point ramp generator: clipped to ±``max_speed`` and
rate-limited per tick (section 6.3.2: 0.23 m/s, 5 m/s²). Between ticks the reference is
a straight line, so the discretisation below (matrix exponential with a first-order
hold) is *exact* for the linear loop: deterministic, and stable at any rate.

Limits. The loop answers a reference ramp of slope a with an acceleration that
overshoots like its step response, a (1 + M_p), M_p = exp(-πζ/√(1-ζ²)) (21.5 % at
ζ = 0.44). The ramp slope is therefore ``max_accel / (1 + M_p)`` so the drive's
acceleration stays within ``max_accel``; the speed state is clamped to ±``max_speed``
(the drive's hard speed limit). Small steps (below ≈ 0.01 m/s) are not ramp-limited
and show the plain eq. 6.3 response (overshoot M_p).

Timing convention (shared by the in-process loop and the graph): a command received at
drive sample time ``t_j`` applies from the *next* tick, i.e. the interval
``[t_j, t_{j+1})`` still ramps toward the previous command.

Watchdog: when no command has arrived for ``watchdog_s`` (0.5 s), the ramp target becomes
zero speed (reached within the acceleration limit) and :attr:`WinchBank.tripped` is set
until the next command.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.linalg import expm

from lar_sim_node.errors import LarConfigError
from lar_sim_node.model.scenario import WinchParams

__all__ = ["WinchBank", "drive_rows", "free_run", "ramp_slope", "winch_matrices"]


def winch_matrices(params: WinchParams) -> tuple[np.ndarray, np.ndarray]:
    """Continuous state-space ``(A, B)`` of one drive, eq. 6.5 (state ``[ü, u̇, u]``)."""
    z, w = params.zeta, params.omega_n
    A = np.array([[-2.0 * z * w, -w * w, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    B = np.array([w * w, 0.0, 0.0])
    return A, B


def ramp_slope(params: WinchParams) -> float:
    """Slope of the set-point ramp [m/s²]: ``max_accel / (1 + M_p)`` (see the module
    docstring: the loop's acceleration then stays within ``max_accel``)."""
    z = params.zeta
    mp = math.exp(-math.pi * z / math.sqrt(1.0 - z * z)) if z < 1.0 else 0.0
    return params.max_accel / (1.0 + mp)


def free_run(u: np.ndarray, u_dot: np.ndarray, tau: float,
             params: WinchParams) -> tuple[np.ndarray, np.ndarray]:
    """Payout [m] and rate [m/s] ``tau`` [s] after the sample ``(u, u_dot)`` of drives
    that get no new command: at most what they do before their watchdog stops them.

    A drive's watchdog counts from its last command, which came no later than the
    sample, so it keeps ``u_dot`` for at most ``watchdog_s`` and then ramps to zero speed
    at :func:`ramp_slope` (the in-loop overshoot neglected): the payout never moves more
    than ``|u̇| watchdog_s + u̇² / (2 a)`` however long no sample comes.
    """
    u, u_dot = np.asarray(u, dtype=float), np.asarray(u_dot, dtype=float)
    hold = min(max(tau, 0.0), params.watchdog_s)
    pay = u + u_dot * hold
    s = max(tau - params.watchdog_s, 0.0)
    if s <= 0.0:
        return pay, u_dot.copy()
    a = ramp_slope(params)
    s_i = np.minimum(s, np.abs(u_dot) / a)  # each drive stops after |u̇|/a
    sign = np.sign(u_dot)
    return pay + u_dot * s_i - sign * a * s_i * s_i / 2.0, u_dot - sign * a * s_i


def _check(params: WinchParams) -> None:
    for name in ("zeta", "omega_n", "max_speed", "max_accel", "rate_hz", "watchdog_s"):
        v = float(getattr(params, name))
        if not (math.isfinite(v) and v > 0.0):
            raise LarConfigError(f"winch: {name} must be > 0, got {v!r}")


class WinchBank:
    """All winch drives of the rig (one PPC), stepped together at ``params.rate_hz``.

    Parameters
    ----------
    n : int
        Number of drives (tethers).
    params : WinchParams
        ζ [-], ω_n [rad/s], limits [m/s, m/s²], rate [Hz], watchdog [s].
    t0 : float
        Time of the initial sample [s]; the drives start at rest with u = 0 m.

    Notes
    -----
    Exact discretisation of eq. 6.5 with a first-order-hold reference: the augmented
    matrix ``[[A, B, 0], [0, 0, 1], [0, 0, 0]] h`` is exponentiated once; then
    ``x_{j+1} = Φ x_j + γ_0 r_j + γ_1 (r_{j+1} - r_j)/h``.
    """

    def __init__(self, n: int, params: WinchParams, *, t0: float = 0.0) -> None:
        _check(params)
        if n < 1:
            raise LarConfigError(f"winch: number of drives must be >= 1, got {n}")
        self.n = int(n)
        self.params = params
        self.period = 1.0 / params.rate_hz
        A, B = winch_matrices(params)
        M = np.zeros((5, 5))
        M[:3, :3], M[:3, 3], M[3, 4] = A, B, 1.0
        E = expm(M * self.period)
        self._phi_T = E[:3, :3].T.copy()
        self._g0, self._g1 = E[:3, 3].copy(), E[:3, 4].copy()
        self.ramp_slope = ramp_slope(params)  # [m/s²]
        self._watchdog_ticks = round(params.watchdog_s / self.period)
        self._t0 = float(t0)
        self.j = 0  # index of the current sample
        self.x = np.zeros((self.n, 3))  # [ü, u̇, u] per drive
        self.ref = np.zeros(self.n)  # ramped reference u̇_r at the current tick [m/s]
        self.command = np.zeros(self.n)  # last commanded speed [m/s]
        self._cmd_tick = 0  # tick from which the last command applies
        self._next: tuple[int, np.ndarray] | None = None  # (tick, command) not yet in force
        self.tripped = False
        self.tripped_at: float | None = None

    @property
    def t(self) -> float:
        """Time of the current sample [s]."""
        return self._t0 + self.j * self.period

    @property
    def payout(self) -> np.ndarray:
        """Current payout u [m], shape (n,)."""
        return self.x[:, 2].copy()

    @property
    def payout_rate(self) -> np.ndarray:
        """Current payout speed u̇ [m/s], shape (n,)."""
        return self.x[:, 1].copy()

    def set_command(self, commands: np.ndarray) -> None:
        """Take a new speed command [m/s] (n,); it applies from the next tick on."""
        c = np.asarray(commands, dtype=float).reshape(-1)
        if c.shape != (self.n,):
            raise ValueError(f"winch: expected {self.n} commands, got shape {c.shape}")
        if not np.all(np.isfinite(c)):
            raise ValueError(f"winch: commands must be finite, got {c.tolist()}")
        self._next = (self.j + 1, c)

    def _target(self) -> np.ndarray:
        """Ramp target for the interval starting at the current tick (watchdog applied)."""
        if self.j - self._cmd_tick >= self._watchdog_ticks:
            if not self.tripped:
                self.tripped, self.tripped_at = True, self.t
            return np.zeros(self.n)
        p = self.params
        return np.clip(self.command, -p.max_speed, p.max_speed)

    def step(self) -> tuple[np.ndarray, np.ndarray]:
        """Advance one tick; return the new sample ``(u, u̇)`` [m, m/s], shape (n,) each."""
        if self._next is not None and self.j >= self._next[0]:
            self._cmd_tick, self.command = self._next
            self._next = None
            self.tripped = False
        dv = self.ramp_slope * self.period
        r0 = self.ref
        r1 = r0 + np.clip(self._target() - r0, -dv, dv)
        x = self.x @ self._phi_T + np.outer(r0, self._g0) \
            + np.outer((r1 - r0) / self.period, self._g1)
        vmax = self.params.max_speed
        over = np.abs(x[:, 1]) > vmax
        if over.any():  # hard speed limit: hold the speed, no further acceleration
            x[over, 1] = np.sign(x[over, 1]) * vmax
            x[over, 0] = 0.0
        self.x = x
        self.ref = r1
        self.j += 1
        return self.x[:, 2].copy(), self.x[:, 1].copy()

    def step_many(self, t0: float, commands: np.ndarray | None,
                  n: int) -> tuple[np.ndarray, np.ndarray]:
        """Advance ``n`` ticks from sample time ``t0`` with a new command.

        Parameters
        ----------
        t0 : float
            Time of the current sample [s]; must be :attr:`t` (checked to half a tick).
        commands : numpy.ndarray or None
            Speed commands [m/s] received at ``t0`` (applied from the next tick); None =
            no new command (the watchdog keeps counting).
        n : int
            Number of ticks.

        Returns
        -------
        u, u_dot : numpy.ndarray, shape (n, n_drives)
            Samples at ``t0 + (1..n) * period`` [m, m/s].
        """
        if abs(t0 - self.t) > 0.5 * self.period:
            raise ValueError(f"winch: step_many at t0={t0!r} s but the bank is at "
                             f"t={self.t!r} s")
        u = np.empty((n, self.n))
        ud = np.empty((n, self.n))
        if commands is not None:
            self.set_command(commands)
        for k in range(n):
            u[k], ud[k] = self.step()
        return u, ud


def drive_rows(u: np.ndarray, u_dot: np.ndarray, steps_per_tick: int,
               dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Plant input rows from drive samples (one 1 ms row per plant step).

    Each drive sample ``(u_j, u̇_j)`` is held over the ``steps_per_tick`` plant steps that
    start inside its tick; the payout row is the sample extrapolated with its own speed,
    ``u_j + u̇_j (t_k - t_j)``, so that the plant's in-step law ``u(t) = u_k + u̇_k (t-t_k)``
    is continuous across steps (a zero-order hold of u would jump by u̇·dt each step).

    Parameters
    ----------
    u, u_dot : numpy.ndarray, shape (k, n)
        Drive samples at ``t_j`` [m, m/s].
    steps_per_tick : int
        Plant steps per drive tick (2 at 1 kHz / 500 Hz).
    dt : float
        Plant step [s].

    Returns
    -------
    payout, payout_rate : numpy.ndarray, shape (k * steps_per_tick, n)
    """
    u = np.asarray(u, dtype=float)
    u_dot = np.asarray(u_dot, dtype=float)
    rate = np.repeat(u_dot, steps_per_tick, axis=0)
    offset = np.tile(np.arange(steps_per_tick) * dt, u.shape[0])[:, None]
    return np.repeat(u, steps_per_tick, axis=0) + rate * offset, rate
