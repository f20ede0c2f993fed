"""model/platform.py: sphere drag (eq. 3.22) and the platform's own loads."""

from __future__ import annotations

import numpy as np
import pytest

from lar_sim_node.model.environment import Environment
from lar_sim_node.model.platform import platform_forces, sphere_drag
from lar_sim_node.model.scenario import PlatformParams


def test_sphere_drag_value_direction_and_square_law() -> None:
    A, cd, rho = np.pi * 0.8**2 / 4, 0.3, 1.2
    v = np.array([3.0, 4.0, 0.0])
    D = sphere_drag(v, A, cd, rho)
    assert np.linalg.norm(D) == pytest.approx(0.5 * rho * A * 25.0 * cd, rel=1e-14)
    np.testing.assert_allclose(D / np.linalg.norm(D), -v / 5.0, rtol=1e-14)
    np.testing.assert_allclose(sphere_drag(2 * v, A, cd, rho), 4 * D, rtol=1e-14)
    np.testing.assert_array_equal(sphere_drag(np.zeros(3), A, cd, rho), np.zeros(3))


def test_platform_at_rest_in_still_air_feels_its_weight(scenario) -> None:
    sc = scenario("symmetric")
    assert sc.platform.mass == 17.9  # section 3.4
    F = platform_forces(np.zeros(3), np.zeros(3), sc.platform, sc.environment)
    np.testing.assert_array_equal(F, [0.0, 0.0, -17.9 * sc.environment.g])


def test_platform_moving_with_the_wind_has_no_drag() -> None:
    p = PlatformParams(mass=2.0, diameter=0.8, drag_coefficient=0.3)
    env = Environment(g=10.0)
    u = np.array([5.0, -2.0, 0.5])
    np.testing.assert_allclose(platform_forces(u, u, p, env), [0.0, 0.0, -20.0], atol=1e-15)
