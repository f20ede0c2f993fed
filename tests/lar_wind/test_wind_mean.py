"""The NumPy mean wind (lar_wind.mean) against the compiled lookup (lar_wind.kernel) on
steady fields: same branches (ground, exact power law, table, above h_g, non-finite),
same trend factor. Round-off only: both read the same table with the same arithmetic."""

from __future__ import annotations

import numpy as np
import pytest

from lar_wind import WindSpec, build_wind_field
from lar_wind.kernel import sample_points, trend_factor
from lar_wind.mean import mean_velocity
from lar_wind.mean import trend_factor as trend_factor_np

TREND = ((0.0, 1.0), (30.0, 1.2), (60.0, 0.7), (200.0, 0.9))


@pytest.fixture(params=[(), TREND], ids=["no_trend", "trend"])
def field(request):
    spec = WindSpec(speed=8.0, reference_height=10.0, direction=0.7, gamma=0.3,
                    boundary_layer_height=500.0, turbulence_intensity=0.0,
                    trend=request.param)
    return build_wind_field(spec, duration=300.0)


def _points(rng: np.random.Generator) -> np.ndarray:
    z = np.concatenate([[-5.0, 0.0, 1e-3, 5.0, 19.0, 19.6, 250.0, 499.9, 500.0, 800.0],
                        rng.uniform(-10.0, 600.0, 400)])
    pts = np.column_stack([rng.uniform(-400, 400, len(z)), rng.uniform(-400, 400, len(z)), z])
    return np.vstack([pts, [[np.nan, 0.0, 100.0], [0.0, np.inf, 100.0], [0.0, 0.0, 2e12]]])


@pytest.mark.parametrize("t", [-3.0, 0.0, 12.5, 30.0, 47.0, 150.0, 500.0])
def test_numpy_mean_matches_the_kernel(field, t) -> None:
    pts = _points(np.random.default_rng(4))
    ref = np.empty_like(pts)
    sample_points(field.arrays, t, pts, ref)
    got = mean_velocity(field.arrays, t, pts)
    assert np.array_equal(np.isnan(got), np.isnan(ref))
    assert np.isnan(got[-3:]).all()  # the non-finite and the too-far points
    ok = ~np.isnan(ref)
    assert np.max(np.abs(ref[ok])) > 5.0  # the comparison is not trivial
    np.testing.assert_allclose(got[ok], ref[ok], rtol=1e-14, atol=1e-14)
    np.testing.assert_allclose(field.mean_velocity(pts[:-3], t=t), ref[:-3],
                               rtol=1e-14, atol=1e-14)


def test_trend_factor_matches_the_kernel(field) -> None:
    A = field.arrays
    for t in np.linspace(-10.0, 250.0, 53):
        assert trend_factor_np(A.trend_t, A.trend_f, t) == pytest.approx(
            trend_factor(A.trend_t, A.trend_f, t), rel=1e-15, abs=1e-15)


def test_mean_velocity_without_time_has_no_trend() -> None:
    spec = WindSpec(speed=8.0, reference_height=10.0, direction=0.0, gamma=0.3,
                    boundary_layer_height=500.0, turbulence_intensity=0.0, trend=TREND)
    f = build_wind_field(spec, duration=300.0)
    pt = np.array([[0.0, 0.0, 10.0]])
    assert f.mean_velocity(pt)[0, 0] == pytest.approx(8.0, rel=1e-9)
    assert f.mean_velocity(pt, t=30.0)[0, 0] == pytest.approx(1.2 * 8.0, rel=1e-9)
