"""GPS emulator: noise statistics by seed, timing and latency."""

from __future__ import annotations

import numpy as np
import pytest

from lar_sim_node.devices.gps import GpsEmulator, fix_lag
from lar_sim_node.errors import LarConfigError


def _run(seed: int, n: int = 4000, latency: float = 0.0) -> list:
    gps = GpsEmulator(np.random.default_rng(seed), latency=latency)
    truth_p, truth_a = np.array([1.0, 2.0, 175.0]), np.array([0.0, 0.0, 340.0])
    fixes = []
    for k in range(1, n * 10 + 1):  # truth at 100 Hz
        fixes += gps.push(k * 0.01, truth_p, truth_a)
    return fixes


def test_noise_statistics() -> None:
    fixes = _run(7)
    assert len(fixes) == 4000
    err = np.array([f.platform for f in fixes]) - [1.0, 2.0, 175.0]
    assert np.abs(err.mean(axis=0)).max() < 4 * 0.005 / np.sqrt(4000)
    np.testing.assert_allclose(err.std(axis=0), 0.005, rtol=0.05)
    ea = np.array([f.aerostat for f in fixes]) - [0.0, 0.0, 340.0]
    assert abs(np.corrcoef(err[:, 0], ea[:, 0])[0, 1]) < 0.06  # independent antennas


def test_same_seed_same_fixes_other_seed_differs() -> None:
    a, b, c = _run(3, 50), _run(3, 50), _run(4, 50)
    assert all(np.array_equal(x.platform, y.platform) for x, y in zip(a, b, strict=True))
    assert not np.array_equal(a[0].platform, c[0].platform)


def test_times_are_10hz_and_latency_delays_release() -> None:
    fixes = _run(1, 5)
    np.testing.assert_allclose([f.t for f in fixes], [0.1, 0.2, 0.3, 0.4, 0.5])
    gps = GpsEmulator(np.random.default_rng(0), latency=0.03)
    p = np.zeros(3)
    released = {round(k * 0.01, 2): [f.t for f in gps.push(k * 0.01, p, p)] for k in range(1, 25)}
    assert released[0.1] == [] and released[0.13] == [pytest.approx(0.1)]
    assert fix_lag(0.03, 10.0) == pytest.approx(0.1) and fix_lag(0.0, 10.0) == 0.0


def test_nan_aerostat_keeps_platform_stream() -> None:
    g1, g2 = GpsEmulator(np.random.default_rng(5)), GpsEmulator(np.random.default_rng(5))
    f1 = g1.push(0.1, np.zeros(3), np.full(3, np.nan))[0]
    f2 = g2.push(0.1, np.zeros(3), np.zeros(3))[0]
    assert np.array_equal(f1.platform, f2.platform) and np.isnan(f1.aerostat).all()


def test_bad_parameters() -> None:
    with pytest.raises(LarConfigError, match=r"gps: sigma must be >= 0 m, got -1.0"):
        GpsEmulator(np.random.default_rng(0), sigma=-1.0)
    with pytest.raises(LarConfigError, match=r"gps: latency must be >= 0 s, got -0.1"):
        GpsEmulator(np.random.default_rng(0), latency=-0.1)
