"""Sensor emulation on the platform: load cells, leash-force estimate and anemometer.

Pure core used by the plant node and the in-process loop. The load cells read the
tension of the top element of each support tether (platform end) and the leash tension
at the aerostat attachment (section 4.2.1); the leash force on the platform is
estimated as in the field (eq. 4.2) from the leash tension and the direction from the
platform to the aerostat; the anemometer reads the wind velocity at the platform.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from lar_sim_node.model.leash_force import leash_force

if TYPE_CHECKING:  # pragma: no cover
    from lar_sim_node.plant import PlantOutputs

__all__ = ["SensorSample", "leash_force_estimate", "sample_sensors"]


@dataclass(frozen=True)
class SensorSample:
    """Platform sensors at one instant.

    Attributes
    ----------
    t : float  Time [s].
    tether_tension : numpy.ndarray, shape (n,)  Load cells at the platform [N].
    leash_tension : float  Leash load cell [N].
    leash_force : numpy.ndarray, shape (3,)  Estimated leash force on the platform [N].
    wind : numpy.ndarray, shape (3,)  Anemometer wind velocity [m/s].
    """

    t: float
    tether_tension: np.ndarray
    leash_tension: float
    leash_force: np.ndarray
    wind: np.ndarray


def leash_force_estimate(T_L: float, r_a: np.ndarray, r_p: np.ndarray) -> np.ndarray:
    """Leash force on the platform from the leash tension and two positions.

    .. math::

        \\mathbf{w} = T_L \\frac{\\mathbf r_a - \\mathbf r_p}
                              {\\|\\mathbf r_a - \\mathbf r_p\\|}

    Parameters
    ----------
    T_L : float
        Leash tension [N] (load cell).
    r_a, r_p : numpy.ndarray, shape (3,)
        Aerostat and platform positions [m] (GPS in the field).

    Returns
    -------
    numpy.ndarray, shape (3,)
        Force [N]; NaN if either position is NaN or they coincide.

    Notes
    -----
    Eq. 4.2 (section 4.2.1).
    """
    d = np.asarray(r_a, dtype=float) - np.asarray(r_p, dtype=float)
    norm = float(np.linalg.norm(d))
    if not np.isfinite(norm) or norm == 0.0:
        return np.full(3, np.nan)
    return leash_force(T_L, r_a, r_p)


def sample_sensors(out: PlantOutputs, i: int) -> SensorSample:
    """Sensor readings from row ``i`` of the plant outputs.

    The eq. 4.2 direction uses the true antenna positions (GPS noise of 5 mm over the
    ~160 m leash tilts it by ~3e-5 rad, negligible). Without an aerostat model (NaN
    aerostat position, prescribed leash force) the estimate is the applied leash force.
    """
    T_L = float(out.leash_tension[i])
    w = leash_force_estimate(T_L, out.aerostat_position[i], out.platform_position[i])
    if not np.all(np.isfinite(w)):
        w = np.array(out.leash_force_platform[i], dtype=float)
    return SensorSample(float(out.t[i]), np.array(out.tether_tension_top[i], dtype=float),
                        T_L, w, np.array(out.wind_platform[i], dtype=float))
