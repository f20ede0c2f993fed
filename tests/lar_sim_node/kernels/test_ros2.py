"""The ROS2 Rosenbrock-W loop (lar_sim_node.kernels.ros2): its structure and behaviour."""

from __future__ import annotations

import numpy as np
import pytest

from lar_msgs.errors import UserError
from lar_sim_node.config.loader import load_scenario
from lar_sim_node.errors import NumericalInstabilityError
from lar_sim_node.kernels.ros2 import tree_order
from lar_sim_node.plant import Plant


def test_tree_order_eliminates_children_before_parents_and_rejects_loops() -> None:
    # free nodes 0..4: a chain 0-1-2 above the anchor 5, node 4 hanging from node 1, and
    # node 3 joined to none of them (a second tree)
    EI = np.array([[5, 0, 0], [0, 1, -1], [1, 2, -1], [4, 1, -1]])
    order, parent, pel = tree_order(EI, 5)
    assert sorted(order) == [0, 1, 2, 3, 4]
    pos = {int(n): i for i, n in enumerate(order)}
    for i in range(5):
        if parent[i] >= 0:
            assert pos[i] < pos[int(parent[i])]
            a, b = EI[pel[i], :2]
            assert {int(a), int(b)} == {i, int(parent[i])}
    assert (parent < 0).sum() == 2
    with pytest.raises(ValueError, match="tree"):
        tree_order(np.array([[0, 1, -1], [1, 2, -1], [2, 0, -1]]), 3)


def _pair(overrides: list[str], seconds: float) -> tuple:
    a = Plant(load_scenario("symmetric", overrides), duration=seconds + 2)
    b = Plant(load_scenario("symmetric", [*overrides, "simulation.integrator=ros2"]),
              wind=a.wind, static=a.equilibrium)
    return a, b


def test_rows_are_exact_1ms_and_grouping_does_not_change_the_result() -> None:
    _, b = _pair([], 1.0)
    c = Plant(b.scenario, wind=b.wind, static=b.equilibrium)
    # a payout speed that changes every 2 ms drive tick, as the winch rows do
    rate = np.zeros((100, 3))
    rate[:, 1] = np.repeat(0.01 * np.arange(50) / 50, 2)
    u = np.cumsum(rate * 0.001, axis=0) - rate * 0.001
    ob = b.advance(u, rate)
    oc = [c.advance(u[:30], rate[:30]), c.advance(u[30:], rate[30:])]
    assert np.allclose(ob.t, 0.001 * np.arange(1, 101), atol=1e-12, rtol=0)
    # macro steps end every 10 rows (substeps > 0 there, 0 inside)
    assert np.array_equal(np.flatnonzero(ob.substeps), np.arange(9, 100, 10))
    # windows that start on the 10 ms grid give the same numbers bit for bit
    for key in ("platform_position", "tether_tension_bottom", "aerostat_euler"):
        joined = np.concatenate([getattr(o, key) for o in oc])
        assert np.array_equal(joined, getattr(ob, key)), key


def test_payout_ramp_moves_the_platform_like_rk4() -> None:
    a, b = _pair(["aerostat.model=prescribed"], 2.0)
    n = 2000
    rate = np.zeros((n, 3))
    # winch 1 accelerates at the drives' 5 m/s² limit to 0.2 m/s and pays out
    rate[:, 0] = np.minimum(0.2, 5.0 * 0.001 * np.arange(n))
    u = np.cumsum(rate * 0.001, axis=0) - rate * 0.001
    oa, ob = a.advance(u, rate), b.advance(u, rate)
    moved = np.linalg.norm(oa.platform_position[-1] - oa.platform_position[0])
    assert moved > 0.05  # the test can see a difference
    assert np.abs(oa.platform_position - ob.platform_position).max() < 1e-4 * moved
    # the bottom tension (its damper sees the payout speed, eq. 3.25) within 0.3 % of
    # its level on every 1 ms row
    dT = np.abs(oa.tether_tension_bottom - ob.tether_tension_bottom).max()
    assert dT < 3e-3 * oa.tether_tension_bottom.mean()


def test_bad_step_is_a_config_error() -> None:
    with pytest.raises(UserError, match="integrator_step_s"):
        load_scenario("symmetric", ["simulation.integrator=ros2",
                                    "simulation.integrator_step_s=0.004"])
    with pytest.raises(UserError, match="integrator"):
        load_scenario("symmetric", ["simulation.integrator=euler"])


def test_a_violent_start_splits_the_step_and_a_broken_state_raises() -> None:
    a, b = _pair(["aerostat.model=prescribed"], 1.0)
    x = a.equilibrium.state.copy()
    x[6 * a.system.platform_node + 5] += 0.05  # platform 5 cm up: a tension shock
    a.set_state(x, 0.0)
    b.set_state(x, 0.0)
    z = np.zeros((100, 3))
    oa, ob = a.advance(z, z), b.advance(z, z)
    # the error check split the first 10 ms step (the 1 ms axial transient) and no later one
    assert ob.substeps[9] > 1 and ob.substeps[99] == 1
    assert np.abs(oa.platform_position - ob.platform_position).max() < 1e-4
    x[3] = np.nan
    b.set_state(x, 0.0)
    with pytest.raises(NumericalInstabilityError, match="non-finite state"):
        b.advance(z, z)
