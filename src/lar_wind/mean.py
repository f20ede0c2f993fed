"""Mean wind of a built field in NumPy: the power-law profile (eq. 3.26) times the trend
factor (section 4.2.2, step 1), along the wind direction; no gusts, no numba.

The same lookup as the mean part of the compiled :func:`lar_wind.kernel.sample_points`,
step for step on the same :class:`~lar_wind.arrays.WindArrays` (the exact power law
below ``h_exact``, the linearly interpolated ``mean_table`` above it, 0 below the ground,
``U_g`` above ``h_g``; NaN for a non-finite or too large coordinate or time), so the two
agree to round-off (``tests/lar_wind/test_wind_mean.py`` holds them together). The
formula itself is written once, in the table :func:`lar_wind.field.build_wind_field`
fills and in the ``profile`` array both lookups read.

It exists so that the static solver and ``lar static`` (which need only the steady wind)
do not load numba: :meth:`lar_wind.field.WindField.mean_velocity` calls it.
"""

from __future__ import annotations

import numpy as np

from lar_wind.arrays import FINITE_LIMIT, GRID_DH, GRID_H_EXACT, WindArrays

__all__ = ["mean_velocity", "trend_factor"]


def trend_factor(trend_t: np.ndarray, trend_f: np.ndarray, t: float) -> float:
    """Piecewise-linear trend factor [-] at time ``t`` [s]; 1 without knots, held at the
    end values outside them (:func:`lar_wind.kernel.trend_factor`, same arithmetic)."""
    m = trend_t.shape[0]
    if m == 0:
        return 1.0
    if t <= trend_t[0]:
        return float(trend_f[0])
    if t >= trend_t[m - 1]:
        return float(trend_f[m - 1])
    hi = int(np.searchsorted(trend_t, t, side="right"))  # trend_t[hi-1] <= t < trend_t[hi]
    lo = hi - 1
    a = (t - trend_t[lo]) / (trend_t[hi] - trend_t[lo])
    return float(trend_f[lo] + a * (trend_f[hi] - trend_f[lo]))


def mean_velocity(W: WindArrays, t: float, pts: np.ndarray) -> np.ndarray:
    """Mean wind velocity [m/s], shape (n, 3), at world points ``pts`` (n, 3) [m].

    Parameters
    ----------
    W : WindArrays
        The field; its gust records are not read.
    t : float
        Time [s] of the trend factor.
    pts : ndarray, shape (n, 3)
        World positions [m] (X north, Y west, Z up).
    """
    P = np.asarray(pts, dtype=np.float64)
    U_g, h_g, gam, c, s = (float(v) for v in W.profile)
    inv_dh = 1.0 / W.grid[GRID_DH]
    z = P[:, 2]
    ok = (abs(t) < FINITE_LIMIT) & np.all(np.abs(P) < FINITE_LIMIT, axis=1)
    zc = np.where(ok, z, 0.0)
    table = W.mean_table
    inner = (zc > 0.0) & (zc < h_g)
    exact = inner & (zc < W.grid[GRID_H_EXACT])
    tab = inner & ~exact
    U = np.where(zc >= h_g, U_g, 0.0)
    U[exact] = U_g * (zc[exact] / h_g) ** gam
    r = zc[tab] * inv_dh
    j = r.astype(np.int64)
    r -= j
    U[tab] = table[j] + r * (table[j + 1] - table[j])
    along = trend_factor(W.trend_t, W.trend_f, float(t)) * U
    out = np.empty((P.shape[0], 3))
    out[:, 0] = along * c
    out[:, 1] = along * s
    out[:, 2] = 0.0
    out[~ok] = np.nan
    return out
