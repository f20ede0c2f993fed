"""The in-process multi-rate loop: timing contract, determinism, controller effect."""

from __future__ import annotations

import numpy as np
import pytest

from lar_sim_node.config.loader import load_scenario
from lar_sim_node.errors import LarConfigError
from lar_sim_node.sim.loop import controller_params, loop_timing, run_in_process

STEADY = ["wind.turbulence_intensity=0.0"]


@pytest.fixture(scope="module")
def scenario():  # type: ignore[no-untyped-def]
    return load_scenario("symmetric", STEADY)


def test_timing_counts(scenario) -> None:  # type: ignore[no-untyped-def]
    tm = loop_timing(scenario, 2.0)
    assert (tm.steps_per_tick, tm.ticks_per_period, tm.steps_per_period) == (2, 50, 100)
    assert tm.n_periods == 20
    with pytest.raises(LarConfigError, match=r"duration must be > 0 s, got -1.0"):
        loop_timing(scenario, -1.0)


def test_controller_params_only_for_same_controller(scenario) -> None:  # type: ignore[no-untyped-def]
    assert controller_params(scenario, "pid") == {"kp": 0.3, "ki": 0.05, "kd": 0.05}
    assert controller_params(scenario, "none") == {}
    assert controller_params(scenario, "pid", {"kp": 1.0})["kp"] == 1.0


def test_deterministic_and_drive_rows_follow_commands(scenario) -> None:  # type: ignore[no-untyped-def]
    a = run_in_process(scenario, duration=0.5, seed=3)
    b = run_in_process(scenario, duration=0.5, seed=3)
    for k, v in a.histories.items():
        np.testing.assert_array_equal(v, b.histories[k], err_msg=k)
    h = a.histories
    assert h["t"].shape == (500,) and h["commands"].shape == (4, 3)
    # freewheel: before the first controller tick (0.1 s) + one drive tick the drives rest
    assert np.all(h["payout_rate"][:102] == 0.0)
    # the command of tick t_m applies from t_m + 2 ms: rows 100, 101 still rest
    assert np.any(h["payout_rate"][102:110] != 0.0) or np.all(h["commands"][0] == 0.0)
    assert np.all(np.abs(h["payout_rate"]) <= scenario.winch.max_speed + 1e-12)


def test_other_seed_other_gps(scenario) -> None:  # type: ignore[no-untyped-def]
    a = run_in_process(scenario, duration=0.3, seed=1, controller="none")
    b = run_in_process(scenario, duration=0.3, seed=2, controller="none")
    assert not np.array_equal(a.histories["gps_platform"], b.histories["gps_platform"])
    np.testing.assert_array_equal(a.histories["commands"], 0.0)


def test_gps_latency_delays_the_fix(scenario) -> None:  # type: ignore[no-untyped-def]
    a = run_in_process(scenario, duration=0.5, seed=3, controller="none")
    b = run_in_process(scenario, duration=0.5, seed=3, controller="none", gps_latency=0.05)
    # with 50 ms latency the tick at t_m sees the fix measured at t_m - 0.1 s
    np.testing.assert_array_equal(b.histories["gps_platform"], a.histories["gps_platform"][:-1])
    assert b.histories["control_t"][0] == pytest.approx(0.2)
