"""Compiled wind lookup: the mean profile plus frozen, height-interpolated gusts.

The plant's compiled step loop calls :func:`sample_points` (or the scalar
:func:`sample_point`) from inside its own ``@njit`` code, once per 1 ms step, for
every tether node, the platform, the leash and the aerostat. All data lives in a
:class:`WindArrays` named tuple of C-contiguous float64 arrays, so numba compiles one
specialisation whatever the field (steady or turbulent, any size).

Field evaluated at world position (x, y, z) [m] and time t [s] (X north, Y west,
Z up; the wind blows toward the bearing θ measured from +X toward +Y):

.. math::

    \\mathbf{w} = \\big(f(t)\\,U(z) + u'\\big)\\,\\mathbf{e}_u + v'\\,\\mathbf{e}_v
                 + w'\\,\\mathbf{e}_z,\\qquad
    \\mathbf{e}_u = (\\cos θ, \\sin θ, 0),\\ \\mathbf{e}_v = (-\\sin θ, \\cos θ, 0)

with U(z) the power law (eq. 3.26; tabulated above ``h_exact``, exact below), f(t)
the piecewise-linear trend (section 4.2.2, step 1; held constant outside its knots)
and the gusts u', v', w' read from per-level periodic records (see
:mod:`lar_wind.turbulence`): at level k the gust is ``g_k(τ)`` with the Taylor
(frozen-turbulence) time ``τ = t + t_offset − s / U_k``, ``s = x cos θ + y sin θ``
the along-wind coordinate and ``U_k`` the level's advection speed; linear
interpolation in τ (period N·dt, wrapped) and in height between levels k and k+1
with weight a, multiplied by
the variance-preserving factor ``1 + 4 β_k a (1 − a)`` (β_k from the records'
realised variances and covariance, :func:`lar_wind.turbulence.interpolation_boost`).

Cost (``lar_wind.bench.kernel_cost_us``, CPU time): ~1.3 µs per :func:`sample_points`
call for 40 points on a turbulent field, ~0.35 µs on a steady one.
:func:`sample_point` costs more per point (~45 ns: its arguments are re-bound on every
call): prefer :func:`sample_points` in loops.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from lar_wind.arrays import (
    FINITE_LIMIT,
    GRID_DH,
    GRID_DT,
    GRID_DZ,
    GRID_H_EXACT,
    GRID_T_OFFSET,
    MEAN_TABLE_SIZE,
    WindArrays,
)

__all__ = [
    "FINITE_LIMIT",
    "GRID_DH",
    "GRID_DT",
    "GRID_DZ",
    "GRID_H_EXACT",
    "GRID_T_OFFSET",
    "MEAN_TABLE_SIZE",
    "WindArrays",
    "sample_point",
    "sample_points",
    "sample_series",
    "trend_factor",
]

@njit(cache=True, _nrt=False)
def trend_factor(trend_t: np.ndarray, trend_f: np.ndarray, t: float) -> float:
    """Piecewise-linear trend factor at time ``t`` [s] (1 when there are no knots)."""
    m = trend_t.shape[0]
    if m == 0:
        return 1.0
    if t <= trend_t[0]:
        return trend_f[0]
    if t >= trend_t[m - 1]:
        return trend_f[m - 1]
    lo = 0
    hi = m - 1
    while hi - lo > 1:  # bisection
        mid = (lo + hi) // 2
        if trend_t[mid] <= t:
            lo = mid
        else:
            hi = mid
    a = (t - trend_t[lo]) / (trend_t[hi] - trend_t[lo])
    return trend_f[lo] + a * (trend_f[hi] - trend_f[lo])


@njit(cache=True, inline="always")
def _wrap(p: float, n: int, inv_n: float) -> tuple[int, int, float]:
    """Sample indices (i0, i1) and fraction of position ``p`` [samples] in a period ``n``."""
    if p < 0.0 or p >= n:  # wrap into [0, n): the records are periodic (rarely taken)
        p -= math.floor(p * inv_n) * n
    i0 = int(p)
    if i0 >= n:  # p rounded up to n
        i0 = n - 1
    fr = p - i0
    i1 = i0 + 1
    if i1 == n:
        i1 = 0
    return i0, i1, fr


@njit(cache=True, _nrt=False)
def _sample(prof: np.ndarray, grid: np.ndarray, table: np.ndarray, inv_adv: np.ndarray,
            G: np.ndarray, B: np.ndarray, t: float, f: float, x: float, y: float,
            z: float) -> tuple[float, float, float]:
    """One point: the loop body of :func:`sample_points` (kept identical; tested)."""
    if not (abs(x) < FINITE_LIMIT and abs(y) < FINITE_LIMIT and abs(z) < FINITE_LIMIT
            and abs(t) < FINITE_LIMIT):  # NaN or inf: NaN out, never an index from it
        return (math.nan, math.nan, math.nan)
    U_g = prof[0]
    h_g = prof[1]
    c = prof[3]
    s = prof[4]
    if z <= 0.0:
        U = 0.0
    elif z >= h_g:
        U = U_g
    elif z < grid[3]:
        U = U_g * (z / h_g) ** prof[2]
    else:
        r = z * (1.0 / grid[2])
        j = int(r)
        r -= j
        U = table[j] + r * (table[j + 1] - table[j])
    gu = 0.0
    gv = 0.0
    gw = 0.0
    K = G.shape[0]
    if K > 0:
        n = G.shape[1]
        inv_n = 1.0 / n
        inv_dt = 1.0 / grid[1]
        sx = x * c + y * s
        q = z * (1.0 / grid[0])
        if q <= 0.0:
            q = 0.0
        k0 = int(q)
        a = q - k0
        if k0 >= K - 1:
            k0 = K - 2
            a = 1.0
        k1 = k0 + 1
        t_off = t + grid[4]
        i0, i1, fr = _wrap((t_off - sx * inv_adv[k0]) * inv_dt, n, inv_n)
        j0, j1, fs = _wrap((t_off - sx * inv_adv[k1]) * inv_dt, n, inv_n)
        b0 = (1.0 - a) * (1.0 - fr)
        b1 = (1.0 - a) * fr
        c0 = a * (1.0 - fs)
        c1 = a * fs
        m = 4.0 * a * (1.0 - a)
        gu = (b0 * G[k0, i0, 0] + b1 * G[k0, i1, 0] + c0 * G[k1, j0, 0]
              + c1 * G[k1, j1, 0]) * (1.0 + m * B[k0, 0])
        gv = (b0 * G[k0, i0, 1] + b1 * G[k0, i1, 1] + c0 * G[k1, j0, 1]
              + c1 * G[k1, j1, 1]) * (1.0 + m * B[k0, 1])
        gw = (b0 * G[k0, i0, 2] + b1 * G[k0, i1, 2] + c0 * G[k1, j0, 2]
              + c1 * G[k1, j1, 2]) * (1.0 + m * B[k0, 2])
    along = f * U + gu
    return (along * c - gv * s, along * s + gv * c, gw)


@njit(cache=True, _nrt=False)
def sample_point(W: WindArrays, t: float, x: float, y: float,
                 z: float) -> tuple[float, float, float]:
    """Wind velocity at one point.

    Parameters
    ----------
    W : WindArrays
        The field (:attr:`lar_wind.field.WindField.arrays`).
    t : float
        Time [s].
    x, y, z : float
        World position [m] (X north, Y west, Z up).

    Returns
    -------
    (wx, wy, wz) : tuple of float
        Wind velocity in the world frame [m/s].
    """
    f = trend_factor(W.trend_t, W.trend_f, t)
    return _sample(W.profile, W.grid, W.mean_table, W.inv_advection, W.gusts, W.boost,
                   t, f, x, y, z)


@njit(cache=True, _nrt=False)
def sample_points(W: WindArrays, t: float, pts: np.ndarray, out: np.ndarray) -> None:
    """Wind velocity at many points, written into ``out``.

    Parameters
    ----------
    W : WindArrays
        The field.
    t : float
        Time [s].
    pts : ndarray, shape (n, 3)
        World positions [m] (float64).
    out : ndarray, shape (n, 3)
        Filled with the wind velocity [m/s] in the world frame; NaN for a point (or
        time) that is NaN, infinite or beyond ``FINITE_LIMIT``, so a diverging state
        never turns into an out-of-range read.
    """
    # The body of _sample, written out: a call passing arrays costs more than the lookup.
    f = trend_factor(W.trend_t, W.trend_f, t)
    prof = W.profile
    grid = W.grid
    table = W.mean_table
    inv_adv = W.inv_advection
    G = W.gusts
    B = W.boost
    U_g = prof[0]
    h_g = prof[1]
    gam = prof[2]
    c = prof[3]
    s = prof[4]
    inv_dh = 1.0 / grid[2]
    h_exact = grid[3]
    K = G.shape[0]
    n = G.shape[1]
    inv_n = 1.0 / n
    inv_dz = 1.0 / grid[0]
    inv_dt = 1.0 / grid[1]
    t_off = t + grid[4]
    t_ok = abs(t) < FINITE_LIMIT
    for i in range(pts.shape[0]):
        x = pts[i, 0]
        y = pts[i, 1]
        z = pts[i, 2]
        if not (t_ok and abs(x) < FINITE_LIMIT and abs(y) < FINITE_LIMIT
                and abs(z) < FINITE_LIMIT):  # NaN or inf: NaN out, never an index from it
            out[i, 0] = math.nan
            out[i, 1] = math.nan
            out[i, 2] = math.nan
            continue
        if z <= 0.0:
            U = 0.0
        elif z >= h_g:
            U = U_g
        elif z < h_exact:
            U = U_g * (z / h_g) ** gam
        else:
            r = z * inv_dh
            j = int(r)
            r -= j
            U = table[j] + r * (table[j + 1] - table[j])
        gu = 0.0
        gv = 0.0
        gw = 0.0
        if K > 0:
            sx = x * c + y * s
            q = z * inv_dz
            if q <= 0.0:
                q = 0.0
            k0 = int(q)
            a = q - k0
            if k0 >= K - 1:
                k0 = K - 2
                a = 1.0
            k1 = k0 + 1
            i0, i1, fr = _wrap((t_off - sx * inv_adv[k0]) * inv_dt, n, inv_n)
            j0, j1, fs = _wrap((t_off - sx * inv_adv[k1]) * inv_dt, n, inv_n)
            b0 = (1.0 - a) * (1.0 - fr)
            b1 = (1.0 - a) * fr
            c0 = a * (1.0 - fs)
            c1 = a * fs
            m = 4.0 * a * (1.0 - a)
            gu = (b0 * G[k0, i0, 0] + b1 * G[k0, i1, 0] + c0 * G[k1, j0, 0]
                  + c1 * G[k1, j1, 0]) * (1.0 + m * B[k0, 0])
            gv = (b0 * G[k0, i0, 1] + b1 * G[k0, i1, 1] + c0 * G[k1, j0, 1]
                  + c1 * G[k1, j1, 1]) * (1.0 + m * B[k0, 1])
            gw = (b0 * G[k0, i0, 2] + b1 * G[k0, i1, 2] + c0 * G[k1, j0, 2]
                  + c1 * G[k1, j1, 2]) * (1.0 + m * B[k0, 2])
        along = f * U + gu
        out[i, 0] = along * c - gv * s
        out[i, 1] = along * s + gv * c
        out[i, 2] = gw


@njit(cache=True)
def sample_series(W: WindArrays, times: np.ndarray, pts: np.ndarray, out: np.ndarray) -> None:
    """Wind at fixed points over many times: ``out[i] = sample_points(W, times[i], pts)``.

    Parameters
    ----------
    W : WindArrays
        The field.
    times : ndarray, shape (T,)
        Times [s].
    pts : ndarray, shape (n, 3)
        World positions [m].
    out : ndarray, shape (T, n, 3)
        Filled with the wind velocity [m/s].
    """
    for i in range(times.shape[0]):
        sample_points(W, times[i], pts, out[i])
