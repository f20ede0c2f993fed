"""Winch drive bank against eq. 6.3: step response, limits, watchdog, batching."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.linalg import expm

from lar_sim_node.devices.winch import WinchBank, drive_rows, free_run, ramp_slope, winch_matrices
from lar_sim_node.errors import LarConfigError
from lar_sim_node.model.scenario import WinchParams

P = WinchParams()


def test_small_step_overshoot_matches_zeta() -> None:
    # a step small enough not to be ramp-limited shows the plain second-order response
    bank = WinchBank(3, P)
    _, ud = bank.step_many(0.0, np.array([0.004, -0.004, 0.002]), 200)  # < watchdog
    mp = math.exp(-math.pi * 0.44 / math.sqrt(1 - 0.44**2))  # 0.2146
    overshoot = ud[:, 0].max() / 0.004 - 1.0
    assert overshoot == pytest.approx(mp, abs=0.01)
    assert ud[:, 1].min() / -0.004 - 1.0 == pytest.approx(overshoot, rel=1e-12)  # linear
    np.testing.assert_allclose(ud[-1], [0.004, -0.004, 0.002], rtol=1e-6)


def test_matches_continuous_model_sampled() -> None:
    # the discretisation is exact: compare with expm of the 3-state model (eq. 6.5) for a
    # reference that is constant after the first (ramped) tick
    c = 0.003
    bank = WinchBank(1, P)
    _, ud = bank.step_many(0.0, np.array([c]), 60)
    A, B = winch_matrices(P)
    h = bank.period
    M = np.zeros((5, 5))
    M[:3, :3], M[:3, 3], M[3, 4] = A, B, 1.0
    # tick 0: reference holds 0 (command applies from next tick); tick 1: ramp 0 -> c
    x = np.zeros(3)
    E = expm(M * h)
    x = E[:3, :3] @ x  # tick 0 -> 1 with r = 0
    x = E[:3, :3] @ x + E[:3, 4] * (c / h)  # ramp 0 -> c over tick 1
    Phi = E[:3, :3]
    G = E[:3, 3]
    traj = [0.0, x[1]]
    for _ in range(58):
        x = Phi @ x + G * c
        traj.append(x[1])
    np.testing.assert_allclose(ud[:, 0], traj, rtol=1e-10, atol=1e-15)


def test_speed_and_accel_limits() -> None:
    bank = WinchBank(1, P)
    u, ud = bank.step_many(0.0, np.array([1.0]), 200)  # far above 0.23 m/s
    assert ud.max() <= P.max_speed + 1e-12
    assert ud[-1, 0] == pytest.approx(P.max_speed)
    accel = np.diff(ud[:, 0]) / bank.period
    assert accel.max() <= P.max_accel + 1e-9
    assert accel.max() > 0.9 * P.max_accel  # the limit is used, not avoided
    assert u[-1, 0] > 0.0  # positive command pays out


def test_watchdog_ramps_to_zero_within_accel_and_flags() -> None:
    bank = WinchBank(2, P)
    bank.step_many(0.0, np.array([0.2, -0.1]), 50)  # command at t = 0, applies from 2 ms
    assert not bank.tripped
    _, ud = bank.step_many(bank.t, None, 400)  # silence
    assert bank.tripped
    assert bank.tripped_at == pytest.approx(0.002 + 0.5, abs=1e-9)
    # still at speed just before the timeout, stopped well after it
    i_trip = round((0.502 - 0.1) / bank.period) - 1
    assert ud[i_trip - 1, 0] == pytest.approx(0.2, rel=1e-6)
    np.testing.assert_allclose(ud[-1], 0.0, atol=1e-9)
    decel = np.diff(ud[:, 0]) / bank.period
    assert decel.min() >= -P.max_accel - 1e-9
    bank.step_many(bank.t, np.array([0.0, 0.0]), 2)
    assert not bank.tripped  # a new command clears the flag


def test_step_many_equals_single_steps() -> None:
    a, b = WinchBank(3, P), WinchBank(3, P)
    cmds = [np.array([0.1, -0.05, 0.0]), np.array([-0.2, 0.2, 0.01])]
    ua = np.vstack([a.step_many(a.t, c, 50)[0] for c in cmds])
    ub = []
    for c in cmds:
        b.set_command(c)  # pending: in force from the next tick
        ub.append(b.step()[0])
        assert not np.array_equal(b.command, c)  # the first interval keeps the old one
        ub.extend(b.step()[0] for _ in range(49))
        assert np.array_equal(b.command, c)
    np.testing.assert_array_equal(ua, np.vstack(ub))


def test_step_many_checks_time() -> None:
    bank = WinchBank(1, P)
    with pytest.raises(ValueError, match=r"step_many at t0=0.5 s but the bank is at t=0.0 s"):
        bank.step_many(0.5, None, 1)


def test_bad_params_and_commands() -> None:
    with pytest.raises(LarConfigError, match=r"winch: omega_n must be > 0, got -1.0"):
        WinchBank(3, WinchParams(omega_n=-1.0))
    bank = WinchBank(3, P)
    with pytest.raises(ValueError, match=r"winch: expected 3 commands, got shape \(2,\)"):
        bank.set_command(np.zeros(2))
    with pytest.raises(ValueError, match="winch: commands must be finite"):
        bank.set_command(np.array([0.0, np.nan, 0.0]))


def test_drive_rows_hold_is_continuous() -> None:
    u = np.array([[0.0], [0.002]])
    ud = np.array([[1.0], [1.0]])
    pay, rate = drive_rows(u, ud, 2, 0.001)
    np.testing.assert_allclose(pay[:, 0], [0.0, 0.001, 0.002, 0.003])
    np.testing.assert_allclose(rate[:, 0], 1.0)


def test_free_run_goes_no_farther_than_a_bank_left_without_commands() -> None:
    # the bank commanded at t = 0 and then silent: its watchdog stops it; free_run from
    # the sample at t = 0 (age counted from there) bounds where it goes
    bank = WinchBank(2, P)
    u, ud = bank.step_many(0.0, np.array([0.2, -0.1]), 250)  # at speed by t = 0.5 s
    u0, ud0 = u[-1], ud[-1]
    bank_u, _ = bank.step_many(bank.t, None, 2000)  # 4 s of silence
    pay, rate = free_run(u0, ud0, 4.0, P)
    np.testing.assert_array_equal(rate, 0.0)
    assert np.all(np.abs(pay - u0) <= np.abs(ud0) * P.watchdog_s + ud0**2 / (2 * ramp_slope(P))
                  + 1e-12)
    assert np.all(np.abs(bank_u[-1] - u0) <= np.abs(pay - u0) + 1e-3)  # the bank: within
    np.testing.assert_allclose(free_run(u0, ud0, 0.3, P)[0], u0 + ud0 * 0.3)  # extrapolated
    mid, mid_rate = free_run(u0, ud0, P.watchdog_s + 0.01, P)  # on the ramp
    np.testing.assert_allclose(mid_rate, ud0 - np.sign(ud0) * ramp_slope(P) * 0.01)
    assert np.all(np.abs(mid - u0) < np.abs(pay - u0))
