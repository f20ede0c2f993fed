"""A flight record made from a simulated run's histories."""

from __future__ import annotations

import numpy as np
import pytest

from lar_sim_node.io.flight import (
    FlightDataError,
)


def test_flight_from_run_histories_samples_at_the_control_instants() -> None:
    from lar_sim_node.io.flight import flight_from_histories

    t = 0.001 * np.arange(1, 501)  # 1 kHz plant rows, end of each step
    k = t.size
    h = {
        "t": t,
        "platform_position": np.column_stack([t, 2 * t, 175.0 + 0 * t]),
        "aerostat_position": np.column_stack([t, 0 * t, 330.0 + 0 * t]),
        "tether_tension_top": np.column_stack([1000 + t, 1100 + t, 1200 + t]),
        "leash_tension": 3000 + t,
        "wind_platform": np.tile([0.0, 4.0, 0.5], (k, 1)),
        "control_t": np.array([0.1, 0.2, 0.3, 0.4]),
        "gps_platform": np.array([[0.1, 0.2, 175.0]] * 4) + 0.001,
        "gps_aerostat": np.array([[0.0, 0.0, 330.0]] * 4),
        "measured_payout": np.zeros((4, 3)),
    }
    rec = flight_from_histories(h, metadata={"synthetic": "true", "seed": "3"})
    np.testing.assert_array_equal(rec.t, [0.1, 0.2, 0.3, 0.4])
    np.testing.assert_allclose(rec.tether_tension[:, 0], 1000 + rec.t)  # row at t, not after
    np.testing.assert_allclose(rec.leash_tension, 3000 + rec.t)
    np.testing.assert_allclose(rec.platform_position, h["gps_platform"])  # GPS by default
    np.testing.assert_allclose(rec.wind_speed, 4.0)
    np.testing.assert_allclose(np.rad2deg(rec.wind_direction), 90.0)  # blowing toward +Y
    np.testing.assert_allclose(rec.wind_velocity(), np.tile([0.0, 4.0, 0.5], (4, 1)), atol=1e-12)
    truth = flight_from_histories(h, use_truth=True)
    np.testing.assert_allclose(truth.platform_position[:, 1], 2 * rec.t)
    assert rec.metadata == {"synthetic": "true", "seed": "3"}
    with pytest.raises(FlightDataError, match="no controller rows"):
        flight_from_histories({**h, "control_t": np.zeros(0)})
