from __future__ import annotations

import numpy as np
import pytest
from ctrl_toys import SETPOINT, make_measurement

from lar_controller.errors import ControllerConfigError, UnknownControllerError
from lar_controller.interface import Controller
from lar_controller.limits import limit_command
from lar_controller.registry import available_controllers, make_controller


def test_every_registered_controller_satisfies_protocol() -> None:
    for name in available_controllers():
        c = make_controller(name)
        assert isinstance(c, Controller)
        assert c.name == name


def test_unknown_controller_lists_available() -> None:
    with pytest.raises(UnknownControllerError, match=r"unknown controller 'lqr9'.*none"):
        make_controller("lqr9")
    with pytest.raises(ValueError, match="unknown controller"):
        make_controller("")


def test_none_commands_zero(context) -> None:
    c = make_controller("none")
    c.configure(context, {})
    m = make_measurement(SETPOINT + np.array([5.0, 0.0, 0.0]), payout_rate=[0.1, 0.0, -0.1])
    c.activate(m)
    u = c.update(m, 0.1)
    assert u.shape == (3,)
    assert np.all(u == 0.0)
    c.deactivate()


def test_none_rejects_parameters(context) -> None:
    with pytest.raises(ControllerConfigError, match=r"none: takes no parameters, got \['kp'\]"):
        make_controller("none").configure(context, {"kp": 0.3})


def test_limit_command_clips_speed_and_rate() -> None:
    u = limit_command(np.array([1.0, -1.0, 0.05]), np.zeros(3), max_speed=0.23, max_accel=5.0,
                      dt=0.01)
    np.testing.assert_allclose(u, [0.05, -0.05, 0.05])
    u = limit_command(np.array([1.0, -1.0, 0.0]), np.zeros(3), max_speed=0.23, max_accel=5.0,
                      dt=1.0)
    np.testing.assert_allclose(u, [0.23, -0.23, 0.0])
    with pytest.raises(ControllerConfigError, match=r"dt must be > 0 s, got 0.0"):
        limit_command(np.zeros(1), np.zeros(1), max_speed=1.0, max_accel=1.0, dt=0.0)


def test_registry_lists_all_chapter6_controllers() -> None:
    assert available_controllers() == ("ff_lqg", "ff_pid", "lqg", "none", "pid")


def test_package_does_not_import_plant_or_rclpy() -> None:
    import subprocess
    import sys

    code = ("import sys, lar_controller, lar_controller.design.pipeline, "
            "lar_controller.laws.feedforward, "
            "lar_controller.bench; bad = [m for m in sys.modules if m.split('.')[0] in "
            "('rclpy', 'lar_sim_node', 'lar_wind')]; print(bad); sys.exit(1 if bad else 0)")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=False)
    assert res.returncode == 0, res.stdout + res.stderr


def test_bench_small_size_runs() -> None:
    from lar_controller.bench import lqg_step_us

    us = lqg_step_us(20, 5, 2, repeats=20)
    assert 0.0 < us < 1e6
    with pytest.raises(ValueError, match=r"n_meas must be 3 \+ n_u = 6, got 5"):
        lqg_step_us(20, 5, 3)


def test_plugin_record_that_does_not_load_names_the_plugin() -> None:
    from lar_controller.errors import ControllerPluginError
    from lar_controller.registry import ControllerInfo

    missing = ControllerInfo("mine", "lar_no_such_module:Law", plugin="my-dist 1.0")
    assert missing.origin == "plugin my-dist 1.0" and not missing.needs_gains
    with pytest.raises(ControllerPluginError,
                       match=r"^controller plugin 'mine' \(lar.controllers entry point "
                             r"'mine = lar_no_such_module:Law' of my-dist 1.0\) failed to "
                             r"load: ModuleNotFoundError: No module named 'lar_no_such_module'$"):
        missing.load()
    with pytest.raises(ControllerPluginError, match=r"failed to load: AttributeError"):
        ControllerInfo("mine", "json:NoSuchLaw", plugin="my-dist 1.0").load()
    with pytest.raises(ControllerPluginError,
                       match=r"is not a controller class .*missing: configure, activate, "
                             r"update, deactivate"):
        ControllerInfo("mine", "json:JSONDecoder", plugin="my-dist 1.0").load()
    # a plugin target that is a controller class loads like a built-in
    ok = ControllerInfo("mine", "lar_controller.laws.null:NullController", plugin="my-dist 1.0")
    assert ok.load().__name__ == "NullController"
