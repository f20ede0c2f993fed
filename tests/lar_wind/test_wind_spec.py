"""The wind specification: one frozen record, validated once, taken as is by the builders."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from lar_msgs.errors import UserError
from lar_wind import WindParameterError, WindSpec, build_wind_field, gradient_speed, mean_speed
from lar_wind.statistics import turbulence_sigmas
from lar_wind.turbulence import generate_gusts


def test_fields_are_normalised_to_floats_and_tuples() -> None:
    spec = WindSpec(speed=5, reference_height=175, trend=[[0, 1], [30, 1.2]])  # type: ignore[arg-type]
    assert type(spec.speed) is float and type(spec.reference_height) is float
    assert spec.trend == ((0.0, 1.0), (30.0, 1.2))
    assert all(type(v) is float for knot in spec.trend for v in knot)
    with pytest.raises(dataclasses.FrozenInstanceError):
        spec.speed = 3.0  # type: ignore[misc]


@pytest.mark.parametrize(
    ("kwargs", "parameter", "reason"),
    [
        ({"speed": -1.0}, "speed", "must be >= 0 m/s, got -1.0"),
        ({"reference_height": 0.0}, "reference_height", "must be > 0 m, got 0.0"),
        ({"boundary_layer_height": -1.0}, "boundary_layer_height", "must be > 0 m, got -1.0"),
        ({"gamma": 1.5}, "gamma", "(power-law exponent) must be in [0, 1], got 1.5"),
        ({"direction": math.inf}, "direction", "must be finite, got inf"),
        ({"speed": "fast"}, "speed", "must be a number, got 'fast'"),
        ({"turbulence_intensity": 0.1}, "turbulence_intensity",
         "must be 0 in still air (speed 0 m/s; sigma_u = TI * U), got 0.1"),
        ({"speed": 5.0, "vertical_ratio": -0.5}, "vertical_ratio",
         "must be finite and >= 0, got -0.5"),
        ({"trend": ((10.0, 1.0), (5.0, 1.0))}, "trend",
         "knot times must increase strictly, got [10.0, 5.0]"),
    ],
)
def test_bad_values_name_the_field_and_the_value(kwargs: dict[str, object], parameter: str,
                                                 reason: str) -> None:
    with pytest.raises(WindParameterError) as info:
        WindSpec(**kwargs)  # type: ignore[arg-type]
    assert info.value.parameter == parameter and info.value.reason == reason
    assert str(info.value) == f"wind: {parameter} {reason}"
    assert isinstance(info.value, UserError) and isinstance(info.value, ValueError)


def test_derived_values_are_the_profile_functions() -> None:
    spec = WindSpec(speed=8.0, reference_height=175.0, gamma=0.25, boundary_layer_height=400.0,
                    turbulence_intensity=0.1, lateral_ratio=1.0)
    assert spec.gradient_speed == gradient_speed(8.0, 175.0, 400.0, 0.25)
    assert spec.mean_speed(175.0) == pytest.approx(8.0, rel=1e-12)
    h = np.array([50.0, 175.0, 300.0])
    U = np.asarray(mean_speed(h, spec.gradient_speed, 400.0, 0.25))
    np.testing.assert_array_equal(
        spec.sigmas(h, U), turbulence_sigmas(h, U, turbulence_intensity=0.1,
                                             reference_height=175.0, h_g=400.0,
                                             lateral_ratio=1.0))
    assert spec.sigmas(h, U)[1, 0] == pytest.approx(0.1 * 8.0, rel=1e-12)  # σ_u = TI U at h_ref


def test_without_turbulence_keeps_the_mean_wind() -> None:
    spec = WindSpec(speed=6.0, reference_height=175.0, direction=2.0, turbulence_intensity=0.1,
                    trend=((0.0, 1.0), (60.0, 1.3)))
    calm = spec.without_turbulence()
    assert calm.steady and not spec.steady
    assert dataclasses.replace(calm, turbulence_intensity=0.1) == spec
    pts = np.array([[0.0, 0.0, 175.0], [10.0, 5.0, 300.0]])
    turbulent, steady = build_wind_field(spec, duration=30.0), build_wind_field(calm)
    for t in (None, 0.0, 45.0):
        np.testing.assert_array_equal(turbulent.mean_velocity(pts, t=t),
                                      steady.mean_velocity(pts, t=t))
    assert steady.steady and steady.metadata["speed"] == 6.0


def test_gusts_need_a_turbulent_spec() -> None:
    with pytest.raises(WindParameterError, match=r"gusts need turbulence_intensity > 0"):
        generate_gusts(WindSpec(speed=5.0), rng=np.random.default_rng(0), duration=10.0)
