"""Mean wind profile (eq. 3.26) and the steady compiled lookup."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numba import njit

from lar_wind import (
    WindError,
    WindParameterError,
    WindSpec,
    build_wind_field,
    gradient_speed,
    mean_speed,
    sample_point,
    sample_points,
)

# (h [m], U_g [m/s], expected U [m/s]); h_g = 500 m, γ = 0.30: U = U_g (h/500)^0.3
PROFILE_TABLE = [
    (500.0, 10.0, 10.0),
    (250.0, 10.0, 8.122524),  # 0.5^0.3 = 0.8122524
    (175.0, 10.0, 7.298278),  # 0.35^0.3 = 0.7298278
    (50.0, 10.0, 5.011872),  # 0.1^0.3 = 0.5011872
    (10.0, 10.0, 3.092495),  # 0.02^0.3 = 0.3092495
    (0.0, 10.0, 0.0),
    (-3.0, 10.0, 0.0),  # below ground: clipped to 0
    (800.0, 10.0, 10.0),  # above the boundary layer: U_g
]


@pytest.mark.parametrize(("h", "U_g", "expected"), PROFILE_TABLE)
def test_mean_speed_table(h: float, U_g: float, expected: float) -> None:
    assert mean_speed(h, U_g) == pytest.approx(expected, rel=1e-6, abs=1e-12)


def test_mean_speed_arrays_in_arrays_out() -> None:
    h = np.array([[0.0, 50.0], [250.0, 500.0]])
    U = mean_speed(h, 10.0)
    assert isinstance(U, np.ndarray) and U.shape == (2, 2)
    np.testing.assert_allclose(U, [[0.0, 5.011872], [8.122524, 10.0]], rtol=1e-6)


def test_gradient_speed_inverts_profile() -> None:
    assert gradient_speed(8.0, 175.0) == pytest.approx(10.961490, rel=1e-6)
    assert mean_speed(175.0, gradient_speed(8.0, 175.0)) == pytest.approx(8.0, rel=1e-12)
    assert gradient_speed(8.0, 700.0) == 8.0  # above h_g the speed is U_g


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"U_ref": 8.0, "h_ref": -5.0}, r"reference_height must be > 0 m, got -5.0"),
        ({"U_ref": -1.0, "h_ref": 175.0}, r"speed must be >= 0 m/s, got -1.0"),
        ({"U_ref": 8.0, "h_ref": 175.0, "h_g": 0.0}, r"boundary_layer_height must be > 0 m"),
        ({"U_ref": 8.0, "h_ref": 175.0, "gamma": 1.5}, r"gamma .* must be in \[0, 1\], got 1.5"),
        ({"U_ref": math.nan, "h_ref": 175.0}, r"speed must be finite, got nan"),
    ],
)
def test_gradient_speed_bad_parameters(kwargs: dict[str, float], match: str) -> None:
    with pytest.raises(WindParameterError, match=match):
        gradient_speed(**kwargs)


def test_mean_speed_rejects_non_finite_height() -> None:
    with pytest.raises(WindParameterError, match="heights must be finite"):
        mean_speed([10.0, math.inf], 10.0)


def _steady(direction: float = math.pi, trend: tuple[tuple[float, float], ...] = ()):
    return build_wind_field(WindSpec(speed=8.0, reference_height=175.0, direction=direction,
                                     trend=trend))


def test_steady_field_matches_profile_and_direction() -> None:
    # θ_w = 30°: the wind blows toward (cos 30°, sin 30°) in the X-north/Y-west frame
    field = _steady(direction=math.radians(30.0))
    assert field.steady
    h = np.linspace(-2.0, 650.0, 4001)
    pts = np.column_stack([np.full_like(h, 37.0), np.full_like(h, -12.0), h])
    w = field.sample(12.3, pts)
    U = mean_speed(h, gradient_speed(8.0, 175.0))
    # the kernel tabulates U(h) above ~20 m: relative error < 1e-6
    np.testing.assert_allclose(w[:, 0], U * math.cos(math.radians(30.0)), rtol=1e-6, atol=1e-12)
    np.testing.assert_allclose(w[:, 1], U * math.sin(math.radians(30.0)), rtol=1e-6, atol=1e-12)
    assert np.all(w[:, 2] == 0.0)
    assert _steady().sample(0.0, [0.0, 0.0, 175.0])[0, 0] == pytest.approx(-8.0, rel=1e-6)


def test_trend_scales_mean_piecewise_linearly() -> None:
    field = _steady(trend=((10.0, 1.0), (20.0, 2.0)))
    p = [0.0, 0.0, 175.0]
    for t, factor in [(0.0, 1.0), (15.0, 1.5), (20.0, 2.0), (99.0, 2.0)]:
        assert field.sample(t, p)[0, 0] == pytest.approx(-8.0 * factor, rel=1e-6)
    # mean_velocity ignores the trend unless a time is given
    assert field.mean_velocity(p)[0, 0] == pytest.approx(-8.0, rel=1e-6)
    assert field.mean_velocity(p, t=15.0)[0, 0] == pytest.approx(-12.0, rel=1e-6)


@njit
def _from_compiled(W, t, pts):
    out = np.empty_like(pts)
    sample_points(W, t, pts, out)
    wx, wy, wz = sample_point(W, t, pts[0, 0], pts[0, 1], pts[0, 2])
    return out, wx, wy, wz


def test_kernel_callable_from_njit() -> None:
    field = _steady(direction=0.4)
    pts = np.array([[1.0, 2.0, 100.0], [3.0, 4.0, 5.0]])
    out, wx, wy, wz = _from_compiled(field.arrays, 1.0, pts)
    np.testing.assert_array_equal(out, field.sample(1.0, pts))
    assert (wx, wy, wz) == tuple(out[0])


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"reference_height": -10.0}, r"reference_height must be > 0 m, got -10.0"),
        ({"speed": 0.0, "turbulence_intensity": 0.1},
         r"turbulence_intensity must be 0 in still air \(speed 0 m/s.*got 0.1"),
        ({"turbulence_intensity": -0.1}, r"turbulence_intensity must be >= 0, got -0.1"),
        ({"direction": math.nan}, r"direction must be finite, got nan"),
        ({"speed": math.inf}, r"speed must be finite, got inf"),
        ({"trend": ((0.0, 1.0), (0.0, 2.0))}, r"trend knot times must increase strictly"),
        ({"trend": ((0.0, -1.0),)}, r"trend factors must be >= 0"),
        ({"trend": ((0.0, 1.0, 3.0),)}, r"trend must be a sequence of \(t_s, factor\) pairs"),
        ({"vertical_ratio": math.inf}, r"vertical_ratio must be finite and >= 0, got inf"),
        ({"lateral_ratio": -1.0}, r"lateral_ratio must be finite and >= 0, got -1.0"),
        ({"spectrum": "kaimal"}, r"unknown spectrum 'kaimal' \(known: von_karman\)"),
    ],
)
def test_build_bad_parameters(kwargs: dict[str, object], match: str) -> None:
    base: dict[str, object] = {"speed": 8.0, "reference_height": 175.0, "direction": 0.0}
    base.update(kwargs)
    spectrum = base.pop("spectrum", "von_karman")
    with pytest.raises(WindError, match=match):
        build_wind_field(WindSpec(**base), spectrum=spectrum)  # type: ignore[arg-type]


def test_lar_wind_imports_neither_rclpy_nor_lar_sim_node() -> None:
    import subprocess
    import sys

    code = ("import sys, lar_wind, lar_wind.fit, lar_wind.bench, lar_wind.turbulence, "
            "lar_wind.statistics, lar_wind.spectra; "
            "print(sorted(m for m in sys.modules if m.split('.')[0] in "
            "('rclpy', 'lar_sim_node', 'lar_controller')))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, timeout=120)
    assert out.stdout.strip() == "[]"


def test_bench_helper_reports_a_cost() -> None:
    from lar_wind.bench import kernel_cost_us, rig_points

    pts = rig_points(40)
    assert pts.shape == (40, 3) and pts[:, 2].min() >= 0.0 and pts[:, 2].max() == 340.0
    cost = kernel_cost_us(40, n_calls=200, repeats=1, field=_steady())
    assert 0.0 < cost < 1e4  # a figure, not a timing assertion (see `lar bench`)
