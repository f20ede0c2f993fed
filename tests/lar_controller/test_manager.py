"""The controller manager without DDS: activation, bumpless switching, assembly, inputs."""

from __future__ import annotations

import numpy as np
import pytest
from ctrl_toys import SETPOINT, WINCHES, make_measurement, quasi_static_jacobian

from lar_controller.errors import ControllerConfigError, UnknownControllerError
from lar_controller.interface import ControllerContext
from lar_controller.manager import ControllerManager, TickInputs, params_from_ros, ros_defaults
from lar_controller.registry import make_controller

PID = {"kp": 0.3, "ki": 0.05, "kd": 0.05}


def _manager(context: ControllerContext, name: str = "pid", **kw: object) -> ControllerManager:
    table = {"pid": PID, "none": {}}
    return ControllerManager(context, name, lambda c: table[c.name], **kw)  # type: ignore[arg-type]


def _run(mgr: ControllerManager, ticks: int, *, switch_at: int | None = None,
         to: str = "none") -> np.ndarray:
    """Close the loop on the quasi-static toy rig from 3 m off the set point."""
    r0 = SETPOINT + np.array([3.0, -2.0, 0.0])
    J = quasi_static_jacobian(r0)
    u, ud = np.zeros(3), np.zeros(3)
    cmds = []
    for k in range(ticks):
        if k == switch_at:
            mgr.request_switch(to)
        m = make_measurement(r0 + J @ u, u, ud, t=(k + 1) * mgr.dt)
        ud = mgr.update(m)
        u = u + ud * mgr.dt
        cmds.append(ud.copy())
    return np.array(cmds)


def test_activation_on_the_first_tick_is_bumpless(context: ControllerContext) -> None:
    mgr = _manager(context)
    assert not mgr.active and len(mgr.log) == 0
    rate = np.array([0.05, 0.0, -0.05])
    cmd = mgr.update(make_measurement(SETPOINT + np.array([0.1, 0.0, 0.0]), payout_rate=rate))
    assert mgr.active
    np.testing.assert_allclose(cmd, rate, atol=1e-12)  # starts from the drives' speed
    assert mgr.log.arrays()["active_controller"].tolist() == ["pid"]


def test_switch_mid_run_is_bumpless_and_at_the_next_tick(context: ControllerContext) -> None:
    mgr = ControllerManager(context, "pid", lambda c: PID)
    ref = _run(ControllerManager(context, "pid", lambda c: PID), 60)
    mgr._params_for = lambda c: {"kp": 1.2, "ki": 0.0, "kd": 0.0}  # the switch target's gains
    out = _run(mgr, 60, switch_at=30, to="pid")
    np.testing.assert_array_equal(out[:30], ref[:30])  # nothing changes before the switch
    assert np.abs(ref[29]).max() > 1e-3  # the outgoing PID was acting
    # bumpless: the incoming PID starts from the last command, within the drive's
    # acceleration limit over one period, although its gains differ ...
    step = np.abs(np.diff(out, axis=0)).max(axis=1)
    assert step.max() <= context.max_accel * mgr.dt + 1e-12
    np.testing.assert_allclose(out[30], out[29], atol=context.max_accel * mgr.dt)
    # ... and then acts with its own gains
    assert np.abs(out[40:] - ref[40:]).max() > 1e-4
    assert mgr.controller.params["kp"] == 1.2  # type: ignore[attr-defined]


def test_switch_to_none_stops_commands_and_deactivates(context: ControllerContext) -> None:
    mgr = _manager(context)
    outgoing = mgr.controller
    cmds = _run(mgr, 20, switch_at=10)
    assert np.abs(cmds[:10]).max() > 1e-4
    np.testing.assert_array_equal(cmds[10:], 0.0)
    assert mgr.name == "none" and not outgoing._active  # type: ignore[attr-defined]
    names = mgr.log.arrays()["active_controller"].tolist()
    assert names == ["pid"] * 10 + ["none"] * 10


def test_unknown_controller_is_a_named_error(context: ControllerContext) -> None:
    with pytest.raises(UnknownControllerError, match=r"unknown controller 'pdi'; available:.*pid"):
        _manager(context, "pdi")
    mgr = _manager(context)
    with pytest.raises(UnknownControllerError, match=r"unknown controller 'lqr9'"):
        mgr.request_switch("lqr9")
    assert mgr.pending is None and mgr.name == "pid"


def test_refused_switch_keeps_the_running_controller(context: ControllerContext) -> None:
    logged: list[str] = []
    mgr = ControllerManager(context, "pid", lambda c: PID if c.name == "pid" else {"kp": 1.0},
                            log=logged.append)
    mgr.request_switch("none")  # none takes no parameters: configure refuses
    cmd = mgr.update(make_measurement(SETPOINT + np.array([2.0, 0.0, 0.0])))
    assert mgr.name == "pid" and mgr.pending is None and mgr.active
    assert np.abs(cmd).max() > 0.0
    assert logged == ["switch to 'none' refused, keeping 'pid': none: takes no parameters, "
                      "got ['kp']"]


def test_measurement_adds_encoder_noise_from_the_stream(context: ControllerContext) -> None:
    mgr = _manager(context, rng=np.random.default_rng(7), payout_sigma=0.01)
    u = np.array([1.0, 2.0, 3.0])
    m = mgr.measure(0.1, SETPOINT, np.full(3, np.nan), u, np.zeros(3), np.ones(3), 5.0,
                    np.zeros(3))
    np.testing.assert_allclose(m.payout, u + np.random.default_rng(7).normal(0, 1, 3) * 0.01)
    quiet = _manager(context).measure(0.1, SETPOINT, SETPOINT, u, np.zeros(3), np.ones(3), 5.0,
                                      np.zeros(3))
    np.testing.assert_array_equal(quiet.payout, u)
    assert m.leash_tension == 5.0 and m.t == 0.1


def test_apply_parameters_validates_with_the_schema(context: ControllerContext) -> None:
    mgr = _manager(context)
    change = mgr.apply_parameters([("kp", 0.9), ("setpoint", [1.0, 2.0, 170.0])])
    assert change.changed == ("kp",) and change.switch_to is None
    assert mgr.controller.params["kp"] == 0.9  # type: ignore[attr-defined]
    with pytest.raises(ControllerConfigError, match=r"kp.* must be >= 0"):
        mgr.apply_parameters([("kp", -1.0)])
    with pytest.raises(ControllerConfigError, match=r"rate_hz is read-only while running"):
        mgr.apply_parameters([("rate_hz", 5.0)], fixed=("rate_hz",), running=True)
    assert mgr.apply_parameters([("rate_hz", 5.0)], fixed=("rate_hz",)).changed == ()
    with pytest.raises(ControllerConfigError, match=r"pid: unknown parameter 'kq'"):
        mgr.apply_parameters([("kq", 1.0)])
    with pytest.raises(ControllerConfigError, match=r"setpoint must be 3 finite numbers"):
        mgr.apply_parameters([("setpoint", [1.0, 2.0])])
    assert mgr.apply_parameters([("controller", "none")]).switch_to == "none"
    assert mgr.pending == "none"


def test_ros_parameters_of_a_schema() -> None:
    pid = make_controller("pid")
    defaults = dict(ros_defaults(pid))
    assert defaults["kp"] == next(s.default for s in pid.schema if s.name == "kp")  # type: ignore[attr-defined]
    values = dict(defaults, kp=0.7)
    assert params_from_ros(pid, values) == {"kp": 0.7}
    lqg = make_controller("lqg")
    assert dict(ros_defaults(lqg))["gains"] == ""
    vals = dict(ros_defaults(lqg))
    assert "gains" not in params_from_ros(lqg, vals)
    assert params_from_ros(lqg, dict(vals, gains="/x.npz"))["gains"] == "/x.npz"


# ---------------------------------------------------------------- lockstep inputs
def _file_tick(inp: TickInputs, t: float, *, fix_t: float | None = None) -> None:
    fix_t = t if fix_t is None else fix_t
    inp.fix("platform", fix_t, np.array([fix_t, 0.0, 0.0]))
    inp.fix("aerostat", fix_t, np.array([fix_t, 0.0, 1.0]))
    inp.cells(t, np.full(3, t), 2.0 * t)
    inp.leash(t, np.array([0.0, 0.0, t]))


def test_tick_runs_once_every_input_is_in() -> None:
    inp = TickInputs(10.0, 500.0, 0.0)
    _file_tick(inp, 0.1)
    assert list(inp.due()) == []  # the drive sample at 0.1 s is missing
    inp.drive(0.002, np.arange(50)[:, None] * np.ones(3), np.ones((50, 3)))  # j = 1 … 50
    (t, args), = list(inp.due())
    assert t == pytest.approx(0.1)
    fp, fa, u, ud, T, TL, w = args  # type: ignore[misc]
    np.testing.assert_array_equal(u, np.full(3, 49.0))  # sample j = 50 (t = 0.1 s)
    np.testing.assert_array_equal(ud, 1.0)
    np.testing.assert_array_equal(T, 0.1)
    assert fp[0] == 0.1 and fa[2] == 1.0 and TL == 0.2 and w[2] == 0.1
    assert inp.inbox.window == 2 and list(inp.due()) == []


def test_tick_before_the_first_fix_holds_and_late_join() -> None:
    inp = TickInputs(10.0, 500.0, 0.1)  # fixes 0.1 s old (GPS latency)
    inp.cells(0.1, np.zeros(3), 0.0)
    assert [a for _, a in inp.due()] == [None]  # t = 0.1 s: no fix measured yet → hold
    inp.drive(0.002, np.zeros((100, 3)), np.zeros((100, 3)))
    _file_tick(inp, 0.2, fix_t=0.1)
    (t, args), = list(inp.due())
    assert t == pytest.approx(0.2) and args is not None and args[0][0] == 0.1
    # a plant that ran on without us: join at its newest load cells
    inp.cells(5.0, np.zeros(3), 0.0)
    assert list(inp.due()) == [] and inp.inbox.window == 50


def test_a_stalled_controller_skips_the_ticks_the_plant_is_past() -> None:
    inp = TickInputs(10.0, 500.0, 0.0)
    inp.drive(0.002, np.zeros((150, 3)), np.zeros((150, 3)))  # samples up to 0.3 s
    for t in (0.1, 0.2, 0.3):  # its backlog: complete inputs of ticks 1, 2 and 3
        _file_tick(inp, t)
    (t, args), = list(inp.due())  # ticks 1 and 2 were sent without it: answer tick 3
    assert t == pytest.approx(0.3) and args is not None and args[0][0] == 0.3
    assert inp.inbox.window == 4


def test_realtime_takes_the_newest_inputs() -> None:
    inp = TickInputs(10.0, 500.0, 0.0)
    assert inp.latest() is None
    _file_tick(inp, 0.1)
    _file_tick(inp, 0.2)
    inp.drive(0.002, np.arange(3)[:, None] * np.ones(3), np.ones((3, 3)))
    fp, fa, u, ud, T, TL, w = inp.latest()  # type: ignore[misc]
    assert fp[0] == 0.2 and fa[0] == 0.2 and TL == 0.4 and u[0] == 2.0 and ud[0] == 1.0
    assert T[0] == 0.2 and w[2] == 0.2
    assert inp.inbox.keys("cells") == [round(0.2e9)]  # older values dropped


def test_context_fixture_is_the_toy_rig(context: ControllerContext) -> None:
    assert context.n_tethers == WINCHES.shape[0] == 3


def test_control_log_packs_its_rows_and_returns_them_unchanged() -> None:
    from types import SimpleNamespace

    from lar_controller.manager import ControlLog

    rng = np.random.default_rng(2)
    packed, plain = ControlLog(3), ControlLog(3)
    plain.PACK = 10**9  # type: ignore[misc]  # never packs: the per-tick arrays only
    names = ["pid"] * 700 + ["ff_lqg"] * 600
    for i, name in enumerate(names):
        m = SimpleNamespace(t=i * 0.1, platform_position=rng.standard_normal(3),
                            aerostat_position=rng.standard_normal(3),
                            payout=rng.standard_normal(3))
        cmd = rng.standard_normal(3)
        packed.append(m, cmd, name)  # type: ignore[arg-type]
        plain.append(m, cmd, name)  # type: ignore[arg-type]
    assert len(packed) == len(plain) == 1300
    assert sum(len(v) for v in packed.rows.values()) == 6 * 300  # the rest is in blocks
    a, b = packed.arrays(), plain.arrays()
    for k in ControlLog.KEYS:
        assert a[k].dtype == b[k].dtype and a[k].shape == b[k].shape
        assert np.array_equal(a[k], b[k]), k
    empty = ControlLog(3).arrays()
    assert empty["commands"].shape == (0, 3) and empty["control_t"].shape == (0,)
