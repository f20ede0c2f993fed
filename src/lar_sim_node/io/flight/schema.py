"""Flight data: the documented CSV schema, the in-memory record, and eq. 4.2.

Schema (one row per logged sample; the field rig logged every sensor at one rate)
--------------------------------------------------------------------------------
Optional leading comment lines ``# key: value`` carry metadata (``synthetic: true``,
``generator``, ``seed``, ``flight``, ...). The first non-comment line is the header; every
column name ends in its unit:

==========================  =======  ===============================================
column                      unit     meaning
==========================  =======  ===============================================
``time_s``                  s        sample time, strictly increasing
``platform_{x,y,z}_m``      m        platform GPS antenna, world frame
``aerostat_{x,y,z}_m``      m        aerostat GPS antenna (leash attachment), world
``tether_{i}_N``            N        load cell of tether i = 1..n at the platform
``leash_N``                 N        leash load cell T_L at the aerostat attachment
``wind_speed_mps``          m/s      horizontal wind speed (2-axis anemometer)
``wind_dir_deg``            deg      direction the wind blows *toward*, from +X
                                     (north) toward +Y (west): the thesis' θ_w,
                                     180° = wind from the north (as ``WindSpec``)
``payout_{i}_m``            m        winch payout u_i (> 0 pays out), i = 1..n
``wind_up_mps`` (optional)  m/s      vertical wind, 0 if absent
==========================  =======  ===============================================

World frame: origin at the winch-circle centre, X north, Y west, Z up. The number of
tethers n is the number of ``tether_i_N`` columns; ``payout_i_m`` must match it.

:class:`FlightRecord` is what every reader returns and every writer takes
(:mod:`~lar_sim_node.io.flight.csv_file`, :mod:`~lar_sim_node.io.flight.bag_io`,
:mod:`~lar_sim_node.io.flight.synthetic`); :func:`leash_force` is eq. 4.2 on its columns.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from lar_msgs.errors import UserError
from lar_sim_node.errors import LarError
from lar_sim_node.model.leash_force import leash_force as _eq_4_2

__all__ = ["POS_COLS", "FlightDataError", "FlightRecord", "columns", "leash_force"]

POS_COLS = ("x", "y", "z")
"""Axis suffixes of the position columns (``platform_x_m`` ...)."""


class FlightDataError(LarError, UserError, ValueError):
    """A flight CSV (or a bag being exported) does not follow the schema.

    A user error (exit 2): the record the user gave is missing, unreadable or malformed
    (missing columns, a cut-off line, too few samples); the message names the file and what
    is wrong with it.
    """


def leash_force(
    leash_tension: np.ndarray, platform_position: np.ndarray, aerostat_position: np.ndarray
) -> np.ndarray:
    r"""Leash force on the platform side from the measured tension and the two GPS fixes.

    .. math:: \mathbf{w} = T_L \, (\mathbf{r}_a - \mathbf{r}_p) / \|\mathbf{r}_a - \mathbf{r}_p\|

    Parameters
    ----------
    leash_tension : array_like, shape (n,)
        T_L, leash load cell [N].
    platform_position, aerostat_position : array_like, shape (n, 3)
        r_p and r_a, GPS fixes [m] (world frame).

    Returns
    -------
    numpy.ndarray, shape (n, 3)
        w [N], pointing from the platform toward the aerostat.

    Notes
    -----
    Eq. 4.2 (section 4.2.1): the load cell gives only |w|; its direction is taken along
    the platform→aerostat GPS baseline. Raises :class:`FlightDataError` where the two
    antennas coincide.
    """
    d = np.asarray(aerostat_position, dtype=float) - np.asarray(platform_position, dtype=float)
    norm = np.linalg.norm(d, axis=1)
    if np.any(norm <= 0.0):
        k = int(np.flatnonzero(norm <= 0.0)[0])
        raise FlightDataError(f"sample {k}: platform and aerostat GPS coincide; eq. 4.2 undefined")
    return _eq_4_2(leash_tension, aerostat_position, platform_position)


@dataclass(frozen=True)
class FlightRecord:
    """A flight's measurements on a common time base (all SI, world frame).

    Attributes
    ----------
    t : numpy.ndarray, shape (k,)
        Sample times [s], strictly increasing.
    platform_position, aerostat_position : numpy.ndarray, shape (k, 3)
        GPS fixes r_p, r_a [m].
    tether_tension : numpy.ndarray, shape (k, n)
        Load cells at the platform end of tethers 1..n [N].
    leash_tension : numpy.ndarray, shape (k,)
        T_L [N].
    wind_speed : numpy.ndarray, shape (k,)
        Horizontal wind speed [m/s].
    wind_direction : numpy.ndarray, shape (k,)
        θ_w, direction the wind blows toward, from +X toward +Y [rad].
    payout : numpy.ndarray, shape (k, n)
        Winch payouts u_i [m].
    wind_up : numpy.ndarray, shape (k,)
        Vertical wind [m/s] (zeros if not measured).
    metadata : Mapping[str, str]
        ``# key: value`` lines of the CSV (e.g. ``synthetic: true``).

    Notes
    -----
    What the replay against the model (sections 4.2.1, 5.2.3) needs: :attr:`t`,
    :meth:`leash_force` (w(t), eq. 4.2) as the prescribed input and
    :attr:`platform_position` as the measurement to compare with.
    """

    t: np.ndarray
    platform_position: np.ndarray
    aerostat_position: np.ndarray
    tether_tension: np.ndarray
    leash_tension: np.ndarray
    wind_speed: np.ndarray
    wind_direction: np.ndarray
    payout: np.ndarray
    wind_up: np.ndarray = field(default_factory=lambda: np.zeros(0))
    metadata: Mapping[str, str] = field(default_factory=dict)

    def __post_init__(self) -> None:
        k = self.t.shape[0]
        if self.wind_up.shape[0] == 0 and k:
            object.__setattr__(self, "wind_up", np.zeros(k))
        shapes = {
            "platform_position": (k, 3),
            "aerostat_position": (k, 3),
            "tether_tension": (k, self.n_tethers),
            "leash_tension": (k,),
            "wind_speed": (k,),
            "wind_direction": (k,),
            "payout": (k, self.n_tethers),
            "wind_up": (k,),
        }
        for name, shape in shapes.items():
            got = getattr(self, name).shape
            if got != shape:
                raise FlightDataError(f"flight record: {name} must have shape {shape}, got {got}")

    @property
    def n_tethers(self) -> int:
        """Number of support tethers n."""
        return int(self.tether_tension.shape[1]) if self.tether_tension.ndim == 2 else 0

    @property
    def n_samples(self) -> int:
        """Number of samples k."""
        return int(self.t.shape[0])

    def leash_force(self) -> np.ndarray:
        """w(t) of eq. 4.2, shape (k, 3) [N]; see :func:`leash_force`."""
        return leash_force(self.leash_tension, self.platform_position, self.aerostat_position)

    def wind_velocity(self) -> np.ndarray:
        """Wind velocity at the platform, shape (k, 3) [m/s] (from speed and θ_w)."""
        c, s = np.cos(self.wind_direction), np.sin(self.wind_direction)
        return np.column_stack([self.wind_speed * c, self.wind_speed * s, self.wind_up])

    def payout_rate(self) -> np.ndarray:
        """Finite-difference payout speed u̇, shape (k, n) [m/s] (zeros for one sample)."""
        if self.n_samples < 2:
            return np.zeros_like(self.payout)
        return np.gradient(self.payout, self.t, axis=0)

    def leash_force_series(self) -> np.ndarray:
        """Columns ``t, wx, wy, wz`` (k, 4) for ``LeashForceSpec.series_file``."""
        return np.column_stack([self.t, self.leash_force()])


def columns(n: int, wind_up: bool) -> list[str]:
    """Column names of a flight CSV with ``n`` tethers, in the schema's order."""
    cols = ["time_s"]
    cols += [f"platform_{a}_m" for a in POS_COLS] + [f"aerostat_{a}_m" for a in POS_COLS]
    cols += [f"tether_{i + 1}_N" for i in range(n)] + ["leash_N"]
    cols += ["wind_speed_mps", "wind_dir_deg"] + [f"payout_{i + 1}_m" for i in range(n)]
    return cols + (["wind_up_mps"] if wind_up else [])

