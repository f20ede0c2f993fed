"""GPS emulator: 10 Hz fixes of the platform and aerostat antennas (RTKnav on PC #2).

Pure core of the GPS node. Fixes are the true antenna positions plus independent
Gaussian noise, σ = 5 mm per axis by default (section 6.3.5, static tests), drawn from an
explicit :class:`numpy.random.Generator`. A fix is *measured* at ``t_m = m / rate_hz``
and *released* ``latency`` seconds later; its stamp is the measurement time.

The noise stream draws six normals per fix, platform (x, y, z) then aerostat (x, y, z),
also when the aerostat is absent (its fix is then NaN), so the platform noise does not
depend on the aerostat model.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np

from lar_sim_node.errors import LarConfigError

__all__ = ["GpsEmulator", "GpsFix", "fix_lag"]


@dataclass(frozen=True)
class GpsFix:
    """One fix of both antennas.

    Attributes
    ----------
    t : float  Measurement time [s] (the message stamp).
    platform : numpy.ndarray, shape (3,)  Platform antenna [m], world frame.
    aerostat : numpy.ndarray, shape (3,)  Aerostat antenna [m] (NaN if none).
    """

    t: float
    platform: np.ndarray
    aerostat: np.ndarray


def fix_lag(latency: float, rate_hz: float) -> float:
    """Age [s] of the newest fix available at a fix time: ``ceil(latency·rate)/rate``.

    A controller ticking at the GPS instants uses the fix measured this long ago
    (0 without latency).
    """
    return math.ceil(latency * rate_hz - 1e-9) / rate_hz


class GpsEmulator:
    """Noisy, optionally late GPS fixes from true positions.

    Parameters
    ----------
    rng : numpy.random.Generator
        Noise stream (the run's GPS stream, see :mod:`lar_sim_node.sim.loop`).
    sigma : float
        Noise standard deviation per axis [m] (0.005, section 6.3.5).
    rate_hz : float
        Fix rate [Hz] (10).
    latency : float
        Delay from measurement to release [s] (0 = none).
    """

    def __init__(self, rng: np.random.Generator, *, sigma: float = 0.005,
                 rate_hz: float = 10.0, latency: float = 0.0) -> None:
        if not (math.isfinite(sigma) and sigma >= 0.0):
            raise LarConfigError(f"gps: sigma must be >= 0 m, got {sigma!r}")
        if not (math.isfinite(rate_hz) and rate_hz > 0.0):
            raise LarConfigError(f"gps: rate_hz must be > 0 Hz, got {rate_hz!r}")
        if not (math.isfinite(latency) and latency >= 0.0):
            raise LarConfigError(f"gps: latency must be >= 0 s, got {latency!r}")
        self.rng, self.sigma, self.rate_hz, self.latency = rng, sigma, rate_hz, latency
        self._next_m = 1  # first fix at t = 1 / rate_hz (nothing is measured before t = 0+)
        self._pending: deque[GpsFix] = deque()

    def measure(self, t: float, platform: np.ndarray, aerostat: np.ndarray) -> GpsFix:
        """Fix of the true positions at ``t`` [s] (draws the noise now)."""
        noise = self.rng.normal(0.0, 1.0, 6) * self.sigma
        a = np.asarray(aerostat, dtype=float)
        return GpsFix(t, np.asarray(platform, dtype=float) + noise[:3], a + noise[3:])

    def push(self, t: float, platform: np.ndarray, aerostat: np.ndarray) -> list[GpsFix]:
        """Feed a truth sample at ``t`` [s]; return the fixes released by time ``t``.

        A fix is measured at the first truth sample at or after each GPS instant
        ``m / rate_hz`` (within 1 µs), so feed truth at those instants.
        """
        eps = 1e-6
        while t + eps >= self._next_m / self.rate_hz:
            tm = self._next_m / self.rate_hz
            if abs(t - tm) <= eps:
                self._pending.append(self.measure(tm, platform, aerostat))
            self._next_m += 1
        out = []
        while self._pending and self._pending[0].t + self.latency <= t + eps:
            out.append(self._pending.popleft())
        return out
