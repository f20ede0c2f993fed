"""GainSet files and the compatibility check."""

from __future__ import annotations

import numpy as np
import pytest
from ctrl_toys import PLATFORM_MASS, SETPOINT, WINCHES, toy_tether_model

from lar_controller.design.pipeline import design_gains
from lar_controller.errors import ControllerConfigError, GainCompatibilityError
from lar_controller.gains import GainSet, check_compatible, geometry_hash


@pytest.fixture(scope="module")
def gains() -> GainSet:
    A, B, G, C = toy_tether_model()
    return design_gains("ff_lqg", A=A, B=B, G=G, C=C, rate_hz=10.0,
                        platform_position=SETPOINT, leash_force=[0.0, 0.0, 2000.0],
                        platform_mass=PLATFORM_MASS, winch_positions=WINCHES,
                        scenario="toy", geometry_hash=geometry_hash(WINCHES, SETPOINT))


def test_save_load_roundtrip(tmp_path, gains) -> None:
    path = gains.save(tmp_path / "toy")
    assert path.name == "toy.npz"
    back = GainSet.load(path)
    for name in ("K", "Kff", "Ad", "Bd", "Cz", "M", "P", "Q_y", "R", "winch_positions"):
        np.testing.assert_array_equal(getattr(back, name), getattr(gains, name))
    assert (back.controller, back.rate_hz, back.scenario, back.geometry_hash, back.n_aug) == (
        "ff_lqg", 10.0, "toy", gains.geometry_hash, 15)
    assert back.platform_mass == PLATFORM_MASS and back.notes == gains.notes


def test_load_errors(tmp_path) -> None:
    with pytest.raises(ControllerConfigError, match=r"gain set '.*missing.npz': cannot read"):
        GainSet.load(tmp_path / "missing.npz")
    np.savez(tmp_path / "other.npz", x=np.zeros(2))
    with pytest.raises(ControllerConfigError, match="cannot read"):
        GainSet.load(tmp_path / "other.npz")


def test_geometry_hash_stable() -> None:
    h = geometry_hash(WINCHES, SETPOINT)
    assert h == geometry_hash(WINCHES + 1e-5, SETPOINT)  # below the millimetre
    assert h != geometry_hash(WINCHES, SETPOINT + np.array([0.0, 0.0, 1.0]))
    assert len(h) == 16


def test_compatible_passes(gains) -> None:
    assert check_compatible(gains, gains.geometry_hash, 10.0, winch_positions=WINCHES,
                            setpoint=SETPOINT) == []


def test_refuses_other_rate(gains) -> None:
    with pytest.raises(GainCompatibilityError,
                       match=r"ff_lqg gains \(scenario 'toy'\) do not fit: designed for 10 Hz, "
                             r"used at 100 Hz; redesign them or pass force=True"):
        check_compatible(gains, gains.geometry_hash, 100.0)


def test_refuses_other_geometry(gains) -> None:
    with pytest.raises(GainCompatibilityError, match=r"designed for geometry '.*', used with 'x'"):
        check_compatible(gains, "x", 10.0)
    with pytest.raises(GainCompatibilityError, match=r"winch positions differ .* by up to 5.000 m"):
        check_compatible(gains, "", 10.0, winch_positions=WINCHES + 5.0)
    with pytest.raises(GainCompatibilityError, match=r"designed for 3 winches, used with 4"):
        check_compatible(gains, "", 10.0, winch_positions=np.zeros((4, 3)))
    with pytest.raises(GainCompatibilityError, match=r"set point is 2.000 m from the design"):
        check_compatible(gains, "", 10.0, setpoint=SETPOINT + np.array([2.0, 0.0, 0.0]))


def test_force_returns_problems(gains) -> None:
    problems = check_compatible(gains, "x", 100.0, force=True)
    assert len(problems) == 2
    assert "100 Hz" in problems[0]


def test_design_kind_parses_names_and_names_the_valid_ones() -> None:
    from lar_controller.errors import ControllerConfigError
    from lar_controller.gains import DesignKind

    assert DesignKind.parse("ff_lqg") is DesignKind.FF_LQG and str(DesignKind.FF_LQG) == "ff_lqg"
    assert [k for k in DesignKind if k.estimates] == [DesignKind.LQG, DesignKind.FF_LQG]
    assert [k for k in DesignKind if k.feeds_forward] == [DesignKind.FF_LQG, DesignKind.FF_PID]
    with pytest.raises(ControllerConfigError, match=r"one of lqr, lqg, ff_lqg, ff_pid, got 'h2'"):
        DesignKind.parse("h2")


def test_save_mat_holds_every_matrix_and_the_provenance(tmp_path, gains) -> None:
    import scipy.io

    path = gains.save_mat(tmp_path / "toy")
    assert path.name == "toy.mat"
    mat = scipy.io.loadmat(path)
    for name in ("K", "Kff", "Ad", "Bd", "Cz", "M", "P", "Q_y", "R"):
        np.testing.assert_array_equal(mat[name], getattr(gains, name))
    assert str(mat["controller"][0]) == "ff_lqg" and mat["rate_hz"].item() == 10.0
    assert str(mat["geometry_hash"][0]) == gains.geometry_hash


def test_compensator_ss_runs_the_lqg_update(gains) -> None:
    """The compensator's difference equation is the controller's update (no limits):
    the same command sequence for the same measurements, feedforward included."""
    import control as ct
    from ctrl_toys import make_measurement

    from lar_controller.interface import ControllerContext
    from lar_controller.registry import make_controller

    K = gains.compensator_ss()
    assert K.isdtime(strict=True) and K.dt == pytest.approx(0.1)
    assert K.input_labels == ["z_x", "z_y", "z_z", "z_u1", "z_u2", "z_u3", "w_x", "w_y", "w_z"]
    assert K.output_labels == ["udot_c1", "udot_c2", "udot_c3"]
    c = make_controller("ff_lqg")
    c.configure(ControllerContext(WINCHES, SETPOINT, 10.0, 1e9, 1e9), {"gains": gains})
    rng = np.random.default_rng(1)
    F0 = np.asarray(gains.leash_force)
    zs, ws, us = [], [], []
    for k in range(20):
        r = SETPOINT + 0.02 * rng.standard_normal(3)
        pay = 0.01 * rng.standard_normal(3)
        F = F0 + 30.0 * rng.standard_normal(3)
        m = make_measurement(r, pay, np.zeros(3), t=0.1 * k, leash_force=F)
        if k == 0:
            c.activate(make_measurement(SETPOINT, np.zeros(3), np.zeros(3), leash_force=F0))
        us.append(c.update(m, 0.1))
        zs.append(np.concatenate([r - SETPOINT, pay]))
        ws.append((F - F0) / gains.platform_mass)
    U = np.vstack([np.array(zs).T, np.array(ws).T])
    resp = ct.forced_response(K, U=U, X0=np.zeros(K.nstates))
    np.testing.assert_allclose(resp.outputs.T, np.array(us), rtol=1e-9, atol=1e-12)


def test_compensator_ss_needs_an_estimator() -> None:
    A, B, G, C = toy_tether_model()
    lqr = design_gains("lqr", A=A, B=B, G=G, C=C, rate_hz=10.0, platform_position=SETPOINT,
                       leash_force=[0.0, 0.0, 2000.0], platform_mass=PLATFORM_MASS)
    with pytest.raises(ControllerConfigError, match="no Kalman estimator"):
        lqr.compensator_ss()
