"""Validation of the aerostat model against the thesis (Tables 4.2, 4.4, 4.7).

Each figure compared here is listed, with the thesis value, ours and the difference, in
``docs/validation.md``; the tolerances below are the ones stated there. Static figures
come from the steady-wind equilibrium: the aerostat trim (``aerostat_trim``) gives the
force on the leash, the static solver the leash and tethers under it, iterated until
the aerostat's height (and so its wind, eq. 3.26) is consistent.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
import pytest
from leash_pendulum import leash_pendulum_rhs

from lar_sim_node.config.loader import default_config_dir, load_parts, load_scenario
from lar_sim_node.model import aerostat as A
from lar_sim_node.model.assembly import Mode
from lar_sim_node.model.environment import Environment
from lar_sim_node.model.scenario import AerostatModel, AerostatParams, Scenario
from lar_sim_node.plant import Plant, build_scenario_wind
from lar_sim_node.seeds import rng_for
from lar_sim_node.sim.summary import horizontal_sigma
from lar_sim_node.statics.equilibrium import StaticSolution, solve_static
from lar_sim_node.studies.thesis import thesis_value
from lar_wind.field import WindField, build_wind_field
from lar_wind.kernel import WindArrays
from lar_wind.turbulence import generate_gusts

SCEN = default_config_dir() / "scenarios"
#: the thesis' flight numbers by scenario name (config/thesis/values.yaml)
FLIGHT_KEYS = {"2004_03_11": "flight_1", "2004_03_23": "flight_2", "2004_04_21": "flight_3",
               "2004_06_15": "flight_4"}


def _tv(table: str, key: str) -> float:
    return thesis_value(table, key).value


#: Table 4.2: leash, tether 1, 2, 3 mean tensions [N]
TABLE_4_2 = {name: tuple(_tv("table_4_2", f"{f}.{k}") for k in ("T_L", "T_1", "T_2", "T_3"))
             for name, f in FLIGHT_KEYS.items()}
#: Table 4.4 (flights 1 and 3): measured mean aerostat position [m], leash angle [deg]
TABLE_4_4 = {name: (tuple(_tv("table_4_4", f"{FLIGHT_KEYS[name]}.{k}.exp")
                          for k in ("x_a", "y_a", "z_a")),
                    _tv("table_4_4", f"{FLIGHT_KEYS[name]}.leash_angle.exp"))
             for name in ("2004_03_11", "2004_04_21")}
#: Table 4.4: the thesis' simulated mean leash tension [N] (flights 1 and 3)
TABLE_4_4_SIM_TL = {name: _tv("table_4_4", f"{FLIGHT_KEYS[name]}.T_L.sim") for name in TABLE_4_4}

@dataclass(frozen=True)
class StaticResult:
    sc: Scenario
    static: StaticSolution
    trim: A.Trim
    attachment: np.ndarray  # top of the leash [m]

    @property
    def cm(self) -> np.ndarray:
        return self.attachment + self.trim.cm_offset

    @property
    def leash_tension(self) -> float:
        """Force between aerostat and leash (the load cell at the attachment) [N]."""
        return float(np.linalg.norm(self.trim.force))

    @property
    def leash_angle_deg(self) -> float:
        """Angle from the vertical of the platform → attachment chord (Figure 4.1, γ)."""
        d = self.attachment - self.static.platform_position
        return math.degrees(math.atan2(math.hypot(d[0], d[1]), d[2]))


def static_with_trim(name: str) -> StaticResult:
    """The flight's static equilibrium with the rigid-body aerostat (Mode.BODY): trim and
    leash iterated by :func:`lar_sim_node.statics.aerostat.trim_with_leash`."""
    sc = load_scenario(SCEN / f"flight_{name}.yaml")
    sc = replace(sc, wind=replace(sc.wind, turbulence_intensity=0.0))
    wind = build_scenario_wind(sc, duration=1.0).mean_velocity
    st = solve_static(sc, wind=wind)
    assert st.mode is Mode.BODY
    a = st.aerostat
    tr = A.Trim(a.euler, a.force, a.cm_offset, 0.0)
    return StaticResult(sc, st, tr, a.attachment)


@pytest.fixture(scope="module")
def statics() -> dict[str, StaticResult]:
    return {name: static_with_trim(name) for name in TABLE_4_2}


def test_static_is_self_consistent(statics):
    for r in statics.values():
        # the force at the top of the leash is the trim force; the top element carries it
        # less half its own weight and drag (the lumped top node)
        assert r.static.top_force == pytest.approx(r.trim.force, rel=1e-9)
        half_weight = 0.5 * r.sc.leash.linear_density * r.sc.leash_length / 2 * 9.81
        assert r.leash_tension - r.static.leash_tension == pytest.approx(half_weight, rel=0.2)
        assert r.static.max_residual_N < 1e-3
        # the trim is the one of the aerostat's own wind
        cm_wind = build_scenario_wind(r.sc, duration=1.0).mean_velocity(r.cm[None, :])[0]
        P = A.pack_params(r.sc.aerostat, r.sc.environment, r.sc.leash.drag_coefficient)
        assert A.aerostat_trim(cm_wind, P).force == pytest.approx(r.trim.force, rel=1e-6)


def test_plant_holds_the_body_mode_equilibrium(statics):
    """The compiled plant with the rigid-body aerostat starts at rest at the trim."""
    r = statics["2004_03_11"]
    pl = Plant(r.sc, static=r.static, wind=build_scenario_wind(r.sc, duration=1.0))
    u = np.zeros((500, 3))
    out = pl.advance(u, u)
    assert np.abs(out.aerostat_position - r.cm).max() < 1e-6
    assert np.abs(out.platform_position - r.static.platform_position).max() < 1e-6
    assert np.abs(out.aerostat_euler - r.trim.euler).max() < 1e-8
    assert out.leash_tension == pytest.approx(r.static.leash_tension, rel=1e-6)


# --- Table 4.2: mean tensions -----------------------------------------------------------
#: stated tolerances (relative) per flight: leash, tethers (see docs/validation.md)
TOL_4_2 = {"2004_03_11": (0.15, 0.05), "2004_03_23": (0.10, 0.50),
           "2004_04_21": (0.05, 0.20), "2004_06_15": (0.15, 0.45)}


@pytest.mark.parametrize("name", list(TABLE_4_2))
def test_mean_tensions_table_4_2(statics, name):
    r = statics[name]
    ref = TABLE_4_2[name]
    tol_l, tol_t = TOL_4_2[name]
    assert r.leash_tension == pytest.approx(ref[0], rel=tol_l)
    assert r.static.tether_tension_top == pytest.approx(ref[1:], rel=tol_t)


def test_tension_ordering_matches_table_4_2(statics):
    """Whatever the magnitudes, the tether that carries most / least is the measured one."""
    for name, r in statics.items():
        assert np.argmax(r.static.tether_tension_top) == np.argmax(TABLE_4_2[name][1:])
        assert np.argmin(r.static.tether_tension_top) == np.argmin(TABLE_4_2[name][1:])


def test_flight_4_tensions_are_not_a_static_equilibrium_of_the_measured_geometry(statics):
    """Why flight 4 differs: with R_B = 400 m at 173 m the tethers leave the platform ~25°
    below the horizontal, so the measured tensions' vertical components (1480 N) cannot
    carry the measured 2627 N leash. The discrepancy is in the data or the geometry."""
    r = statics["2004_06_15"]
    nodes = r.static.tether_nodes
    top_dir = nodes[:, -2] - nodes[:, -1]
    sin_el = -top_dir[:, 2] / np.linalg.norm(top_dir, axis=1)
    measured_vertical = np.dot(sin_el, TABLE_4_2["2004_06_15"][1:])
    assert measured_vertical < 0.6 * TABLE_4_2["2004_06_15"][0]


# --- Table 4.4: mean aerostat position and leash angle ---------------------------------
@pytest.mark.parametrize("name", list(TABLE_4_4))
def test_mean_aerostat_position_table_4_4(statics, name):
    r = statics[name]
    (x, y, z), gamma = TABLE_4_4[name]
    # height: within 1.5 % (leash 160 m + trim offset), cm and leash top bracket it
    assert r.attachment[2] < z + 1.0 and r.cm[2] > z - 1.0
    assert r.cm[2] == pytest.approx(z, rel=0.015)
    # horizontal position within 16 m of the measured mean (the thesis' own simulation:
    # within 5 m); our blow-down is larger than measured
    assert np.hypot(r.cm[0] - x, r.cm[1] - y) < 16.0
    # leash angle: within 3 degrees
    assert r.leash_angle_deg == pytest.approx(gamma, abs=3.0)


@pytest.mark.parametrize("name", list(TABLE_4_4_SIM_TL))
def test_mean_leash_tension_matches_the_thesis_simulation(statics, name):
    """Same model, same inputs: our static leash tension is within 2.5 % of the thesis'
    simulated mean (Table 4.4, 'Sim.'), although both are 10 % under flight 1's data."""
    assert statics[name].leash_tension == pytest.approx(TABLE_4_4_SIM_TL[name], rel=0.025)


# --- Table 4.7: mean leash tension of the two comparison aerostats -----------------------
def _part(name: str) -> AerostatParams:
    body = dict(load_parts(default_config_dir()).aerostats[name])
    extra = {(k[:-4] + "_rad" if k.endswith("_deg") else k):
             (math.radians(v) if k.endswith("_deg") else v)
             for k, v in body.items() if isinstance(v, float)}
    return AerostatParams(name, AerostatModel(body["model"]), float(body["net_lift_N"]),
                          float(body["total_mass_kg"]), 0.0, extra)


@pytest.mark.parametrize(("name", "U", "T_L"), [
    (part, _tv("table_4_6", f"{case}.wind_speed"), _tv("table_4_7", f"{case}.{shape}.T_L"))
    for shape, part in (("streamlined", "streamlined_light"), ("sphere", "sphere"))
    for case in ("case_1", "case_2")])
def test_leash_tension_table_4_7(name, U, T_L):
    """Zenith 0, wind U at the aerostat (cases 1, 2): the mean leash tension is the
    magnitude of the trim force; within 2.5 %."""
    P = A.pack_params(_part(name), Environment(g=9.81, rho_air=1.2), 1.2)
    tr = A.aerostat_trim(np.array([-U, 0.0, 0.0]), P)
    assert np.linalg.norm(tr.force) == pytest.approx(T_L, rel=0.025)


def test_sphere_vortex_shedding_reaches_its_target_amplitude():
    """Section 4.3.2: the force is tuned to a target transverse oscillation; on the sphere
    pendulum (160 m elastic leash to a fixed point, 5 m/s) the steady oscillation
    amplitude is the target 0.5 D within 5 %."""
    P = A.pack_params(_part("sphere"), Environment(g=9.81, rho_air=1.2), 1.2)
    U = 5.0
    info = A.set_vortex_shedding(P, U)
    wind = np.array([-U, 0.0, 0.0])
    tr = A.aerostat_trim(wind, P)
    f = leash_pendulum_rhs(tr, P, wind)

    s, t, dt, ys = tr.state(np.zeros(3)), 0.0, 0.05, []
    for _ in range(int(450 / dt)):
        k1 = f(t, s)
        k2 = f(t + dt / 2, s + dt / 2 * k1)
        k3 = f(t + dt / 2, s + dt / 2 * k2)
        k4 = f(t + dt, s + dt * k3)
        s = s + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        t += dt
        if t > 250.0:
            ys.append(s[3])
    amp = 0.5 * (max(ys) - min(ys))
    assert amp == pytest.approx(info["amplitude_m"], rel=0.05)
    assert info["amplitude_m"] == pytest.approx(0.5 * 10.15)


# --- passive flights in turbulent wind (Tables 4.2 / 4.4) -------------------------------------
def wind_with_ratios(sc: Scenario, duration: float, lateral: float,
                     vertical: float) -> WindField:
    """The scenario's wind (same seed stream) with σ_v/σ_u and σ_w/σ_u fixed at every
    height instead of eq. 3.27 as printed (σ_v/σ_u = 0.8 + h/100 is 4.2 at the aerostat)."""
    w = replace(sc.wind, vertical_ratio=vertical, lateral_ratio=lateral)
    steady = build_wind_field(w.without_turbulence())
    g = generate_gusts(w, duration=duration + 10.0, rng=rng_for(sc.simulation.seed, "wind"),
                       z_max=w.boundary_layer_height)
    a = steady.arrays
    arrays = WindArrays(a.profile, np.array([g.dz, g.dt, a.grid[2], a.grid[3], g.t_offset]),
                        a.mean_table, np.ascontiguousarray(1.0 / g.advection), g.records,
                        np.ascontiguousarray(g.boost), a.trend_t, a.trend_f)
    return WindField(arrays, {**steady.metadata, **g.metadata})


@dataclass(frozen=True)
class FlightStats:
    plat_std: np.ndarray  # (3,) [m]
    aero_std: np.ndarray  # (3,) [m]
    euler_std_deg: np.ndarray  # (3,)
    leash_mean: float
    leash_std: float
    tether_std: np.ndarray  # (3,) [N]

    @staticmethod
    def horizontal(std: np.ndarray) -> float:
        """Per-axis RMS of the x and y standard deviations (Table 4.2's 'horiz.')."""
        return horizontal_sigma(std[0], std[1])

    @property
    def reduction_h(self) -> float:
        return 100.0 * (1.0 - self.horizontal(self.plat_std) / self.horizontal(self.aero_std))


def passive_flight(name: str, duration: float, skip: float = 60.0) -> FlightStats:
    sc = load_scenario(SCEN / f"flight_{name}.yaml")
    pl = Plant(sc, wind=wind_with_ratios(sc, duration, lateral=1.0, vertical=0.5))
    n, chunk = round(duration / sc.simulation.dt), 20000
    rec: dict[str, list[np.ndarray]] = {k: [] for k in ("p", "a", "e", "tl", "t")}
    for i in range(0, n, chunk):
        m = min(chunk, n - i)
        o = pl.advance(np.zeros((m, 3)), np.zeros((m, 3)))
        for k, v in (("p", o.platform_position), ("a", o.aerostat_position),
                     ("e", o.aerostat_euler), ("tl", o.leash_tension),
                     ("t", o.tether_tension_top)):
            rec[k].append(v[::10])
    cat = {k: np.concatenate(v)[int(skip / (10 * sc.simulation.dt)):] for k, v in rec.items()}
    return FlightStats(cat["p"].std(0), cat["a"].std(0), np.degrees(cat["e"].std(0)),
                       float(cat["tl"].mean()), float(cat["tl"].std()), cat["t"].std(0))


#: Table 4.4 'Exp.': platform σ (x, y, z), aerostat σ (x, y, z) [m], σ (φ, θ, ψ) [deg],
#: σ_TL, σ_T1..3 [N]
TABLE_4_4_STATS = {
    name: tuple(tuple(_tv("table_4_4", f"{FLIGHT_KEYS[name]}.{k}.exp") for k in keys)
                if isinstance(keys, tuple) else _tv("table_4_4", f"{FLIGHT_KEYS[name]}.{keys}.exp")
                for keys in (("platform_sigma_x", "platform_sigma_y", "platform_sigma_z"),
                             ("aerostat_sigma_x", "aerostat_sigma_y", "aerostat_sigma_z"),
                             ("sigma_phi", "sigma_theta", "sigma_psi"), "sigma_T_L",
                             ("sigma_T_1", "sigma_T_2", "sigma_T_3")))
    for name in ("2004_03_11", "2004_04_21")}

@pytest.fixture(scope="module")
def flights_turbulent() -> dict[str, FlightStats]:
    return {name: passive_flight(name, 600.0) for name in TABLE_4_4_STATS}


@pytest.mark.slow
@pytest.mark.parametrize("name", list(TABLE_4_4_STATS))
def test_passive_flight_statistics_table_4_4(flights_turbulent, name):
    """10 min of turbulent wind with σ_v = σ_u, σ_w = σ_u/2 (see docs/validation.md):
    every standard deviation within a factor 3 of the measured one, except the aerostat
    yaw of flight 3 (measured 11.8°, the thesis' simulation 2.4°)."""
    s = flights_turbulent[name]
    plat, aero, eul, sTL, sT = TABLE_4_4_STATS[name]
    for ours, ref in ((s.plat_std, plat), (s.aero_std, aero), (s.euler_std_deg[:2], eul[:2]),
                      (s.tether_std, sT), (np.array([s.leash_std]), np.array([sTL]))):
        ratio = np.asarray(ours) / np.asarray(ref)
        assert np.all((ratio > 1 / 3) & (ratio < 3)), (ours, ref)
    if name == "2004_03_11":
        assert eul[2] / 3 < s.euler_std_deg[2] < 3 * eul[2]


@pytest.mark.slow
def test_passive_flight_motion_reduction(flights_turbulent):
    """Tables 4.2: the platform moves two orders of magnitude less than the aerostat
    horizontally (99.3 % flight 1, 97.7 % flight 3)."""
    for s in flights_turbulent.values():
        assert s.reduction_h > 97.0


# --- vertical bounce mode (section 5.3, Table 5.4) ----------------------------------------
def bounce_mode(U: float) -> dict[str, float]:
    """The in-phase, mostly vertical platform/aerostat mode of the full linear model of
    the zenith-0 'symmetric' scenario in a steady wind U at the platform [m/s]."""
    from lar_sim_node.analysis.linearize import linearize

    sc = load_scenario(SCEN / "symmetric.yaml")
    sc = replace(sc, wind=replace(sc.wind, speed=U))
    lm = linearize(sc, full=True)
    n = len(lm.x0)
    zp_row, za_row = lm.platform_rows[5], n - 12 + 5
    ev, V = np.linalg.eig(lm.A)
    found = []
    for k in np.where(ev.imag > 1e-9)[0]:
        v = V[:, k] / np.linalg.norm(V[[zp_row, za_row], k])
        f = ev[k].imag / (2 * np.pi)
        phase = abs(np.angle(v[zp_row] / v[za_row]))
        if 0.05 < f < 0.3 and abs(v[za_row]) > 0.3 and phase < math.radians(20):
            found.append({"freq_hz": f, "zeta": -ev[k].real / abs(ev[k]), "n": n,
                          "ratio": abs(v[zp_row] / v[za_row]), "phase_deg": math.degrees(phase),
                          "pitch_per_m": abs(v[n - 12 + 9] / v[za_row])})
    assert found
    # heave, not the aerostat's pitch-heave mode (which has ~10x the pitch per metre)
    return min(found, key=lambda m: m["pitch_per_m"])


@pytest.mark.slow
def test_vertical_bounce_mode_table_5_4():
    """Table 5.4: 0.137 Hz, ζ = 0.17, z_p/z_A = 0.76, in phase, 186 states. Ours: within
    15 % in frequency and 10 % in amplitude ratio; the damping is aerodynamic (it grows
    with the wind) and brackets the thesis' 0.17 between calm and 3 m/s (the thesis does
    not state its wind)."""
    f_d, zeta, ratio = (thesis_value("table_5_4", k).value
                        for k in ("frequency", "damping_ratio", "zp_over_zA"))
    calm, m3, m5 = bounce_mode(0.5), bounce_mode(3.0), bounce_mode(5.0)
    assert m5["n"] == 186
    for m in (calm, m3, m5):
        assert m["freq_hz"] == pytest.approx(f_d, rel=0.15)
        assert m["ratio"] == pytest.approx(ratio, rel=0.10)
    assert calm["zeta"] < zeta < m3["zeta"] < m5["zeta"]
