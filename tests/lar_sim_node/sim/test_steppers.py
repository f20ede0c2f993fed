"""The plant and drive sides of a graph run without DDS: windows, batches, watchdog."""

from __future__ import annotations

import numpy as np
import pytest

from lar_sim_node.config.loader import load_scenario
from lar_sim_node.devices.winch import ramp_slope
from lar_sim_node.sim.drive_stepper import DriveStepper
from lar_sim_node.sim.loop import run_in_process
from lar_sim_node.sim.plant_stepper import Lateness, PlantStepper
from lar_sim_node.sim.summary import EventLevel

STEADY = ["wind.turbulence_intensity=0.0"]


@pytest.fixture(scope="module")
def scenario():  # type: ignore[no-untyped-def]
    return load_scenario("symmetric", STEADY)


def test_lockstep_windows_reproduce_the_in_process_loop(scenario) -> None:  # type: ignore[no-untyped-def]
    # the graph's composition without DDS: drive batches → plant windows, zero commands
    plant, drives = PlantStepper(scenario, seed=3, duration=0.5), DriveStepper(scenario)
    n = plant.n
    drives.on_clock(0.0, wall=0.0)
    while not plant.finished:
        for batch in drives.lockstep(now=0.0):
            plant.drive_batch(batch.t0, batch.payout, batch.payout_rate)
        outs = list(plant.windows())
        assert len(outs) == 1  # one window per batch
        drives.on_clock(float(outs[0].t[-1]), wall=0.0)
        drives.on_command(np.zeros(n))
    ref = run_in_process(scenario, duration=0.5, seed=3, controller="none").histories
    got = plant.history.histories()
    assert got.keys() <= ref.keys() and got["t"].shape == (500,)
    for k, v in got.items():
        np.testing.assert_array_equal(v, ref[k], err_msg=k)


def test_window_waits_for_all_its_samples(scenario) -> None:  # type: ignore[no-untyped-def]
    plant = PlantStepper(scenario, seed=1, duration=0.2)
    assert list(plant.windows()) == []  # window 0 needs samples 0 … 49, only 0 is in
    plant.drive_batch(0.002, np.zeros((48, 3)), np.zeros((48, 3)))  # samples 1 … 48
    assert list(plant.windows()) == [] and plant.inbox.missing() == {"drive": [49]}
    plant.drive_batch(0.098, np.zeros((1, 3)), np.zeros((1, 3)))
    assert len(list(plant.windows())) == 1 and plant.steps == 100


def test_realtime_rows_extrapolate_the_newest_sample(scenario) -> None:  # type: ignore[no-untyped-def]
    plant = PlantStepper(scenario, seed=1, duration=0.2)
    plant.drive_batch(0.002, np.full((1, 3), 0.5), np.full((1, 3), 0.1))  # sample j = 1
    pay, rate = plant.realtime_rows(0, 6)
    np.testing.assert_array_equal(pay[:2], 0.0)  # steps 0, 1: the rest sample j = 0
    # steps 2 … 5 hold j = 1 (t = 2 ms), extrapolated at 0.1 m/s
    np.testing.assert_allclose(pay[2:, 0], 0.5 + 0.1 * (np.arange(2, 6) * 1e-3 - 2e-3))
    np.testing.assert_array_equal(rate[2:], 0.1)


def test_a_drive_sample_gap_longer_than_the_watchdog_is_bounded_and_reported(scenario) -> None:  # type: ignore[no-untyped-def]
    # samples stop at t = 1 s (the drives paying out at their 0.23 m/s limit) and come
    # again 30 s later: before, the plant paid out 0.23 m/s x 30 s = 6.9 m more
    plant = PlantStepper(scenario, seed=1, duration=40.0)
    w, v = scenario.winch, scenario.winch.max_speed
    plant.drive_batch(1.0, np.full((1, 3), 0.1), np.full((1, 3), v))  # sample j = 500
    assert plant.realtime_rows(1000, 400)[0][-1, 0] == pytest.approx(0.1 + v * 0.399)
    assert plant.take_events() == [] and plant.gaps == 0  # 0.4 s old: extrapolated
    pay, rate = plant.realtime_rows(1400, 29_600)  # t = 1.4 … 31 s without a sample
    a = ramp_slope(w)
    bound = 0.1 + v * w.watchdog_s + v * v / (2.0 * a)  # watchdog, then the ramp to zero
    assert pay.max() == pytest.approx(bound) and np.all(pay <= bound + 1e-12)
    assert np.all(np.diff(pay[:, 0]) >= 0.0) and np.all(rate[-1] == 0.0)
    assert rate[: int(0.1 / 1e-3)].min() == pytest.approx(v)  # before the watchdog: v
    [start] = plant.take_events()
    assert start.level is EventLevel.WARN and start.name == "drive samples"
    assert "no drive sample newer than t = 1.000 s" in start.message
    assert plant.gaps == 1 and plant.age_max == pytest.approx(31.0 - 1e-3 - 1.0)
    # the drives' own samples come again (they had stopped): the spell ends, reported
    # with the payout step the plant takes to them
    plant.drive_batch(31.0, np.full((1, 3), bound - 0.002), np.zeros((1, 3)))
    pay2, _ = plant.realtime_rows(31_000, 10)
    np.testing.assert_allclose(pay2, bound - 0.002)
    [end] = plant.take_events()
    assert dict(end.values)["payout_step_m"] == "0.0020" and plant.gaps == 1
    timing = plant.timing(31.0)
    assert timing["drive_sample_gaps"] == 1
    assert timing["drive_sample_age_max_s"] == pytest.approx(30.0 - 1e-3)


def test_lateness_and_slack_reports() -> None:
    lat = Lateness()
    assert lat.report() is None and lat.stats()["late_steps_fraction"] == 0.0
    lat.add(1.0, np.array([0.999, 1.0, 1.001, 1.002]))
    frac, worst = lat.report()  # type: ignore[misc]
    assert frac == 0.25 and worst == pytest.approx(1e-3)
    assert lat.report() is None  # reported once
    assert lat.stats()["step_lateness_max_ms"] == pytest.approx(1.0)


def test_drives_wait_for_the_command_then_run_on_without(scenario) -> None:  # type: ignore[no-untyped-def]
    d = DriveStepper(scenario, timeout_s=2.0)
    assert list(d.lockstep(now=0.0)) == []  # the plant has not started
    d.on_clock(0.0, wall=0.0)
    (b0,) = d.lockstep(now=0.0)  # batch 0: the freewheel before the first tick
    assert b0.t0 == pytest.approx(0.002) and b0.payout.shape == (50, 3)
    d.on_clock(0.1, wall=0.0)
    assert list(d.lockstep(now=1.0)) == []  # waits (1 s < 2 s) for command 1
    assert list(d.lockstep(now=2.5)) == []  # 2 s are counted from the first wait (1 s)
    (b1,) = d.lockstep(now=3.5)  # gave up: running on without commands
    assert [(e.level, e.name) for e in b1.events] == [(EventLevel.WARN, "controller")]
    assert "no command for tick t = 0.100 s within 2.0 s" in b1.events[0].message
    d.on_clock(0.6, wall=0.0)
    later = list(d.lockstep(now=4.0))  # lost: no more waiting, the watchdog trips
    assert len(later) == 5
    trips = [e for b in later for e in b.events]
    assert [(e.level, e.name) for e in trips] == [(EventLevel.WARN, "watchdog")]
    assert trips[0].values == (("tripped_at_s", f"{trips[0].t:.3f}"),)
    assert d.on_command(np.full(3, 0.01)) is True  # back: this command is for the next tick
    assert d.inbox.keys("command") == [d.inbox.window]


def _lost_at_tick_1(d: DriveStepper) -> None:
    """Batch 0, then tick 1 times out: the drives run on without the controller."""
    d.on_clock(0.0, wall=0.0)
    assert len(list(d.lockstep(now=0.0))) == 1
    d.on_clock(0.1, wall=0.0)
    assert list(d.lockstep(now=0.0)) == []
    (b1,) = d.lockstep(now=5.0)
    assert "running on without commands" in b1.events[0].message


def test_stamped_commands_pair_by_tick_and_stale_ones_are_dropped(scenario) -> None:  # type: ignore[no-untyped-def]
    d = DriveStepper(scenario, timeout_s=2.0)
    d.on_clock(0.2, wall=0.0)
    assert len(list(d.lockstep(now=0.0))) == 1  # batch 0; tick 1 waits
    d.on_command(np.full(3, 0.02), tick=2)  # out of order: filed under its tick
    assert list(d.lockstep(now=0.0)) == []  # tick 1 is still missing
    d.on_command(np.full(3, 0.01), tick=1)
    b1, b2 = d.lockstep(now=0.0)
    assert b1.payout_rate[-1] == pytest.approx(np.full(3, 0.01), abs=1e-4)
    assert b2.payout_rate[-1] == pytest.approx(np.full(3, 0.02), abs=1e-4)
    d.on_command(np.full(3, 0.05), tick=1)  # a second answer to a tick already sent
    assert d.stale == 1 and d.inbox.keys("command") == []


def test_after_a_stall_the_first_answer_resynchronises_within_a_period(scenario) -> None:  # type: ignore[no-untyped-def]
    d = DriveStepper(scenario, timeout_s=2.0)
    _lost_at_tick_1(d)
    d.on_clock(3.0, wall=0.0)  # the plant ran on to t = 3 s while the controller stalled
    assert len(list(d.lockstep(now=6.0))) == 10  # paced at real time: 1 s, 10 ticks
    assert len(list(d.lockstep(now=8.0))) == 19  # ticks 12..30 without commands
    assert d.inbox.window == 31
    assert d.on_command(np.zeros(3), tick=2) is True  # back, with a stale answer: dropped
    assert d.stale == 1 and not d.controller_lost
    d.on_clock(3.1, wall=0.0)
    assert list(d.lockstep(now=5.0)) == []  # tick 31 waits for the controller again,
    assert list(d.lockstep(now=14.0)) == []  # longer than 2 s: it reads its backlog
    d.on_command(np.full(3, 0.01), tick=31)
    (b,) = d.lockstep(now=5.0)
    (ev,) = [e for e in b.events if e.name == "controller"]  # the spell, reported
    assert ev.level is EventLevel.WARN and "ran 30 ticks without commands" in ev.message
    assert dict(ev.values)["resume_tick"] == "31" and d.stalls == 1
    assert any(e.name == "watchdog" and "cleared" in e.message for e in b.events)
    assert b.payout_rate[-1] == pytest.approx(np.full(3, 0.01), abs=1e-4)


def test_unstamped_commands_still_pair_by_order(scenario) -> None:  # type: ignore[no-untyped-def]
    d = DriveStepper(scenario, timeout_s=2.0)
    d.on_clock(0.2, wall=0.0)
    assert len(list(d.lockstep(now=0.0))) == 1  # batch 0
    d.on_command(np.full(3, 0.01))
    d.on_command(np.full(3, 0.02))
    b1, b2 = d.lockstep(now=0.0)
    assert b2.payout_rate[-1] == pytest.approx(np.full(3, 0.02), abs=1e-4)
    assert b1.payout_rate[-1] == pytest.approx(np.full(3, 0.01), abs=1e-4)


def test_realtime_drives_step_up_to_sim_time(scenario) -> None:  # type: ignore[no-untyped-def]
    d = DriveStepper(scenario)
    assert d.realtime(now=0.0) is None  # no /clock yet
    d.on_clock(0.0, wall=10.0)
    b = d.realtime(now=10.0101)  # 10.1 ms of sim time: five 2 ms drive ticks
    assert b is not None and b.payout.shape == (5, 3)
    assert d.realtime(now=10.0101) is None
