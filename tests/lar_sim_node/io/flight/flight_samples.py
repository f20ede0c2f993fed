"""A seeded flight record shared by the flight tests."""

from __future__ import annotations

import numpy as np

from lar_sim_node.io.flight import FlightRecord


def synthetic_record(k: int = 50, n: int = 3, seed: int = 4) -> FlightRecord:
    rng = np.random.default_rng(seed)
    t = 0.1 * np.arange(k) + 12.3
    return FlightRecord(
        t=t,
        platform_position=np.array([0.1, -0.2, 175.0]) + 0.05 * rng.standard_normal((k, 3)),
        aerostat_position=np.array([20.0, 3.0, 330.0]) + 0.5 * rng.standard_normal((k, 3)),
        tether_tension=1400.0 + 40.0 * rng.standard_normal((k, n)),
        leash_tension=3000.0 + 100.0 * rng.standard_normal(k),
        wind_speed=np.abs(4.0 + rng.standard_normal(k)),
        wind_direction=np.deg2rad(185.0 + 5.0 * rng.standard_normal(k)),
        payout=0.01 * np.cumsum(rng.standard_normal((k, n)), axis=0),
        metadata={"synthetic": "true", "seed": str(seed)},
    )
