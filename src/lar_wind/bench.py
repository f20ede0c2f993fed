"""Micro-benchmark of the compiled wind lookup, printed by ``lar bench``.

:func:`kernel_cost_us` times :func:`lar_wind.kernel.sample_points` inside a compiled
loop, as the plant calls it: one call per 1 ms step for ``n_points`` points spread over
the rig (three 250 m tethers, platform, leash and aerostat up to ~340 m), on a
turbulent field. Timed in CPU time of the calling thread (``time.thread_time``), best
of several repeats, so the figure measures the lookup, not the other processes
sharing the machine.
"""

from __future__ import annotations

import time

import numpy as np
from numba import njit

from lar_wind.field import WindField, build_wind_field
from lar_wind.kernel import WindArrays, sample_points
from lar_wind.spec import WindSpec

__all__ = ["kernel_cost_us", "rig_points"]


@njit(cache=True)
def _loop(W: WindArrays, pts: np.ndarray, out: np.ndarray, n_calls: int, dt: float) -> float:
    acc = 0.0
    for i in range(n_calls):
        sample_points(W, i * dt, pts, out)
        acc += out[0, 0]
    return acc


def rig_points(n_points: int = 40, seed: int = 0) -> np.ndarray:
    """``n_points`` world positions [m] on straight tethers from a 250 m winch circle to a
    platform at 175 m, then up the leash to the aerostat at ~340 m, shape (n, 3)."""
    rng = np.random.default_rng(seed)
    n_up = max(n_points // 6, 1)
    n_teth = n_points - n_up
    bearing = rng.integers(0, 3, n_teth) * 2.0 * np.pi / 3.0
    s = rng.uniform(0.0, 1.0, n_teth)
    tethers = np.column_stack([250.0 * (1 - s) * np.cos(bearing),
                               250.0 * (1 - s) * np.sin(bearing), 175.0 * s])
    z = np.linspace(175.0, 340.0, n_up)
    leash = np.column_stack([-0.1 * (z - 175.0), np.zeros(n_up), z])
    return np.ascontiguousarray(np.vstack([tethers, leash]))


def kernel_cost_us(n_points: int = 40, *, n_calls: int = 20000, repeats: int = 5,
                   field: WindField | None = None) -> float:
    """Cost of one :func:`~lar_wind.kernel.sample_points` call [µs] for ``n_points`` points.

    Parameters
    ----------
    n_points : int
        Query points per call (the plant has ~40: tether nodes, platform, leash, aerostat).
    n_calls : int
        Calls per timed repeat (consecutive 1 ms steps).
    repeats : int
        Timed repeats; the minimum is returned.
    field : WindField, optional
        Field to query; default a turbulent one (5 m/s at 175 m, intensity 0.14).

    Returns
    -------
    float
        Microseconds per call (best repeat).
    """
    if field is None:
        spec = WindSpec(speed=5.0, reference_height=175.0, direction=np.pi,
                        turbulence_intensity=0.14)
        field = build_wind_field(spec, duration=60.0, rng=np.random.default_rng(0))
    pts = rig_points(n_points)
    out = np.empty_like(pts)
    _loop(field.arrays, pts, out, 10, 1e-3)  # compile (or load from cache) and warm up
    best = float("inf")
    for _ in range(repeats):
        t0 = time.thread_time()
        _loop(field.arrays, pts, out, n_calls, 1e-3)
        best = min(best, time.thread_time() - t0)
    return best / n_calls * 1e6
