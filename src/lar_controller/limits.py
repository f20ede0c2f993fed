"""Winch command limits shared by every controller: speed clip and acceleration (rate) limit.

The field drives accept payout-velocity commands up to ``max_speed`` = 0.23 m/s and change
them by at most ``max_accel`` = 5 m/s² (section 6.3.2). Controllers apply both limits to
their own output so that what they *think* they commanded is what the drive will do; the
anti-windup of :mod:`lar_controller.laws.pid` uses the limited command.
"""

from __future__ import annotations

import numpy as np

from lar_controller.errors import ControllerConfigError

__all__ = ["limit_command"]


def limit_command(
    u_c: np.ndarray,
    u_prev: np.ndarray,
    *,
    max_speed: float,
    max_accel: float,
    dt: float,
) -> np.ndarray:
    """Clip a payout-velocity command to ±max_speed and to a max_accel·dt step.

    Parameters
    ----------
    u_c : numpy.ndarray, shape (n,)
        Raw payout-velocity command [m/s] (u̇ > 0 pays out).
    u_prev : numpy.ndarray, shape (n,)
        Previous (limited) command [m/s].
    max_speed : float
        Speed limit [m/s]; ``inf`` disables the clip.
    max_accel : float
        Acceleration limit [m/s²]; ``inf`` disables the rate limit.
    dt : float
        Time since the previous command [s], > 0.

    Returns
    -------
    numpy.ndarray, shape (n,)
        The limited command [m/s]; ``|u| <= max_speed`` and
        ``|u - u_prev| <= max_accel * dt`` (the speed clip wins if both cannot hold).
    """
    if not dt > 0.0:
        msg = f"limit_command: dt must be > 0 s, got {dt!r}"
        raise ControllerConfigError(msg)
    u_c = np.asarray(u_c, dtype=float)
    u_prev = np.asarray(u_prev, dtype=float)
    step = max_accel * dt
    u = np.clip(u_c, u_prev - step, u_prev + step)
    return np.clip(u, -max_speed, max_speed)
