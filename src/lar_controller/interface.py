"""The interface every swappable controller implements.

After ros2_control's ``controller_interface_base.hpp``: a controller is *configured* with
the rig context and its parameters, *activated* from the current measurement (bumpless
start), *updated* once per control tick and *deactivated*. The records below are the
in-process form of what the controller node receives over the wire (see :mod:`lar_msgs`).

Sign convention (one for every package): a payout ``u_i > 0`` pays tether *out* (the tether
gets longer); a commanded velocity ``u̇_c`` [m/s] has the same sign.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

__all__ = ["Controller", "ControllerContext", "Measurement"]


@dataclass(frozen=True)
class Measurement:
    """One set of measurements handed to a controller at a control tick.

    Attributes
    ----------
    t : float
        Time of the measurement [s].
    platform_position : numpy.ndarray, shape (3,)
        Platform GPS fix (noisy) in the world frame [m].
    aerostat_position : numpy.ndarray, shape (3,)
        Aerostat GPS fix [m] (NaN if unavailable).
    payout : numpy.ndarray, shape (n,)
        Winch payout ``u`` from the encoders [m] (eq. 3.25).
    payout_rate : numpy.ndarray, shape (n,)
        Winch payout rate ``u̇`` [m/s].
    tether_tension : numpy.ndarray, shape (n,)
        Load cells at the platform end of each tether [N].
    leash_tension : float
        Leash load cell [N].
    leash_force : numpy.ndarray, shape (3,)
        Estimate of the leash force on the platform [N] (eq. 4.2: ``T_L`` along the
        platform → aerostat GPS direction).
    """

    t: float
    platform_position: np.ndarray
    aerostat_position: np.ndarray
    payout: np.ndarray
    payout_rate: np.ndarray
    tether_tension: np.ndarray
    leash_tension: float
    leash_force: np.ndarray


@dataclass(frozen=True)
class ControllerContext:
    """The rig as a controller sees it; fixed between ``configure`` calls.

    Attributes
    ----------
    winch_positions : numpy.ndarray, shape (n, 3)
        Winch (tether ground attachment) positions ``r_Wi`` in the world frame [m].
    setpoint : numpy.ndarray, shape (3,)
        Desired platform position ``r_d`` [m].
    rate_hz : float
        Control rate [Hz].
    max_speed : float
        Winch speed limit [m/s] (0.23 m/s, section 6.3.2).
    max_accel : float
        Winch acceleration limit [m/s²] (5 m/s², section 6.3.2).
    """

    winch_positions: np.ndarray
    setpoint: np.ndarray
    rate_hz: float
    max_speed: float
    max_accel: float

    @property
    def n_tethers(self) -> int:
        """Number of tethers (winches)."""
        return int(np.shape(self.winch_positions)[0])


@runtime_checkable
class Controller(Protocol):
    """A swappable control law: measurements in, winch payout-velocity commands out."""

    name: str

    def configure(self, context: ControllerContext, params: Mapping[str, object]) -> None:
        """Validate ``params`` and prepare for ``activate``; raise ``ControllerConfigError``."""
        ...

    def activate(self, m: Measurement) -> None:
        """Start bumplessly from the current measurement ``m``."""
        ...

    def update(self, m: Measurement, dt: float) -> np.ndarray:
        """Return the ``(n,)`` payout-velocity commands [m/s] for the next period ``dt`` [s]."""
        ...

    def deactivate(self) -> None:
        """Stop; the next ``activate`` starts afresh."""
        ...
