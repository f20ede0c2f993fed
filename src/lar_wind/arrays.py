"""The arrays of a built wind field, without numba: :class:`WindArrays` and its indices.

Split from :mod:`lar_wind.kernel` so that code which only needs the mean wind (the
static solver, :func:`lar_wind.mean.mean_velocity`) can build and read a field without
importing numba; the compiled lookup imports everything here.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

__all__ = [
    "FINITE_LIMIT",
    "GRID_DH",
    "GRID_DT",
    "GRID_DZ",
    "GRID_H_EXACT",
    "GRID_T_OFFSET",
    "MEAN_TABLE_SIZE",
    "WindArrays",
]

# Indices into WindArrays.grid
GRID_DZ = 0  # level spacing [m]; level k at height k*dz (level 0 at the ground)
GRID_DT = 1  # sample interval of the gust records [s]
GRID_DH = 2  # spacing of the mean-speed table [m]
GRID_H_EXACT = 3  # below this height [m] the power law is evaluated exactly (pow)
GRID_T_OFFSET = 4  # time shift of the records [s] so that τ ≥ 0 over the queried region
MEAN_TABLE_SIZE = 4096  # intervals of the mean-speed table over [0, h_g]
FINITE_LIMIT = 1e12  # |coordinate| [m] or |t| [s] at or above this (or NaN) gives NaN wind


class WindArrays(NamedTuple):
    """Everything the compiled lookup needs, as float64 C-contiguous arrays.

    Attributes
    ----------
    profile : ndarray, shape (5,)
        ``[U_g [m/s], h_g [m], gamma [-], cos θ_w, sin θ_w]`` (eq. 3.26 and direction).
    grid : ndarray, shape (5,)
        ``[dz [m], dt [s], dh [m], h_exact [m], t_offset [s]]``: spacing of the gust
        levels (level k at height k·dz), sample interval of the gust records, spacing
        of ``mean_table``, the height below which the power law is evaluated exactly,
        and the shift added to τ so that it stays in [0, N·dt) for t in
        [0, duration] and along-wind positions within ±extent (no wrap-around needed
        there; outside, the records wrap periodically).
    mean_table : ndarray, shape (MEAN_TABLE_SIZE + 1,)
        Mean speed U(i·dh) [m/s] of eq. 3.26 on a uniform grid over [0, h_g], linearly
        interpolated above ``h_exact`` (relative error < 1e-6 there; a ``pow`` per
        point would cost more than the rest of the lookup).
    inv_advection : ndarray, shape (K,)
        1/U_k, inverse Taylor advection speed of each level [s/m]; empty when steady.
    gusts : ndarray, shape (K, N, 3)
        Gust records (u', v', w') [m/s] per level and sample: along-wind, lateral
        (toward e_v) and vertical; periodic with period N·dt. K = 0: steady wind;
        otherwise K ≥ 2.
    boost : ndarray, shape (K, 3)
        β_k per level interval and component [-] of the variance-preserving height
        interpolation (row K−1 unused; row 0, the ground interval, is 0).
    trend_t : ndarray, shape (M,)
        Trend knot times [s], increasing; empty means no trend.
    trend_f : ndarray, shape (M,)
        Trend factors [-] multiplying the mean speed at the knots.
    """

    profile: np.ndarray
    grid: np.ndarray
    mean_table: np.ndarray
    inv_advection: np.ndarray
    gusts: np.ndarray
    boost: np.ndarray
    trend_t: np.ndarray
    trend_f: np.ndarray
