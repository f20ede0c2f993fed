"""LQG, FF+LQG and FF+PID closed around a toy three-tether model with eq. 6.3 winches.

The toy (a point-mass platform on three straight elastic tethers, 0.85 Hz modes) is
driven by a seeded Gauss–Markov leash disturbance and measured with 5 mm GPS noise at
10 Hz, as in section 6.3.5. Ratios, not absolute values, are asserted.
"""

from __future__ import annotations

import numpy as np
import pytest
from ctrl_toys import (
    LEASH_EQ,
    PLATFORM_MASS,
    SETPOINT,
    WINCHES,
    gm_record,
    make_measurement,
    simulate_linear,
    toy_tether_model,
)

from lar_controller.design.gauss_markov import fit_gauss_markov
from lar_controller.design.pipeline import design_gains
from lar_controller.errors import ControllerConfigError, GainCompatibilityError
from lar_controller.gains import GainSet
from lar_controller.interface import ControllerContext
from lar_controller.registry import make_controller

DT_PLANT = 0.01
MODEL = toy_tether_model(k=500.0, c=10.0)
CTX = ControllerContext(WINCHES, SETPOINT, 10.0, 0.23, 5.0)


def _gains(kind: str, shaping=None, **kw: object) -> GainSet:
    A, B, G, C = MODEL
    return design_gains(kind, A=A, B=B, G=G, C=C, rate_hz=10.0, platform_position=SETPOINT,
                        leash_force=LEASH_EQ, platform_mass=PLATFORM_MASS,
                        winch_positions=WINCHES, scenario="toy", shaping=shaping, **kw)


@pytest.fixture(scope="module")
def disturbance() -> np.ndarray:
    return gm_record(np.random.default_rng(20050527), 9000, DT_PLANT, tau=(20.0, 20.0, 15.0))


@pytest.fixture(scope="module")
def designs(disturbance) -> dict[str, GainSet]:
    # shaping filter fitted to the disturbance record itself (Table 6.3 procedure)
    shaping = [fit_gauss_markov(disturbance[::10, i], 0.1, order=1) for i in range(3)]
    # the LQG's Kalman filter assumes 4 x the GPS noise, like the pipeline's detuned
    # default (lar_sim_node.design.gain_design): with the true 5 mm its disturbance feedback asks
    # for 0.65 m/s and the loop, clipped at 0.23 m/s, runs away
    return {"lqg": _gains("lqg", shaping, Q_y=1e4 * np.eye(3), sigma_gps=0.02),
            "ff_lqg": _gains("ff_lqg", shaping, Q_y=1e3 * np.eye(3)),
            "ff_pid": _gains("ff_pid")}


@pytest.fixture(scope="module")
def runs(disturbance, designs) -> dict[str, dict[str, np.ndarray]]:
    cases = {"none": ("none", {}), "pid": ("pid", {}),
             "lqg": ("lqg", {"gains": designs["lqg"]}),
             "ff_lqg": ("ff_lqg", {"gains": designs["ff_lqg"]}),
             "ff_pid": ("ff_pid", {"gains": designs["ff_pid"]}),
             "ff_pid_velocity": ("ff_pid", {"gains": designs["ff_pid"], "ff_mode": "velocity"})}
    out = {}
    for key, (name, params) in cases.items():
        c = make_controller(name)
        c.configure(CTX, params)
        out[key] = simulate_linear(c, MODEL, disturbance, dt_plant=DT_PLANT, sigma_gps=0.005,
                                   rng=np.random.default_rng(1))
    return out


def _sigma(run: dict[str, np.ndarray]) -> np.ndarray:
    return np.std(run["y"][1000:], axis=0)  # after 10 s


def test_lqg_reduces_vertical_motion(runs) -> None:
    assert _sigma(runs["lqg"])[2] < 0.8 * _sigma(runs["none"])[2]


def test_feedforward_improves_lqg(runs) -> None:
    # the LQG already feeds its estimate of w forward (disturbance feedback); the load
    # cells' exact w still halves the motion
    assert np.all(_sigma(runs["ff_lqg"]) < 0.6 * _sigma(runs["lqg"]))
    assert _sigma(runs["ff_lqg"])[2] < 0.5 * _sigma(runs["lqg"])[2]


def test_feedforward_improves_pid(runs) -> None:
    assert np.all(_sigma(runs["ff_pid"]) < 0.7 * _sigma(runs["pid"]))
    # section 6.4.2 as printed (velocity-level K_ff with the PID) ramps the payouts here
    assert _sigma(runs["ff_pid_velocity"])[2] > _sigma(runs["pid"])[2]


@pytest.mark.parametrize("key", ["pid", "lqg", "ff_lqg", "ff_pid"])
def test_commands_within_drive_limits(runs, key) -> None:
    cmd = runs[key]["cmd"]
    assert np.all(np.isfinite(cmd))
    assert np.max(np.abs(cmd)) <= CTX.max_speed + 1e-12
    assert np.max(np.abs(np.diff(cmd, axis=0))) <= CTX.max_accel / CTX.rate_hz + 1e-12


def test_bumpless_activate(designs) -> None:
    ctx = ControllerContext(WINCHES, SETPOINT, 10.0, 0.23, 0.5)  # 0.05 m/s per tick
    rate = np.array([0.1, -0.05, 0.0])
    m = make_measurement(SETPOINT + np.array([0.01, 0.0, -0.02]), payout_rate=rate,
                         leash_force=LEASH_EQ)
    for name in ("lqg", "ff_lqg"):
        c = make_controller(name)
        c.configure(ctx, {"gains": designs[name]})
        c.activate(m)
        u = c.update(m, 0.1)
        assert np.max(np.abs(u - rate)) <= 0.05 + 1e-12


def test_zero_ff_scale_equals_lqg(designs, disturbance) -> None:
    outs = []
    for name, params in (("lqg", {}), ("ff_lqg", {"ff_scale": 0.0})):
        c = make_controller(name)
        c.configure(CTX, {"gains": designs["ff_lqg"], **params})
        outs.append(simulate_linear(c, MODEL, disturbance[:1000], dt_plant=DT_PLANT)["cmd"])
    np.testing.assert_array_equal(outs[0], outs[1])
    assert np.max(np.abs(outs[0])) > 0.0


def test_gps_dropout_predicts(designs) -> None:
    c = make_controller("lqg")
    c.configure(CTX, {"gains": designs["lqg"]})
    c.activate(make_measurement(SETPOINT))
    c.update(make_measurement(SETPOINT + np.array([0.0, 0.0, 0.01])), 0.1)
    u = c.update(make_measurement(np.full(3, np.nan)), 0.1)
    assert np.all(np.isfinite(u))


def test_gains_from_file(tmp_path, designs) -> None:
    path = designs["lqg"].save(tmp_path / "lqg.npz")
    c = make_controller("lqg")
    c.configure(CTX, {"gains": str(path)})
    c.activate(make_measurement(SETPOINT))
    assert c.update(make_measurement(SETPOINT + np.array([0.0, 0.0, 0.01])), 0.1).shape == (3,)


def test_configuration_errors(designs) -> None:
    Err = ControllerConfigError
    with pytest.raises(Err, match=r"lqg: parameter 'gains' must be a GainSet or the path"):
        make_controller("lqg").configure(CTX, {})
    with pytest.raises(Err, match=r"lqg: needs gains with a Kalman estimator .* 'ff_pid' design"):
        make_controller("lqg").configure(CTX, {"gains": designs["ff_pid"]})
    with pytest.raises(Err, match=r"ff_lqg: needs gains with a feedforward gain .* got 'lqg'"):
        make_controller("ff_lqg").configure(CTX, {"gains": designs["lqg"]})
    with pytest.raises(Err, match=r"ff_pid: ff_mode 'payout' needs a \(3, 3\) Kff_payout"):
        make_controller("ff_pid").configure(CTX, {"gains": designs["ff_lqg"]})
    c = make_controller("ff_lqg")
    c.configure(CTX, {"gains": designs["ff_lqg"]})
    with pytest.raises(Err, match=r"ff_lqg: \['gains'\] can only be changed by configure\(\)"):
        c.set_params({"gains": designs["lqg"]})
    with pytest.raises(Err, match=r"parameter 'ff_scale' must be >= 0"):
        c.set_params({"ff_scale": -1.0})


def test_refuses_gains_for_other_rate_or_setpoint(designs) -> None:
    ctx100 = ControllerContext(WINCHES, SETPOINT, 100.0, 0.23, 5.0)
    with pytest.raises(GainCompatibilityError, match=r"designed for 10 Hz, used at 100 Hz"):
        make_controller("lqg").configure(ctx100, {"gains": designs["lqg"]})
    with pytest.raises(GainCompatibilityError, match=r"designed for geometry"):
        make_controller("ff_pid").configure(CTX, {"gains": _gains("ff_pid", geometry_hash="a"),
                                                  "geometry_hash": "b"})
    moved = ControllerContext(WINCHES, SETPOINT + np.array([0.0, 0.0, 5.0]), 10.0, 0.23, 5.0)
    with pytest.raises(GainCompatibilityError, match=r"set point is 5.000 m from the design"):
        make_controller("ff_lqg").configure(moved, {"gains": designs["ff_lqg"]})
    c = make_controller("lqg")
    c.configure(ctx100, {"gains": designs["lqg"], "force": True})
    assert c.warnings == ["designed for 10 Hz, used at 100 Hz"]


def test_faster_rate_helps_with_acceleration_weight(disturbance, designs) -> None:
    # Table 6.1's trend (100 Hz clearly better than 10 Hz) with noise and drive limits on;
    # at 100 Hz the 10⁴ design needs the winch-acceleration weight to stay within 5 m/s²
    shaping = [fit_gauss_markov(disturbance[::10, i], 0.1, order=1) for i in range(3)]
    A, B, G, C = MODEL
    g100 = design_gains("lqg", A=A, B=B, G=G, C=C, rate_hz=100.0, platform_position=SETPOINT,
                        leash_force=LEASH_EQ, platform_mass=PLATFORM_MASS,
                        winch_positions=WINCHES, shaping=shaping, Q_y=1e4 * np.eye(3),
                        accel_weight=1e-2)
    ctx = ControllerContext(WINCHES, SETPOINT, 100.0, 0.23, 5.0)
    c = make_controller("lqg")
    c.configure(ctx, {"gains": g100})
    run = simulate_linear(c, MODEL, disturbance, dt_plant=DT_PLANT, rate_hz=100.0,
                          sigma_gps=0.005, rng=np.random.default_rng(1))
    c10 = make_controller("lqg")
    c10.configure(CTX, {"gains": designs["lqg"]})
    run10 = simulate_linear(c10, MODEL, disturbance, dt_plant=DT_PLANT, sigma_gps=0.005,
                            rng=np.random.default_rng(1))
    assert np.all(_sigma(run) < 0.9 * _sigma(run10))
    assert np.max(np.abs(np.diff(run["cmd"], axis=0))) <= 5.0 * 0.01 + 1e-12


def test_disturbance_feedback_removes_the_static_offset_of_a_constant_leash_force() -> None:
    # A step of the leash force: the plant-only LQR (u = -K_x x) settles with an offset
    # (finite static stiffness); with K_s on the estimated shaping states the estimate of
    # w is fed forward and the offset nearly vanishes. K_x itself is unchanged.
    shaping = [fit_gauss_markov(np.repeat([0.0, 1.0], 500), 0.1, order=1)] * 3
    with_ks = _gains("lqg", shaping, Q_y=1e4 * np.eye(3))
    plain = _gains("lqg", shaping, Q_y=1e4 * np.eye(3), disturbance_feedback=False)
    n = plain.n_aug
    assert plain.K.shape == (3, n) and with_ks.K.shape == (3, with_ks.Ad.shape[0]) != (3, n)
    np.testing.assert_allclose(with_ks.K[:, :n], plain.K, rtol=1e-6, atol=1e-9)
    w = np.zeros((6000, 3))
    w[1000:] = [0.3, -0.2, 1.0]  # [m/s²] from t = 10 s
    late = {}
    for tag, g in (("ks", with_ks), ("plain", plain)):
        c = make_controller("lqg")
        c.configure(CTX, {"gains": g})
        out = simulate_linear(c, MODEL, w, dt_plant=DT_PLANT)
        late[tag] = np.abs(out["y"][-500:]).mean(axis=0)
    assert np.all(late["plain"] > 1e-3), late  # the plain LQG has a visible offset
    assert np.all(late["ks"] < 0.2 * late["plain"]), late
