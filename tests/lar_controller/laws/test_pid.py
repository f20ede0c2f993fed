from __future__ import annotations

import numpy as np
import pytest
from ctrl_toys import SETPOINT, WINCHES, make_measurement, run_quasi_static

from lar_controller.errors import ControllerConfigError
from lar_controller.interface import ControllerContext
from lar_controller.laws.pid import PidController, tether_length_error
from lar_controller.registry import make_controller


def _pid(context: ControllerContext, **params: object) -> PidController:
    c = make_controller("pid")
    assert isinstance(c, PidController)
    c.configure(context, params)
    return c


def test_length_error_sign() -> None:
    # platform pushed 1 m toward -x, away from winch 0 at (+200, 0, 0)
    e = tether_length_error(SETPOINT + np.array([-1.0, 0.0, 0.0]), SETPOINT, WINCHES)
    assert e[0] < 0.0  # too far from winch 0: it must reel in
    assert e[1] > 0.0 and e[2] > 0.0
    np.testing.assert_allclose(tether_length_error(SETPOINT, SETPOINT, WINCHES), 0.0)


def test_too_far_from_winch_reels_in(context) -> None:
    c = _pid(context, ki=0.0, kd=0.0)
    m = make_measurement(SETPOINT + np.array([-0.1, 0.0, 0.0]))
    c.activate(make_measurement(SETPOINT))
    u = c.update(m, 0.1)
    assert u[0] < 0.0 < u[1]
    e = tether_length_error(m.platform_position, SETPOINT, WINCHES)
    np.testing.assert_allclose(u, 0.3 * e)  # pure P, unsaturated


@pytest.mark.parametrize("offset", [[0.5, 0.0, 0.0], [0.0, -0.3, 0.2], [0.2, 0.2, -0.4]])
def test_closed_loop_converges_to_setpoint(context, offset) -> None:
    c = _pid(context)
    rs, _, cmds = run_quasi_static(c, SETPOINT + np.array(offset), t_end=120.0)
    assert np.linalg.norm(rs[-1] - SETPOINT) < 1e-3
    assert np.linalg.norm(rs[0] - SETPOINT) > 0.1
    assert np.all(np.abs(cmds) <= context.max_speed + 1e-12)


def test_negative_gains_diverge(context) -> None:
    # the sign convention matters: flipping it makes the same loop unstable
    c = _pid(context)
    c._p["kp"] = -0.3  # bypass validation on purpose
    c._p["ki"] = 0.0
    c._p["kd"] = 0.0
    rs, _, _ = run_quasi_static(c, SETPOINT + np.array([0.05, 0.0, 0.0]), t_end=20.0,
                                activate_at=SETPOINT)
    assert np.linalg.norm(rs[-1] - SETPOINT) > 0.3


def test_speed_and_rate_limits_respected(context) -> None:
    c = _pid(context, kp=5.0)
    _, _, cmds = run_quasi_static(c, SETPOINT + np.array([10.0, 0.0, 0.0]), t_end=30.0,
                                  rate_hz=100.0)
    assert np.max(np.abs(cmds)) == pytest.approx(context.max_speed)
    steps = np.abs(np.diff(np.vstack([np.zeros(3), cmds]), axis=0))
    assert np.max(steps) <= context.max_accel * 0.01 + 1e-12
    assert np.max(steps) == pytest.approx(context.max_accel * 0.01)


def _stuck_run(context: ControllerContext, mode: str) -> PidController:
    # the platform is stuck (J = 0) 5 m off the set point: the command saturates for good
    c = _pid(context, anti_windup=mode, integral_limit=10.0)
    run_quasi_static(c, SETPOINT + np.array([5.0, 0.0, 0.0]), J=np.zeros((3, 3)), t_end=60.0,
                     activate_at=SETPOINT)
    return c


def test_anti_windup_clamp_freezes_integrator(context) -> None:
    c = _stuck_run(context, "clamp")
    assert np.all(np.abs(c.last_command) == pytest.approx(context.max_speed))
    np.testing.assert_allclose(c.integral, 0.0, atol=1e-12)


def test_without_anti_windup_integrator_winds_up(context) -> None:
    c = _stuck_run(context, "none")
    e = tether_length_error(SETPOINT + np.array([5.0, 0.0, 0.0]), SETPOINT, WINCHES)
    # only the integral bound (min(integral_limit, max_speed)) stops it, on the error's side
    np.testing.assert_allclose(c.integral, np.sign(e) * context.max_speed)


def test_back_calculation_bleeds_integrator(context) -> None:
    c = _stuck_run(context, "back_calculation")
    e = tether_length_error(SETPOINT + np.array([5.0, 0.0, 0.0]), SETPOINT, WINCHES)
    # the integral is driven against the error, toward the limited command
    assert np.all(np.sign(c.integral) == -np.sign(e))


def test_anti_windup_reduces_overshoot(context) -> None:
    peaks = {}
    for mode in ("clamp", "back_calculation", "none"):
        # a 3 m step disturbance with the default field gains: the command saturates
        c = _pid(context, anti_windup=mode)
        rs, _, _ = run_quasi_static(c, SETPOINT + np.array([3.0, 0.0, 0.0]), t_end=120.0,
                                    activate_at=SETPOINT)
        peaks[mode] = -np.min(rs[:, 0] - SETPOINT[0])
        assert np.linalg.norm(rs[-1] - SETPOINT) < 1e-4
    assert peaks["clamp"] < 0.5 * peaks["none"]
    assert peaks["back_calculation"] < 0.5 * peaks["none"]


def test_bumpless_activate(context) -> None:
    c = _pid(context)
    rate = np.array([0.1, -0.05, 0.0])
    m = make_measurement(SETPOINT + np.array([0.2, 0.1, -0.1]), payout_rate=rate)
    c.activate(m)
    np.testing.assert_allclose(c.update(m, 0.1), rate, atol=1e-15)


def test_gain_change_at_run_time(context) -> None:
    c = _pid(context, ki=0.0, kd=0.0)
    m = make_measurement(SETPOINT + np.array([0.1, 0.0, 0.0]))
    c.activate(make_measurement(SETPOINT))
    u1 = c.update(m, 0.1)
    c.set_params({"kp": 0.6})
    u2 = c.update(m, 0.1)
    np.testing.assert_allclose(u2, 2.0 * u1)
    assert c.params["kp"] == 0.6


def test_parameter_validation_messages(context) -> None:
    c = make_controller("pid")
    Err = ControllerConfigError
    with pytest.raises(Err, match=r"pid: parameter 'kp' must be >= 0 \[1/s\], got -0.3"):
        c.configure(context, {"kp": -0.3})
    c.configure(context, {})
    with pytest.raises(Err, match=r"parameter 'ki' must be of type float, got str"):
        c.set_params({"ki": "fast"})
    with pytest.raises(ControllerConfigError, match=r"pid: unknown parameter 'kpp'; known: .*kp"):
        c.set_params({"kpp": 1.0})
    with pytest.raises(Err, match=r"'anti_windup' must be one of \['none', 'clamp'"):
        c.set_params({"anti_windup": "off"})
    with pytest.raises(ControllerConfigError, match=r"pid: dt must be > 0 s, got 0.0"):
        c.update(make_measurement(SETPOINT), 0.0)
    with pytest.raises(Err, match=r"platform_position must have shape \(3,\) \[m\], got \(2,\)"):
        c.update(make_measurement(np.array([0.0, 175.0])), 0.1)
    c.set_params({"kp": 1})  # ints are accepted as floats
    assert c.params["kp"] == 1.0


def test_unconfigured_pid_refuses(context) -> None:
    with pytest.raises(ControllerConfigError, match=r"pid: configure\(\) must be called first"):
        PidController().activate(make_measurement(SETPOINT))


def test_gps_dropout_holds_command(context) -> None:
    c = _pid(context)
    c.activate(make_measurement(SETPOINT))
    u1 = c.update(make_measurement(SETPOINT + np.array([0.1, 0.0, 0.0])), 0.1)
    i1 = c.integral
    u2 = c.update(make_measurement(np.full(3, np.nan)), 0.1)
    np.testing.assert_array_equal(u2, u1)
    np.testing.assert_array_equal(c.integral, i1)


def test_activate_without_fix_is_bumpless(context) -> None:
    c = _pid(context)
    rate = np.array([0.05, 0.0, -0.05])
    c.activate(make_measurement(np.full(3, np.nan), payout_rate=rate))
    np.testing.assert_allclose(c.update(make_measurement(np.full(3, np.nan)), 0.1), rate)
    # the first fix: P acts, no derivative kick from a missing previous length
    m = make_measurement(SETPOINT + np.array([0.1, 0.0, 0.0]))
    e = tether_length_error(m.platform_position, SETPOINT, WINCHES)
    np.testing.assert_allclose(c.update(m, 0.1), rate + 0.3 * e)
