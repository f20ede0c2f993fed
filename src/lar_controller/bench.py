"""Micro-benchmarks of the controllers (used by ``lar bench design``)."""

from __future__ import annotations

import time

import numpy as np

from lar_controller.gains import GainSet
from lar_controller.interface import Controller, ControllerContext, Measurement
from lar_controller.laws.lqg import LqgController

__all__ = ["lqg_step_us", "median_update_us"]


def lqg_step_us(
    n_states: int = 177,
    n_meas: int = 6,
    n_u: int = 3,
    *,
    n_shaping: int = 4,
    repeats: int = 2000,
    seed: int = 0,
) -> float:
    """Median wall time of one :meth:`LqgController.update` [µs] at the reference size.

    The gain set holds random matrices of the reference shapes (``n_states`` augmented
    states + ``n_shaping`` shaping states; ``A_D`` scaled to spectral radius 0.95, so
    the estimate stays bounded); the timing covers the whole update (measurement
    vector, innovation, feedback, limits, prediction) as the node would call it.

    Parameters
    ----------
    n_states : int
        Winch-augmented states (177 for 3×10 tethers).
    n_meas : int
        Measurements (3 GPS coordinates + one payout per winch).
    n_u : int
        Winches.
    n_shaping : int, keyword-only
        Shaping-filter states (4 for Table 6.3).
    repeats : int, keyword-only
        Timed updates (the median is returned).
    seed : int, keyword-only
        Seed of the random matrices and measurements.
    """
    if n_meas != 3 + n_u:
        msg = f"lqg_step_us: n_meas must be 3 + n_u = {3 + n_u}, got {n_meas}"
        raise ValueError(msg)
    rng = np.random.default_rng(seed)
    n_e = n_states + n_shaping
    Ad = rng.standard_normal((n_e, n_e))
    Ad *= 0.95 / np.max(np.abs(np.linalg.eigvals(Ad)))
    winches = np.array([[200.0 * np.cos(a), 200.0 * np.sin(a), 0.0]
                        for a in 2.0 * np.pi * np.arange(n_u) / n_u])
    r_eq = np.array([0.0, 0.0, 175.0])
    gains = GainSet(
        controller="lqg", rate_hz=10.0, K=0.01 * rng.standard_normal((n_u, n_states)),
        Ad=Ad, Bd=0.01 * rng.standard_normal((n_e, n_u)),
        Cz=rng.standard_normal((n_meas, n_e)), M=0.01 * rng.standard_normal((n_e, n_meas)),
        P=np.eye(n_e), platform_position=r_eq, winch_positions=winches, n_aug=n_states,
    )
    c = LqgController()
    c.configure(ControllerContext(winches, r_eq, 10.0, 0.23, 5.0), {"gains": gains})

    def meas(k: int) -> Measurement:
        return Measurement(
            t=0.1 * k, platform_position=r_eq + 0.01 * rng.standard_normal(3),
            aerostat_position=np.full(3, np.nan), payout=0.01 * rng.standard_normal(n_meas - 3),
            payout_rate=np.zeros(n_meas - 3), tether_tension=np.zeros(n_u),
            leash_tension=0.0, leash_force=np.zeros(3))

    return median_update_us(c, [meas(k) for k in range(repeats)])


def median_update_us(controller: Controller, measurements: list[Measurement],
                     dt: float = 0.1) -> float:
    """Median wall time [µs] of ``controller.update`` over ``measurements`` (activated on
    the first), each step ``dt`` [s] apart."""
    controller.activate(measurements[0])
    times = np.empty(len(measurements))
    for k, m in enumerate(measurements):
        t0 = time.perf_counter()
        controller.update(m, dt)
        times[k] = time.perf_counter() - t0
    return float(np.median(times) * 1e6)
