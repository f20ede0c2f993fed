"""Aerostat model (sections 3.3, 4.3.2): added mass, trim, kernels vs NumPy reference,
free-body checks. Numbers quoted from the thesis are cited by table."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from leash_pendulum import leash_pendulum_rhs

from lar_sim_node.config.loader import default_config_dir, load_parts
from lar_sim_node.errors import LarConfigError, StaticSolveError
from lar_sim_node.kernels import aerostat as ak
from lar_sim_node.model import aerostat as A
from lar_sim_node.model import layout
from lar_sim_node.model.environment import Environment
from lar_sim_node.model.scenario import AerostatModel, AerostatParams

CABLE_CD = 1.2  # config/tethers.yaml drag_coefficient
ENV = Environment(g=9.81, rho_air=1.2)
#: density that reproduces Table 3.2's added masses with the 18 m x 7.7 m air ellipsoid
RHO_TABLE_3_2 = 0.9977


def params(name: str = "bob", **override: float) -> AerostatParams:
    """AerostatParams of a part of config/aerostats.yaml (as the scenario loader builds it)."""
    body = dict(load_parts(default_config_dir()).aerostats[name])
    body.update(override)
    extra: dict[str, float] = {}
    for k, v in body.items():
        if isinstance(v, float) and k not in ("net_lift_N", "total_mass_kg"):
            extra[k[:-4] + "_rad" if k.endswith("_deg") else k] = \
                math.radians(v) if k.endswith("_deg") else v
    return AerostatParams(name=name, model=AerostatModel(body["model"]),
                          net_lift=float(body["net_lift_N"]),
                          total_mass=float(body["total_mass_kg"]), drag_area=0.0, extra=extra)


@pytest.fixture(scope="module")
def P_bob() -> np.ndarray:
    return A.pack_params(params("bob"), ENV, CABLE_CD)


@pytest.fixture(scope="module")
def P_sphere() -> np.ndarray:
    return A.pack_params(params("sphere"), ENV, CABLE_CD)


def random_states(rng: np.random.Generator, n: int) -> list[np.ndarray]:
    out = []
    for _ in range(n):
        s = np.zeros(12)
        s[0:6:2] = rng.normal(0, 1.5, 3)
        s[1:6:2] = rng.normal(0, 50, 3)
        s[6:12:2] = rng.normal(0, 0.1, 3)
        s[7:12:2] = [rng.uniform(-0.5, 0.5), rng.uniform(-0.6, 0.6), rng.uniform(-3, 3)]
        out.append(s)
    return out


def rk4(f, s, dt, n):
    t = 0.0
    for _ in range(n):
        k1 = f(t, s)
        k2 = f(t + dt / 2, s + dt / 2 * k1)
        k3 = f(t + dt / 2, s + dt / 2 * k2)
        k4 = f(t + dt, s + dt * k3)
        s = s + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        t += dt
    return s


def kernel_rhs(P, F_leash, wind):
    def f(t, s):
        out = np.zeros(12)
        ak.body_rhs(t, s, F_leash, wind, P, out)
        return out
    return f


# --- added mass, Table 3.2 --------------------------------------------------------------
def test_added_mass_matches_table_3_2_at_the_density_that_reproduces_it():
    from lar_sim_node.studies.thesis import thesis_value

    I_table = thesis_value("table_3_2", "I_ayy").value
    am = A.added_mass(18.0, 7.7, RHO_TABLE_3_2, 0.16, 0.76)
    assert am.m_ax == pytest.approx(thesis_value("table_3_2", "m_ax").value, rel=1e-3)
    assert am.m_ay == pytest.approx(thesis_value("table_3_2", "m_ay").value, rel=1e-3)
    assert am.m_az == am.m_ay
    assert am.I_axx == 0.0
    # Lamb's rotational coefficient of the 18/7.7 spheroid: k' = 0.327 gives 3496 kg m²,
    # 25 % below Table 3.2's 4672 kg m² (which would need k_I = 0.437, Lamb's k' at a
    # fineness of ~2.85). Documented in docs/validation.md.
    assert am.k_I == pytest.approx(0.3272, abs=1e-4)
    assert am.I_ayy == pytest.approx(3496, rel=2e-3)
    assert am.I_ayy / I_table - 1 == pytest.approx(-0.252, abs=0.005)
    # an explicit k_I reproduces the table
    assert A.added_mass(18.0, 7.7, RHO_TABLE_3_2, 0.16, 0.76, k_I=0.4373).I_azz == \
        pytest.approx(I_table, rel=1e-3)


def test_added_mass_at_the_model_density_and_in_the_mass_matrix(P_bob):
    am = A.added_mass(18.0, 7.7, 1.2, 0.16, 0.76)
    assert am.m_air == pytest.approx(1.2 * 4 / 3 * math.pi * 9.0 * 3.85**2)
    assert P_bob[layout.P_MX] == pytest.approx(434.7 + am.m_ax)
    assert P_bob[layout.P_MZ] == pytest.approx(434.7 + am.m_az)
    Icm = P_bob[layout.P_I:layout.P_I + 9].reshape(3, 3)
    assert Icm[1, 1] == pytest.approx(10011 + am.I_ayy)
    assert Icm[0, 2] == Icm[2, 0] == -641.0
    assert Icm @ P_bob[layout.P_IINV:layout.P_IINV + 9].reshape(3, 3) == pytest.approx(np.eye(3))


def test_lamb_coefficients_limits():
    assert A.lamb_coefficients(1.0) == (0.5, 0.5, 0.0)
    k1, k2, kp = A.lamb_coefficients(2.5)  # Lamb's table: 0.156, 0.763, 0.367
    assert (k1, k2, kp) == pytest.approx((0.156, 0.763, 0.367), abs=2e-3)
    with pytest.raises(LarConfigError, match=r"fineness ratio must be >= 1, got 0\.5"):
        A.lamb_coefficients(0.5)


# --- packing ----------------------------------------------------------------------------
def test_pack_params_geometry_and_errors(P_bob):
    assert P_bob.shape == (layout.P_SIZE,) and P_bob[layout.P_MODEL] == layout.MODEL_STREAMLINED
    assert P_bob[layout.P_FB] == pytest.approx(6442.6, abs=0.05)  # Table 3.3 total buoyancy
    # inverted Y: fin 1 up, fins 2 and 3 below the axis, mirror images in y
    pos = [P_bob[layout.P_FIN0 + i * layout.FIN_STRIDE:][:3] for i in range(3)]
    assert pos[0][2] > 0 > pos[1][2] and pos[1][2] == pytest.approx(pos[2][2])
    assert pos[1][1] == pytest.approx(-pos[2][1])
    with pytest.raises(LarConfigError, match="prescribed model has no body parameters"):
        A.pack_params(replace(params(), model=AerostatModel.PRESCRIBED), ENV, CABLE_CD)
    bad = params()
    bad = replace(bad, extra={k: v for k, v in bad.extra.items() if k != "fin_ac_x_m"})
    with pytest.raises(LarConfigError, match="aerostat bob: missing key 'fin_ac_x_m'"):
        A.pack_params(bad, ENV, CABLE_CD)


# --- kernels vs NumPy reference ------------------------------------------------------------
@pytest.mark.parametrize("model", ["bob", "sphere"])
def test_kernel_matches_numpy_reference(model, P_bob, P_sphere):
    P = P_bob if model == "bob" else P_sphere
    rng = np.random.default_rng(4)
    for s in random_states(rng, 50):
        F = rng.normal(0, 1500, 3)
        wind = rng.normal(0, 5, 3)
        t = rng.uniform(0, 100)
        out = np.zeros(12)
        ak.body_rhs(t, s, F, wind, P, out)
        ref = A.body_rhs_reference(t, s, F, wind, P)
        assert np.max(np.abs(out - ref)) <= 1e-12 * max(1.0, np.max(np.abs(ref)))
        o6 = np.zeros(6)
        ak.attachment_kinematics(s, P, o6)
        R = A.rotation_matrix(s[7], s[9], s[11])
        ra = P[layout.P_RA:layout.P_RA + 3]
        assert o6[:3] == pytest.approx(s[1:6:2] + R @ ra, abs=1e-12)
        assert o6[3:] == pytest.approx(s[0:6:2] + R @ np.cross(s[6:12:2], ra), abs=1e-12)


def test_attachment_velocity_is_the_time_derivative_of_its_position(P_bob):
    s = random_states(np.random.default_rng(1), 1)[0]
    f = kernel_rhs(P_bob, np.zeros(3), np.zeros(3))
    o0, o1 = np.zeros(6), np.zeros(6)
    h = 1e-6
    ds = f(0.0, s)
    ak.attachment_kinematics(s - h * ds, P_bob, o0)
    ak.attachment_kinematics(s + h * ds, P_bob, o1)
    ak.attachment_kinematics(s, P_bob, (o := np.zeros(6)))
    assert (o1[:3] - o0[:3]) / (2 * h) == pytest.approx(o[3:], rel=1e-6, abs=1e-8)


# --- free body ------------------------------------------------------------------------------
def test_buoyancy_minus_weight_accelerates_the_added_mass(P_bob):
    out = np.zeros(12)
    ak.body_rhs(0.0, np.zeros(12), np.zeros(3), np.zeros(3), P_bob, out)
    assert out[4] == pytest.approx(2178.2 / P_bob[layout.P_MZ], rel=1e-4)  # ~2.3 m/s²
    assert out[0] == pytest.approx(0.0, abs=1e-12) and out[2] == pytest.approx(0.0, abs=1e-12)
    # the leash holding the net lift leaves no translational acceleration
    ak.body_rhs(0.0, np.zeros(12), np.array([0, 0, -P_bob[layout.P_FB] + 434.7 * 9.81]),
                np.zeros(3), P_bob, out)
    assert np.abs(out[0:6]).max() < 1e-9


def test_torque_free_rotation_conserves_angular_momentum_and_energy(P_bob):
    P = P_bob.copy()
    P[layout.P_FB] = P[layout.P_MASS] * P[layout.P_G]  # neutrally buoyant ...
    P[layout.P_RB:layout.P_RB + 3] = 0.0  # ... with the buoyancy at the cm
    P[layout.P_RHO] = 0.0  # no aerodynamics
    s = np.zeros(12)
    s[6:12:2] = [0.3, -0.2, 0.25]
    s[7:12:2] = [0.1, 0.2, -0.4]
    Icm = P[layout.P_I:layout.P_I + 9].reshape(3, 3)

    def H_E(s):
        w = s[6:12:2]
        return A.rotation_matrix(s[7], s[9], s[11]) @ Icm @ w, 0.5 * w @ Icm @ w

    H0, E0 = H_E(s)
    s1 = rk4(kernel_rhs(P, np.zeros(3), np.zeros(3)), s, 0.002, 5000)  # 10 s
    H1, E1 = H_E(s1)
    assert np.linalg.norm(H1 - H0) < 1e-8 * np.linalg.norm(H0)
    assert abs(E1 - E0) < 1e-8 * E0
    assert not np.allclose(s1[6:12:2], s[6:12:2], atol=1e-3)  # it did tumble (I_xz ≠ 0)


# --- trim -------------------------------------------------------------------------------------
def test_trim_in_still_air_is_level_and_pulls_the_net_lift_straight_up(P_bob):
    tr = A.aerostat_trim(np.zeros(3), P_bob)
    assert tr.force == pytest.approx([0.0, 0.0, 2178.2], abs=0.05)  # Table 3.3
    assert abs(tr.euler[0]) < 1e-9 and abs(math.degrees(tr.euler[1])) < 0.5
    assert tr.leash_angle == pytest.approx(0.0, abs=1e-9)
    # the cm hangs above the attachment point
    assert tr.cm_offset[2] > 6.0


def test_trim_is_an_equilibrium_of_the_kernel(P_bob):
    wind = np.array([-5.0, 2.0, 0.0])
    tr = A.aerostat_trim(wind, P_bob)
    out = np.zeros(12)
    s = tr.state(np.array([1.0, 2.0, 300.0]))
    ak.body_rhs(0.0, s, -tr.force, wind, P_bob, out)
    assert np.abs(out).max() < 1e-9
    # weather vane: nose into the wind
    assert tr.euler[2] == pytest.approx(math.atan2(-2.0, 5.0), abs=1e-6)
    assert tr.euler[0] == pytest.approx(0.0, abs=1e-9)


def test_trim_rotates_with_the_wind(P_bob):
    a = A.aerostat_trim(np.array([-6.0, 0.0, 0.0]), P_bob)
    b = A.aerostat_trim(np.array([0.0, -6.0, 0.0]), P_bob)  # wind blowing toward -Y
    Rz = A.rotation_matrix(0.0, 0.0, math.pi / 2)
    assert b.force == pytest.approx(Rz @ a.force, abs=1e-6)
    assert b.cm_offset == pytest.approx(Rz @ a.cm_offset, abs=1e-9)
    assert b.euler[:2] == pytest.approx(a.euler[:2], abs=1e-9)
    assert b.euler[2] == pytest.approx(math.pi / 2, abs=1e-9)


def test_trim_blow_down_in_flight_1_wind_is_in_the_range_of_table_4_4():
    """Flight 1: the Table 4.2 wind at the platform (Table 4.1 height), the aerostat at
    Table 4.4's measured height, Table 4.1's net lift. Table 4.4: leash angle 6.9 deg
    measured, 5.7 deg simulated."""
    from lar_sim_node.studies.thesis import thesis_value

    lift = thesis_value("table_4_1", "flight_1.net_lift").value
    h_p = thesis_value("table_4_1", "flight_1.platform_height").value
    z_a = thesis_value("table_4_4", "flight_1.z_a.exp").value
    P = A.pack_params(params("bob", net_lift_N=lift), ENV, CABLE_CD)
    U = thesis_value("table_4_2", "flight_1.wind_speed").value * (z_a / h_p) ** 0.30
    tr = A.aerostat_trim(np.array([-U, 0.0, 0.0]), P)
    gamma = math.degrees(tr.leash_angle)
    assert 5.0 < gamma < 9.0  # ours: 7.9 deg at the aerostat end of the leash
    assert math.degrees(tr.euler[1]) == pytest.approx(-6.6, abs=0.5)  # nose up 6.6 deg
    assert tr.force[2] > lift  # the pitched hull adds aerodynamic lift


def test_trim_sphere(P_sphere):
    U = 5.0
    tr = A.aerostat_trim(np.array([-U, 0.0, 0.0]), P_sphere)
    Re = 1.2 * U * 10.15 / A.MU_AIR_DEFAULT
    assert Re > 3.5e5
    D = 0.5 * 1.2 * U * U * math.pi * 10.15**2 / 4 * 0.55
    assert tr.force == pytest.approx([-D, 0.0, 3678.8], rel=1e-9)
    assert tr.cm_offset == pytest.approx([0.0, 0.0, 10.15 / 2])
    assert np.all(tr.euler == 0.0)


def test_trim_raises_when_no_equilibrium(P_bob):
    P = P_bob.copy()
    P[layout.P_FB] = 0.5 * P[layout.P_MASS] * P[layout.P_G]  # heavier than air
    with pytest.raises(StaticSolveError, match=r"does not lift its leash .* \(vertical force "
                       r"-2\d\d\d\.\d N\)"):
        A.aerostat_trim(np.array([-3.0, 0.0, 0.0]), P)
    P = P_bob.copy()
    P[layout.P_RB:layout.P_RB + 3] = [30.0, 0.0, 0.0]  # buoyancy far forward: stands on its tail
    with pytest.raises(StaticSolveError, match="no equilibrium attitude in wind"):
        A.aerostat_trim(np.array([-3.0, 0.0, 0.0]), P)


# --- sphere ---------------------------------------------------------------------------------
def test_sphere_drag_coefficient_follows_reynolds_number(P_sphere):
    for U, cd in ((0.1, 0.65), (20.0, 0.55)):
        F = A.sphere_forces(0.0, P_sphere, np.array([U, 0.0, 0.0]))
        assert -F[0] == pytest.approx(0.5 * 1.2 * U * U * math.pi * 10.15**2 / 4 * cd)


def test_sphere_vortex_shedding_is_transverse_and_periodic(P_sphere):
    P = P_sphere.copy()
    info = A.set_vortex_shedding(P, 7.0)
    assert info["frequency_hz"] > info["natural_hz"] > 0.02
    assert info["amplitude_m"] == pytest.approx(0.5 * 10.15 * 7.0 / 5.0)
    v = np.array([-7.0, 0.0, 0.0])  # relative to the air: wind toward +X
    T = 1.0 / P[layout.P_VS_FREQ]
    Fq = A.sphere_forces(T / 4, P, v)
    F0 = A.sphere_forces(0.0, P, v)
    assert Fq[1] - F0[1] == pytest.approx(info["force_N"], rel=1e-9)
    assert Fq[0] == pytest.approx(F0[0]) and Fq[2] == 0.0
    assert A.sphere_forces(T / 4 + T, P, v) == pytest.approx(Fq)
    out = np.zeros(12)
    s = np.zeros(12)
    s[6:12:2] = [0.1, 0.2, 0.3]
    ak.body_rhs(0.3, s, np.zeros(3), -v, P, out)
    assert np.all(out[6:] == 0.0)  # no rotational dynamics


def test_pinned_aerostat_returns_to_its_trim_after_a_disturbance(P_bob):
    """Weather-vane and pendulum stability: on an elastic 160 m leash from a fixed point
    in a 6 m/s wind, a 3° pitch, 5° yaw, 2° roll disturbance dies out to the trim."""
    wind = np.array([-6.0, 0.0, 0.0])
    tr = A.aerostat_trim(wind, P_bob)
    f = leash_pendulum_rhs(tr, P_bob, wind)

    s0 = tr.state(np.zeros(3))
    s = s0.copy()
    s[7:12:2] += np.radians([2.0, 3.0, 5.0])
    s = rk4(f, s, 0.02, 15000)  # 300 s
    assert np.degrees(np.abs(s[7:12:2] - s0[7:12:2])).max() < 0.05
    assert np.abs(s[1:6:2] - s0[1:6:2]).max() < 0.05


@pytest.mark.parametrize("alpha_deg", [3.0, 10.0, 25.0, 60.0])
def test_hull_forces_follow_eq_3_13(P_bob, alpha_deg):
    """Lift, drag and nose moment of eq. 3.13 with the Table 3.3 values, evaluated by hand;
    the moment about the nose is M_nose cos α (lift placed at x_L = M_nose/L_h), nose-up."""
    a, V = math.radians(alpha_deg), 6.0
    v = V * np.array([math.cos(a), 0.0, -math.sin(a)])  # nose above the flight path
    F, M = A.hull_forces(P_bob, v)
    q0 = 0.5 * 1.2 * V * V
    kk = (0.76 - 0.16) * 1.27
    L = q0 * (kk * 20.4 * math.sin(2 * a) * math.cos(a / 2) + 0.28 * 75.8 * math.sin(a) ** 2)
    D = q0 * (0.05 * 59.4 * math.cos(a) ** 2 - kk * 20.4 * math.sin(2 * a) * math.sin(a / 2))
    Mn = -q0 * (kk * -170.5 * math.sin(2 * a) * math.cos(a / 2) + 0.28 * 434.4 * math.sin(a) ** 2)
    vhat = v / V
    lhat = np.array([math.sin(a), 0.0, math.cos(a)])
    assert F @ -vhat == pytest.approx(D, rel=1e-12)
    assert F @ lhat == pytest.approx(L, rel=1e-12)
    nose = P_bob[layout.P_RNOSE:layout.P_RNOSE + 3]
    M_nose = M - np.cross(nose, F)
    assert M_nose == pytest.approx([0.0, -Mn * math.cos(a), 0.0], abs=1e-9 * abs(Mn))
    if alpha_deg < 20:  # Munk: destabilising, nose-up (rotation about -Y)
        assert M_nose[1] < 0


def test_fin_lift_is_continuous_through_cross_and_reversed_flow(P_bob):
    """Post-stall taper: the fin forces have no jump when the chordwise flow reverses."""
    for vz in (2.0, -2.0):
        F1, M1 = A.fin_forces(P_bob, np.array([1e-9, 0.0, vz]), np.zeros(3))
        F2, M2 = A.fin_forces(P_bob, np.array([-1e-9, 0.0, vz]), np.zeros(3))
        assert np.allclose(F1, F2, rtol=0, atol=1e-6)
        assert np.allclose(M1, M2, rtol=0, atol=1e-5)
    # broadside: no lift, pure drag along the flow (no x force)
    F, _ = A.fin_forces(P_bob, np.array([0.0, 0.0, 2.0]), np.zeros(3))
    assert abs(F[0]) < 1e-9 and F[2] < 0.0
