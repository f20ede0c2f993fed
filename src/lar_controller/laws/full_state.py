"""Full-state LQR and FF+LQR of sections 6.3.2 and 6.4.1: the law that sees the true state.

The thesis first evaluates its LQR (``Q_y = 10⁶ I``) and the Friedland feedforward on the
linear model with the whole winch-augmented state known, before a Kalman filter
estimates it (section 6.3.3). Each tick::

    u̇_c = −K x̃ − K_ff w / m_p          LQR (eq. 6.9) + feedforward (eqs. 6.26, 6.33)
    u̇_c ← limits(u̇_c)                  ±max_speed, max_accel·dt

with ``x̃`` the deviation of the augmented state (eq. 6.8) and ``w`` the leash-force
deviation [N]. No measurement exists for ``x̃`` on the rig, so this law is not in the
controller registry: the linear studies (:mod:`lar_sim_node.studies.chapter6`) call it
with their model's state. Pure: no plant, no rclpy.
"""

from __future__ import annotations

import math

import numpy as np

from lar_controller.errors import ControllerConfigError
from lar_controller.gains import GainSet
from lar_controller.limits import limit_command

__all__ = ["FullStateLqr"]


class FullStateLqr:
    """LQR on the true winch-augmented state, optionally with the leash-force feedforward.

    Parameters
    ----------
    gains : GainSet
        A design with a feedback gain ``K`` (``lqr``, ``lqg`` or ``ff_lqg``); only its
        plant block ``K[:, :n_aug]`` is used (an LQG's ``[K_x K_s]`` acts on estimated
        shaping states that a full-state law does not have).
    feedforward : bool, keyword-only
        Add ``−K_ff w/m_p`` (``ff_lqr``); the set must then hold ``Kff`` (an ``ff_lqg``
        design).
    max_speed : float, keyword-only
        Payout-speed limit [m/s] (``inf``: none).
    max_accel : float, keyword-only
        Payout-acceleration limit [m/s²] (``inf``: none).

    Raises
    ------
    ControllerConfigError
        No feedback gain, or no feedforward gain when ``feedforward`` is asked for.

    Notes
    -----
    Eqs. 6.9, 6.26 and 6.33; drive limits of section 6.3.2.
    """

    def __init__(self, gains: GainSet, *, feedforward: bool = False,
                 max_speed: float = math.inf, max_accel: float = math.inf) -> None:
        name = "ff_lqr" if feedforward else "lqr"
        if gains.K.size == 0:
            msg = f"{name}: needs a gain set with a feedback gain K"
            raise ControllerConfigError(msg)
        if feedforward and not gains.has_feedforward:
            msg = "ff_lqr: needs a gain set with a feedforward gain (ff_lqg)"
            raise ControllerConfigError(msg)
        self.name = name
        self.K = gains.K[:, : gains.n_aug or None]
        self.Kff = gains.Kff if feedforward else np.zeros((self.K.shape[0], 3))
        self.platform_mass = float(gains.platform_mass)
        self.max_speed = float(max_speed)
        self.max_accel = float(max_accel)
        self._u = np.zeros(self.K.shape[0])

    @property
    def n_states(self) -> int:
        """Length of the state ``x̃`` that :meth:`update` expects [-]."""
        return int(self.K.shape[1])

    @property
    def last_command(self) -> np.ndarray:
        """The previous (limited) command [m/s]."""
        return self._u.copy()

    def reset(self) -> None:
        """Forget the previous command (the rate limit starts from rest)."""
        self._u = np.zeros(self.K.shape[0])

    def update(self, x: np.ndarray, w: np.ndarray, dt: float) -> np.ndarray:
        """Command for state ``x`` and leash-force deviation ``w``.

        Parameters
        ----------
        x : numpy.ndarray, shape (n_states,)
            Deviation of the winch-augmented state (eq. 6.8) [m, m/s, ...].
        w : numpy.ndarray, shape (3,)
            Leash-force deviation from the operating point [N].
        dt : float
            Time since the previous command [s], > 0.

        Returns
        -------
        numpy.ndarray, shape (m,)
            Limited payout-velocity command u̇_c [m/s].
        """
        x = np.asarray(x, dtype=float)
        if x.shape != (self.n_states,):
            msg = f"{self.name}: state must have shape ({self.n_states},), got {x.shape}"
            raise ControllerConfigError(msg)
        raw = -self.K @ x - self.Kff @ (np.asarray(w, dtype=float) / self.platform_mass)
        u = limit_command(raw, self._u, max_speed=self.max_speed, max_accel=self.max_accel,
                          dt=dt)
        self._u = u
        return u
