"""Tests of the YAML configuration layer: parts, scenarios, ``--set`` overrides, validation.

Reference values are the thesis tables the files transcribe (Tables 2.2, 3.3, 4.1, 4.2,
4.5, 5.1-5.3); derived values are checked against hand calculations.
"""

from __future__ import annotations

import argparse
import math
import shutil
from pathlib import Path

import numpy as np
import pytest

from lar_sim_node.config.loader import (
    add_scenario_arguments,
    apply_overrides,
    available_scenarios,
    default_config_dir,
    drag_area,
    load_parts,
    load_scenario,
    parse_override,
    read_yaml,
    resolve_scenario_path,
    scenario_from_args,
    validate_field,
)
from lar_sim_node.errors import LarConfigError
from lar_sim_node.model.scenario import AerostatModel, LeashForceMode
from lar_sim_node.studies.thesis import thesis_value

CONFIG = default_config_dir()
SCENARIOS = CONFIG / "scenarios"

EXPECTED_SCENARIOS = [
    "calm", "flight_2004_03_11", "flight_2004_03_23", "flight_2004_04_21", "flight_2004_06_15",
    "flight_2005_05_06", "flight_2005_05_27", "symmetric",
]

SPRING_2004 = {"flight_2004_03_11": 1, "flight_2004_03_23": 2, "flight_2004_04_21": 3,
               "flight_2004_06_15": 4}
"""The Spring 2004 scenarios and their flight number in Tables 4.1 and 4.2."""


def _spring_2004(name: str, focal: float) -> tuple[object, ...]:
    """A row of FLIGHTS from Tables 4.1 (geometry, net lift) and 4.2 (wind) of the thesis.

    ``focal`` is not printed by the thesis: the scenario's input, chosen so that
    focal·cos(zenith) gives Table 4.1's platform height (checked below)."""
    k = SPRING_2004[name]

    def t41(key: str) -> float:
        return thesis_value("table_4_1", f"flight_{k}.{key}").value

    def t42(key: str) -> float:
        return thesis_value("table_4_2", f"flight_{k}.{key}").value

    return (name, "plasma_6mm", t41("base_radius"), t41("zenith"), t41("azimuth"), focal,
            t41("net_lift"), t42("wind_speed"), t42("wind_direction"),
            t42("turbulence_intensity"), ("none", 0, 0, 0))


# file, tether, R_B [m], zenith [deg], azimuth [deg], focal [m], net lift [N], U [m/s],
# direction [deg], turbulence intensity, controller (name, kp, ki, kd). The 2004 flights
# from the thesis' tables; the 2005 flights, symmetric and calm echo their scenario files
# (configuration inputs: the thesis gives R_B, zenith and the field gains in the text of
# chapter 5, and the net lift, focal length and direction are assumed; see the YAML).
FLIGHTS = [
    _spring_2004("flight_2004_03_11", 175.5),
    _spring_2004("flight_2004_03_23", 178.0),
    _spring_2004("flight_2004_04_21", 171.7),
    _spring_2004("flight_2004_06_15", 172.9),
    ("flight_2005_05_06", "plasma_5mm", 364, 0, 0, 175.0, 2178.2, 1.2, 180, 0.21,
     ("pid", 0.3, 0.05, 0.05)),
    ("flight_2005_05_27", "plasma_5mm", 364, 50, -40, 175.0, 2178.2, 4.0, 180, 0.23,
     ("pid", 0.4, 0.0, 0.0)),
    ("symmetric", "plasma_5mm", 400, 0, 0, 175.0, 2178.2, 5.0, 180, 0.14,
     ("pid", 0.3, 0.05, 0.05)),
    ("calm", "plasma_5mm", 400, 0, 0, 175.0, 2178.2, 0.0, 180, 0.0, ("none", 0, 0, 0)),
]

# Table 4.1 platform heights: focal_length * cos(zenith) must give them back
PLATFORM_HEIGHT = {name: thesis_value("table_4_1", f"flight_{k}.platform_height").value
                   for name, k in SPRING_2004.items()}


@pytest.fixture
def config_copy(tmp_path: Path) -> Path:
    """A writable copy of the shipped config/ directory."""
    dst = tmp_path / "config"
    shutil.copytree(CONFIG, dst)
    return dst


def write(path: Path, text: str) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text, encoding="utf-8")
    return path


MINIMAL = """\
tether: plasma_5mm
aerostat: bob
geometry: {base_radius_m: 400, zenith_deg: 50, focal_length_m: 175}
wind: {speed_mps: 3.0}
"""


# ------------------------------------------------------------------ every file loads
def test_every_scenario_file_is_listed_and_loads() -> None:
    listed = available_scenarios()
    assert set(EXPECTED_SCENARIOS) <= set(listed)
    assert listed == sorted(listed)
    for name in listed:
        load_scenario(SCENARIOS / f"{name}.yaml")  # every shipped scenario loads
    for name in EXPECTED_SCENARIOS:
        sc = load_scenario(SCENARIOS / f"{name}.yaml")
        assert sc.name == name
        assert sc.source_path == str(SCENARIOS / f"{name}.yaml")
        assert sc.simulation.duration == 60.0 and sc.simulation.seed == 0
        assert sc.simulation.dt == 0.001
        assert sc.discretization.tether_elements == 10
        assert sc.discretization.leash_elements == 2
        assert sc.leash.name == "leash_12mm" and sc.leash_length == 160.0


@pytest.mark.parametrize(("name", "tether", "rb", "ze", "az", "focal", "lift", "u", "wdir", "ti",
                          "ctrl"), FLIGHTS, ids=[f[0] for f in FLIGHTS])
def test_scenario_values_match_thesis_tables(name: str, tether: str, rb: float, ze: float,
                                             az: float, focal: float, lift: float, u: float,
                                             wdir: float, ti: float,
                                             ctrl: tuple[str, float, float, float]) -> None:
    sc = load_scenario(SCENARIOS / f"{name}.yaml")
    g = sc.geometry
    assert sc.tether.name == tether
    assert g.n_tethers == 3
    assert g.base_radius == rb
    assert g.zenith == pytest.approx(math.radians(ze), abs=1e-12)
    assert g.azimuth == pytest.approx(math.radians(az), abs=1e-12)
    assert g.focal_length == pytest.approx(focal)
    assert g.first_winch_bearing == pytest.approx(math.radians(20.0))
    assert sc.aerostat.net_lift == pytest.approx(lift)
    assert sc.wind.speed == pytest.approx(u)
    assert sc.wind.direction == pytest.approx(math.radians(wdir))
    assert sc.wind.turbulence_intensity == pytest.approx(ti)
    assert sc.wind.gamma == 0.30 and sc.wind.boundary_layer_height == 500.0
    # the anemometer is on the platform: the reference height is the platform's height
    assert sc.wind.reference_height == pytest.approx(g.platform_target()[2], abs=0.06)
    cname, kp, ki, kd = ctrl
    assert sc.controller["name"] == cname
    assert sc.controller["rate_hz"] == 10.0
    if cname == "pid":
        assert (sc.controller["kp"], sc.controller["ki"], sc.controller["kd"]) == (kp, ki, kd)


@pytest.mark.parametrize(("name", "height"), sorted(PLATFORM_HEIGHT.items()))
def test_focal_length_and_zenith_reproduce_table_4_1_platform_height(name: str,
                                                                     height: float) -> None:
    target = load_scenario(SCENARIOS / f"{name}.yaml").geometry.platform_target()
    assert target[2] == pytest.approx(height, abs=0.06)


def test_degrees_are_converted_to_radians() -> None:
    sc = load_scenario(SCENARIOS / "flight_2004_03_23.yaml")
    assert sc.geometry.zenith == pytest.approx(0.5061454830783556)  # 29 deg
    assert sc.geometry.azimuth == pytest.approx(-0.6981317007977318)  # -40 deg
    assert sc.wind.direction == pytest.approx(3.543018381548489)  # 203 deg
    # the platform sits toward azimuth -40 deg: +X (north) and -Y (east)
    x, y, _ = sc.geometry.platform_target()
    assert math.degrees(math.atan2(y, x)) == pytest.approx(-40.0)
    assert sc.aerostat.extra["fin_roll_rad"] == 0.0
    assert "fin_roll_deg" not in sc.aerostat.extra


def test_winches_stand_at_20_minus100_and_140_deg() -> None:
    """The convention: winch i at first_winch_bearing - i*360/n (README, Table 4.2)."""
    w = load_scenario(SCENARIOS / "flight_2004_03_23.yaml").geometry.winch_positions()
    bearings = np.degrees(np.arctan2(w[:, 1], w[:, 0]))
    np.testing.assert_allclose(bearings, [20.0, -100.0, 140.0], atol=1e-9)
    np.testing.assert_allclose(np.hypot(w[:, 0], w[:, 1]), 250.0)
    np.testing.assert_allclose(w[:, 2], 0.0)


def test_calm_is_tether_only_with_vertical_net_lift_at_top_node() -> None:
    sc = load_scenario(SCENARIOS / "calm.yaml")
    assert sc.aerostat.model is AerostatModel.PRESCRIBED
    assert sc.aerostat.name == "bob"
    assert sc.leash_force.mode is LeashForceMode.TOP
    assert sc.leash_force.steady == (0.0, 0.0, 2178.2)
    assert sc.wind.speed == 0.0 and sc.wind.turbulence_intensity == 0.0
    assert sc.controller["name"] == "none"


def test_flight_scenarios_fly_the_streamlined_bob() -> None:
    for name in EXPECTED_SCENARIOS[1:]:
        sc = load_scenario(SCENARIOS / f"{name}.yaml")
        assert sc.aerostat.model is AerostatModel.STREAMLINED
        assert sc.aerostat.total_mass == 434.7
        assert sc.leash_force.steady is None


# ------------------------------------------------------------------ parts and derived values
def test_tether_properties_against_hand_calculation() -> None:
    sym = load_scenario(SCENARIOS / "symmetric.yaml")
    ea = sym.tether.EA
    assert ea == pytest.approx(38e9 * math.pi * 0.0025**2)
    assert ea == pytest.approx(746_128.3, rel=1e-6)
    assert sym.tether.linear_density == pytest.approx(840 * math.pi * 0.005**2 / 4, rel=1e-3)
    assert sym.tether.damping_bl == 20000.0 and sym.tether.drag_coefficient == 1.2
    six = load_scenario(SCENARIOS / "flight_2004_03_11.yaml").tether
    assert six.linear_density == pytest.approx(840 * math.pi * 0.006**2 / 4, rel=1e-3)
    ea6 = six.EA
    assert ea6 == pytest.approx(38e9 * math.pi * 0.003**2)
    leash = sym.leash
    assert (leash.diameter, leash.core_diameter, leash.youngs_modulus) == (0.012, 0.006, 23.8e9)
    ea_leash = leash.EA
    assert ea_leash == pytest.approx(23.8e9 * math.pi * 0.003**2)  # 672.9 kN
    assert leash.linear_density == pytest.approx(20.0 / 175.0, rel=0.01)


def test_table_2_2_materials_and_break_strength() -> None:
    parts = load_parts(CONFIG)
    plasma = parts.materials["plasma"]
    assert (plasma["density_kg_m3"], plasma["ultimate_stress_Pa"],
            plasma["youngs_modulus_Pa"]) == (840.0, 1.26e9, 38e9)
    assert set(parts.materials) == {"kevlar_49", "spectra", "plasma", "vectran", "steel"}
    assert parts.materials["steel"]["density_kg_m3"] == 4400.0
    # section 2.4: 35.6 kN for 6 mm is S_b * pi d^2 / 4
    assert parts.line_types["plasma_6mm"]["break_strength_N"] == pytest.approx(
        1.26e9 * math.pi * 0.003**2, rel=1e-3)


def test_bob_drag_area_and_table_3_3_consistency() -> None:
    sc = load_scenario(SCENARIOS / "symmetric.yaml")
    hand = 0.05 * 59.4 + 3 * 30.0 * 0.098 + 0.55 * 2.7 * 1.2  # hull + fins + accessories
    assert sc.aerostat.drag_area == pytest.approx(hand)
    assert sc.aerostat.drag_area == pytest.approx(13.572)
    x = sc.aerostat.extra
    assert x["accessory_drag_coefficient"] == sc.tether.drag_coefficient
    # Table 3.3: buoyancy - weight = net lift, and the masses add up
    assert x["buoyancy_N"] - sc.aerostat.total_mass * sc.environment.g == pytest.approx(
        2178.2, abs=0.1)
    assert x["helium_mass_kg"] + x["air_mass_kg"] + x["envelope_mass_kg"] == pytest.approx(434.7)
    for key, value in {"Ixx_kg_m2": 3184, "Iyy_kg_m2": 10011, "Izz_kg_m2": 9808,
                       "Ixz_kg_m2": 641, "k1": 0.16, "k3": 0.76, "eta_k": 1.27, "Cdc_h": 0.28,
                       "I1_m2": 20.4, "I3_m3": -170.5, "J1_m2": 75.8, "J2_m3": 434.4,
                       "fin_aspect_ratio": 2.18, "fin_CL_alpha": 2.0, "fin_CD0": 0.098,
                       "length_m": 18.0, "diameter_m": 7.7, "volume_m3": 530.0}.items():
        assert x[key] == value, key


def test_fin_cd0_reproduces_eq_3_18() -> None:
    """Table 3.3's C_D0 = 0.098 from eq. 3.18 with c = 3.9 m, t = 1.0 m, C_f = 0.005."""
    x = load_scenario(SCENARIOS / "symmetric.yaml").aerostat.extra
    c, t, cf = x["fin_chord_m"], x["fin_thickness_m"], x["fin_Cf_turb"]
    assert cf * (4 + 2 * c / t + 120 * (t / c) ** 2) == pytest.approx(x["fin_CD0"], abs=0.002)


def test_comparison_aerostats_of_table_4_5() -> None:
    parts = load_parts(CONFIG)
    sphere = parts.aerostats["sphere"]
    assert sphere["model"] == "sphere"
    assert drag_area(sphere, 1.2) == pytest.approx(0.55 * math.pi * 10.15**2 / 4)
    assert sphere["net_lift_N"] == pytest.approx(375 * 9.81, abs=0.1)
    assert (sphere["cd_supercritical"], sphere["cd_subcritical"]) == (0.55, 0.65)
    light = parts.aerostats["streamlined_light"]
    assert light["net_lift_N"] == pytest.approx(299 * 9.81, abs=0.1)
    assert light["envelope_mass_kg"] == 181.0 and light["length_m"] == 18.4
    assert light["Cd_h0"] == 0.05 and light["fin_area_m2"] == 30.0  # inherited from bob
    assert "base" not in light
    assert light["buoyancy_N"] - light["total_mass_kg"] * 9.81 == pytest.approx(
        light["net_lift_N"], abs=0.5)


def test_sphere_scenario_via_override() -> None:
    sc = load_scenario(SCENARIOS / "symmetric.yaml", ["aerostat.name=sphere",
                                                      "aerostat.net_lift_N=3678.8"])
    assert sc.aerostat.model is AerostatModel.SPHERE
    assert sc.aerostat.drag_area == pytest.approx(44.50, abs=0.01)
    assert sc.aerostat.total_mass == 304.0


def test_flying_a_model_needs_its_keys() -> None:
    with pytest.raises(LarConfigError, match=r"aerostat.Cd_h0: missing or null for model "
                                             r"'streamlined' \(aerostat 'sphere'\)"):
        load_scenario(SCENARIOS / "symmetric.yaml", ["aerostat.name=sphere",
                                                     "aerostat.model=streamlined"])
    # prescribed keeps the part's own model for the drag area
    sc = load_scenario(SCENARIOS / "symmetric.yaml", ["aerostat.name=sphere",
                                                      "aerostat.model=prescribed"])
    assert sc.aerostat.model is AerostatModel.PRESCRIBED
    assert sc.aerostat.drag_area == pytest.approx(0.55 * math.pi * 10.15**2 / 4)


def test_platform_winch_environment_parts() -> None:
    sc = load_scenario(SCENARIOS / "symmetric.yaml")
    assert (sc.platform.mass, sc.platform.diameter, sc.platform.drag_coefficient) == (
        17.9, 0.8, 0.4)
    w = sc.winch
    assert (w.zeta, w.omega_n, w.max_speed, w.max_accel, w.rate_hz, w.watchdog_s) == (
        0.44, 200.0, 0.23, 5.0, 500.0, 0.5)
    assert (sc.environment.g, sc.environment.rho_air) == (9.81, 1.2)
    assert (sc.simulation.gps_sigma, sc.simulation.payout_sigma) == (0.005, 0.001)


# ------------------------------------------------------------------ overrides
def test_set_overrides_nested_list_and_part_keys() -> None:
    sc = load_scenario(SCENARIOS / "symmetric.yaml", [
        "wind.speed_mps=3.2",
        "geometry.zenith_deg=10",
        "geometry.n_tethers=4",
        "leash_force.steady_N=[0, 0, 2000.5]",
        "aerostat.model=prescribed",
        "aerostat.net_lift_N=1999",
        "tether=plasma_6mm",
        "tether.drag_coefficient=1.0",
        "platform.drag_coefficient=0.15",
        "controller.kp=0.75",
        "simulation.seed=7",
        "wind.trend=[[0, 1.0], [30, 1.2]]",
    ])
    assert sc.wind.speed == 3.2
    assert sc.geometry.zenith == pytest.approx(math.radians(10))
    assert sc.geometry.n_tethers == 4
    assert sc.leash_force.steady == (0.0, 0.0, 2000.5)
    assert sc.aerostat.model is AerostatModel.PRESCRIBED and sc.aerostat.net_lift == 1999.0
    assert sc.tether.name == "plasma_6mm" and sc.tether.drag_coefficient == 1.0
    assert sc.aerostat.extra["accessory_drag_coefficient"] == 1.0
    assert sc.platform.drag_coefficient == 0.15 and sc.platform.mass == 17.9
    assert sc.controller["kp"] == 0.75 and sc.controller["ki"] == 0.05
    assert sc.simulation.seed == 7
    assert sc.wind.trend == ((0.0, 1.0), (30.0, 1.2))


def test_apply_overrides_copies_and_creates_sections() -> None:
    raw = {"aerostat": "bob", "wind": {"speed_mps": 1.0}}
    out = apply_overrides(raw, ["wind.speed_mps=2", "aerostat.net_lift_N=10",
                                "simulation.duration_s=5", "name=x"])
    assert raw == {"aerostat": "bob", "wind": {"speed_mps": 1.0}}  # input untouched
    assert apply_overrides(raw, "wind.speed_mps=4") == {"aerostat": "bob",
                                                         "wind": {"speed_mps": 4}}
    assert out == {"aerostat": {"name": "bob", "net_lift_N": 10}, "wind": {"speed_mps": 2},
                   "simulation": {"duration_s": 5}, "name": "x"}


@pytest.mark.parametrize(("text", "path", "value"), [
    ("wind.speed_mps=3.2", ("wind", "speed_mps"), 3.2),
    ("leash_force.steady_N=[0,0,1]", ("leash_force", "steady_N"), [0, 0, 1]),
    ("controller.name=pid", ("controller", "name"), "pid"),
    ("leash_force.steady_N=null", ("leash_force", "steady_N"), None),
    ("tether.youngs_modulus_Pa=38e9", ("tether", "youngs_modulus_Pa"), 38e9),
    (" geometry.n_tethers = 5", ("geometry", "n_tethers"), 5),
])
def test_parse_override_values_are_yaml(text: str, path: tuple[str, ...], value: object) -> None:
    assert parse_override(text) == (path, value)


def test_cli_helpers_parse_scenario_and_repeated_set() -> None:
    parser = argparse.ArgumentParser()
    add_scenario_arguments(parser)
    args = parser.parse_args(["symmetric", "--set", "wind.speed_mps=2",
                              "--set", "geometry.n_tethers=6"])
    sc = scenario_from_args(args)
    assert sc.name == "symmetric" and sc.wind.speed == 2.0 and sc.geometry.n_tethers == 6
    assert scenario_from_args(parser.parse_args([str(SCENARIOS / "calm.yaml")])).name == "calm"


def test_bare_scenario_name_resolves_to_config_scenarios() -> None:
    assert resolve_scenario_path("calm") == SCENARIOS / "calm.yaml"
    with pytest.raises(LarConfigError, match=r"symetric: no such scenario .*did you mean "
                                             r"'symmetric'\?.*available: calm, .*flight_2004"):
        resolve_scenario_path("symetric")


# ------------------------------------------------------------------ defaults and fallbacks
def test_minimal_scenario_gets_documented_defaults(config_copy: Path) -> None:
    sc = load_scenario(write(config_copy / "scenarios" / "mini.yaml", MINIMAL))
    assert sc.name == "mini" and sc.description == ""
    assert sc.geometry.n_tethers == 3 and sc.geometry.azimuth == 0.0
    assert sc.geometry.first_winch_bearing == 0.0
    assert sc.leash.name == "leash_12mm" and sc.leash_length == 160.0
    # reference height defaults to the platform's height: 175 cos 50 deg
    assert sc.wind.reference_height == pytest.approx(175 * math.cos(math.radians(50)))
    assert sc.wind.direction == pytest.approx(math.pi)
    assert sc.controller == {"name": "none", "rate_hz": 10.0}
    assert sc.aerostat.net_lift == 2178.2  # the part's value


def test_parts_dir_is_the_scenarios_parent_or_explicit(config_copy: Path, tmp_path: Path) -> None:
    tethers = config_copy / "tethers.yaml"
    tethers.write_text(tethers.read_text().replace("drag_coefficient: 1.2  ",
                                                   "drag_coefficient: 1.1  "))
    sc = load_scenario(write(config_copy / "scenarios" / "mini.yaml", MINIMAL))
    assert sc.tether.drag_coefficient == 1.1  # the copy's parts, not the repository's
    elsewhere = write(tmp_path / "elsewhere" / "s.yaml", MINIMAL)
    assert load_scenario(elsewhere, parts_dir=config_copy).tether.drag_coefficient == 1.1
    assert load_scenario(elsewhere).tether.drag_coefficient == 1.2  # falls back to the repo


def test_line_type_derives_density_and_modulus_from_material(config_copy: Path) -> None:
    write(config_copy / "tethers.yaml", """\
materials:
  plasma: {density_kg_m3: 840, ultimate_stress_Pa: 1.26e9, youngs_modulus_Pa: 38e9}
line_types:
  plasma_5mm: {material: plasma, diameter_m: 0.005, core_diameter_m: 0.005,
               drag_coefficient: 1.2, damping_bl_Ns: 20000}
  leash_12mm: {diameter_m: 0.012, core_diameter_m: 0.006, youngs_modulus_Pa: 23.8e9,
               linear_density_kg_m: 0.114, drag_coefficient: 1.2, damping_bl_Ns: 20000}
""")
    sc = load_scenario(write(config_copy / "scenarios" / "mini.yaml", MINIMAL))
    assert sc.tether.youngs_modulus == 38e9
    assert sc.tether.linear_density == pytest.approx(840 * math.pi * 0.005**2 / 4)


def test_controller_section_uses_the_controllers_own_parameter_table() -> None:
    sc = load_scenario(SCENARIOS / "symmetric.yaml", ["controller.derivative_filter_tau=0.1",
                                                      "controller.anti_windup=back_calculation"])
    assert sc.controller == {"name": "pid", "rate_hz": 10.0, "kp": 0.3, "ki": 0.05, "kd": 0.05,
                             "derivative_filter_tau": 0.1, "anti_windup": "back_calculation"}
    # gains not given keep lar_controller's defaults: the loader adds none
    assert load_scenario(SCENARIOS / "calm.yaml", ["controller.name=pid"]).controller == {
        "name": "pid", "rate_hz": 10.0}
    # switching a tuned scenario off keeps the file valid and drops the gains
    assert load_scenario(SCENARIOS / "symmetric.yaml", ["controller.name=none"]).controller == {
        "name": "none", "rate_hz": 10.0}
    with pytest.raises(LarConfigError, match=r"controller.kpp: unknown key \(valid keys: name, "
                                             r"rate_hz\) for controller 'none'"):
        load_scenario(SCENARIOS / "calm.yaml", ["controller.kpp=1"])
    with pytest.raises(LarConfigError, match=r"controller.name: unknown controller 'lqr' \(did "
                                             r"you mean 'lqg'\? available: ff_lqg, ff_pid, lqg, "
                                             r"none, pid\)"):
        load_scenario(SCENARIOS / "symmetric.yaml", ["controller.name=lqr"])
    with pytest.raises(LarConfigError, match=r"controller.anti_windup: pid: parameter "
                                             r"'anti_windup' must be one of"):
        load_scenario(SCENARIOS / "symmetric.yaml", ["controller.anti_windup=sometimes"])
    with pytest.raises(LarConfigError, match=r"controller.ff_scale: unknown key .* for "
                                             r"controller 'pid'"):
        load_scenario(SCENARIOS / "symmetric.yaml", ["controller.ff_scale=0.5"])


def test_validate_field_for_parameter_callbacks() -> None:
    assert validate_field("wind.speed_mps", 3) == 3.0
    assert validate_field("controller.kp", 0.4) == 0.4
    with pytest.raises(LarConfigError, match=r"<parameter>: controller.kp: pid: parameter 'kp' "
                                             r"must be >= 0"):
        validate_field("controller.kp", -1.0)
    with pytest.raises(LarConfigError, match=r"wind.sped_mps: unknown key \(did you mean "
                                             r"'speed_mps'\?\)"):
        validate_field("wind.sped_mps", 1.0)


# ------------------------------------------------------------------ bad input: one clear line
@pytest.mark.parametrize(("override", "match"), [
    ("wind.sped_mps=3",
     r"symmetric.yaml: wind.sped_mps: unknown key \(did you mean 'speed_mps'\?\)"),
    ("geometry.n_tether=3", r"geometry.n_tether: unknown key \(did you mean 'n_tethers'\?\)"),
    ("platform.mas_kg=3", r"platform.mas_kg: unknown key \(did you mean 'mass_kg'\?\)"),
    ("controller.kpp=1", r"controller.kpp: unknown key \(did you mean 'kp'\?\)"),
    ("foo=1", r"foo: unknown key \(valid keys: aerostat, controller, description"),
    ("geometry.n_tethers=three", r"geometry.n_tethers: expected an integer, got 'three'"),
    ("geometry.n_tethers=3.0", r"geometry.n_tethers: expected an integer, got 3.0"),
    ("wind.speed_mps=fast", r"wind.speed_mps: expected a number, got 'fast'"),
    ("wind.speed_mps=true", r"wind.speed_mps: expected a number, got True"),
    ("geometry=3", r"geometry: expected a mapping of keys, got 3"),
    ("leash_force.steady_N=[1, 2]", r"leash_force.steady_N: expected a list of 3 numbers"),
    ("leash_force.mode=side", r"leash_force.mode: must be one of top, platform, got 'side'"),
    ("controller.name=3", r"controller.name: expected a string, got 3"),
    ("wind.trend=[[0, 1], [0, 2]]", r"wind.trend.1: times must increase strictly"),
    ("wind.trend=[5]", r"wind.trend.0: expected a \[time_s, factor\] pair, got 5"),
    ("geometry.focal_length_m=null", r"geometry.focal_length_m: expected a number, got null"),
])
def test_bad_keys_and_types(override: str, match: str) -> None:
    with pytest.raises(LarConfigError, match=match):
        load_scenario(SCENARIOS / "symmetric.yaml", [override])


@pytest.mark.parametrize(("override", "match"), [
    ("geometry.n_tethers=2", r"geometry.n_tethers: must be in \[3, 6\], got 2"),
    ("geometry.n_tethers=7", r"geometry.n_tethers: must be in \[3, 6\], got 7"),
    ("geometry.zenith_deg=61", r"geometry.zenith_deg: must be in \[0, 60\] deg, got 61"),
    ("geometry.zenith_deg=-1", r"geometry.zenith_deg: must be in \[0, 60\] deg, got -1"),
    ("geometry.base_radius_m=0", r"geometry.base_radius_m: must be in \(0, 10000\] m, got 0"),
    ("geometry.focal_length_m=-175", r"geometry.focal_length_m: must be in \(0, 10000\] m"),
    ("leash.length_m=0", r"leash.length_m: must be in \(0, 5000\] m, got 0"),
    ("wind.speed_mps=-1", r"wind.speed_mps: must be in \[0, 40\] m/s, got -1"),
    ("wind.turbulence_intensity=1.5", r"wind.turbulence_intensity: must be in \[0, 1\], got 1.5"),
    ("wind.reference_height_m=0", r"wind.reference_height_m: must be in \(0, 5000\] m"),
    ("wind.gamma=1", r"wind.gamma: must be in \(0, 1\), got 1"),
    ("wind.direction_deg=.nan", r"wind.direction_deg: must be a finite number, got nan"),
    ("simulation.dt_s=0", r"simulation.dt_s: must be in \(0, 0.01\] s, got 0"),
    ("simulation.dt_s=0.02", r"simulation.dt_s: must be in \(0, 0.01\] s, got 0.02"),
    ("simulation.duration_s=0", r"simulation.duration_s: must be in \(0, 1e\+07\] s"),
    ("simulation.seed=-1", r"simulation.seed: must be in \[0, 9223372036854775807\], got -1"),
    ("discretization.tether_elements=0", r"discretization.tether_elements: must be in \[1, 200\]"),
    ("controller.kp=-0.3", r"controller.kp: pid: parameter 'kp' must be >= 0 \[1/s\], got -0.3"),
    ("controller.rate_hz=0", r"controller.rate_hz: must be in \(0, 10000\] Hz, got 0"),
    ("winch.max_speed_mps=0", r"winch.max_speed_mps: must be in \(0, 10\] m/s, got 0"),
    ("aerostat.net_lift_N=-5", r"aerostat.net_lift_N: must be in \(0, 1e\+06\] N, got -5"),
    ("tether.core_diameter_m=0.01", r"tether.core_diameter_m: must be <= diameter_m = 0.005 m"),
    ("wind.speed_mps=0", r"wind.turbulence_intensity: must be 0 in still air \(speed 0 m/s"),
    ("leash_force.mode=platform",
     r"leash_force.mode: 'platform' needs aerostat.model 'prescribed'.*got 'streamlined'"),
    ("aerostat.fin_area_m2=null",
     r"aerostat.fin_area_m2: missing or null for model 'streamlined' \(aerostat 'bob'\)"),
])
def test_values_out_of_physical_range(override: str, match: str) -> None:
    with pytest.raises(LarConfigError, match=match):
        load_scenario(SCENARIOS / "symmetric.yaml", [override])


@pytest.mark.parametrize(("override", "match"), [
    ("tether=plasma_7mm", r"tether.name: unknown line type 'plasma_7mm' \(did you mean "
                          r"'plasma_6mm'\? available: leash_12mm, plasma_5mm, plasma_6mm\)"),
    ("aerostat=zeppelin", r"aerostat.name: unknown aerostat 'zeppelin' \(available: bob, "
                          r"sphere, streamlined_light\)"),
    ("leash.name=leash_10mm", r"leash.name: unknown line type 'leash_10mm'"),
])
def test_unknown_part_names_list_the_available_ones(override: str, match: str) -> None:
    with pytest.raises(LarConfigError, match=match):
        load_scenario(SCENARIOS / "symmetric.yaml", [override])


@pytest.mark.parametrize(("override", "match"), [
    ("wind.speed_mps", r"--set 'wind.speed_mps': expected KEY.PATH=VALUE"),
    ("=3", r"--set '=3': expected KEY.PATH=VALUE"),
    ("wind..speed_mps=3", r"--set 'wind..speed_mps=3': expected KEY.PATH=VALUE"),
    ("wind.speed_mps=[1", r"--set 'wind.speed_mps=\[1': value '\[1' is not valid YAML"),
    ("wind.speed_mps.x=3", r"--set 'wind.speed_mps.x=3': 'wind.speed_mps' is a value \(5.0\), "
                           r"not a section"),
])
def test_bad_set_syntax(override: str, match: str) -> None:
    with pytest.raises(LarConfigError, match=match):
        load_scenario(SCENARIOS / "symmetric.yaml", [override])


@pytest.mark.parametrize(("drop", "match"), [
    ("focal_length_m: 175", r"mini.yaml: geometry.focal_length_m: missing required key"),
    ("tether: plasma_5mm\n", r"mini.yaml: tether: missing required key"),
    ("wind: {speed_mps: 3.0}\n", r"mini.yaml: wind: missing required key"),
])
def test_missing_required_field(config_copy: Path, drop: str, match: str) -> None:
    text = MINIMAL.replace(", " + drop, "").replace(drop, "")
    assert text != MINIMAL
    with pytest.raises(LarConfigError, match=match):
        load_scenario(write(config_copy / "scenarios" / "mini.yaml", text))


def test_yaml_syntax_error_names_file_and_line(config_copy: Path) -> None:
    text = MINIMAL.replace("wind: {speed_mps: 3.0}", "wind: {speed_mps: 3.0]")
    bad = write(config_copy / "scenarios" / "bad.yaml", text + "simulation: {seed: 1}\n")
    with pytest.raises(LarConfigError, match=r"bad.yaml:4: YAML syntax error: expected ',' "
                                             r"or '}', but got ']'"):
        load_scenario(bad)


def test_duplicate_keys_are_rejected(config_copy: Path) -> None:
    text = MINIMAL.replace("wind: {speed_mps: 3.0}", "wind:\n  speed_mps: 3.0\n  speed_mps: 4.0")
    bad = write(config_copy / "scenarios" / "dup.yaml", text)
    with pytest.raises(LarConfigError,
                       match=r"dup.yaml:6: invalid YAML: duplicate key 'speed_mps'"):
        load_scenario(bad)


def test_file_not_found() -> None:
    with pytest.raises(LarConfigError, match=r"nowhere/x.yaml: file not found"):
        load_scenario("nowhere/x.yaml")
    with pytest.raises(LarConfigError, match=r"nowhere.yaml: file not found"):
        read_yaml("nowhere.yaml")


def test_missing_series_file(config_copy: Path) -> None:
    path = write(config_copy / "scenarios" / "mini.yaml",
                 MINIMAL + "leash_force: {series_file: w.csv}\n")
    with pytest.raises(LarConfigError, match=r"leash_force.series_file: file not found: .*w.csv"):
        load_scenario(path)
    write(path.parent / "w.csv", "t,wx,wy,wz\n0,0,0,2000\n")
    assert load_scenario(path).leash_force.series_file == str(path.parent / "w.csv")


def test_top_level_must_be_a_mapping(config_copy: Path) -> None:
    with pytest.raises(LarConfigError, match=r"list.yaml: expected a mapping of keys at the top"):
        load_scenario(write(config_copy / "scenarios" / "list.yaml", "- 1\n- 2\n"))


@pytest.mark.parametrize(("file", "old", "new", "match"), [
    ("tethers.yaml", "    diameter_m: 0.005\n", "    diamter_m: 0.005\n",
     r"tethers.yaml: line_types.plasma_5mm.diamter_m: unknown key \(did you mean 'diameter_m'\?\)"),
    ("tethers.yaml", "material: plasma\n    diameter_m: 0.005",
     "material: plasmaa\n    diameter_m: 0.005",
     r"line_types.plasma_5mm.material: unknown material 'plasmaa' \(did you mean 'plasma'\?"),
    ("aerostats.yaml", "  base: bob\n", "  base: bobby\n",
     r"aerostats.yaml: streamlined_light.base: unknown aerostat 'bobby'"),
    ("aerostats.yaml", "  model: sphere\n", "\n",
     r"aerostats.yaml: sphere.model: missing required key"),
    ("aerostats.yaml", "  Cd_h0: 0.05\n", "\n",
     r"aerostats.yaml: bob.Cd_h0: missing required key for model 'streamlined'"),
    ("aerostats.yaml", "  k1: 0.16\n", "  k1: -0.16\n",
     r"aerostats.yaml: bob.k1: must be >= 0, got -0.16"),
    ("platform.yaml", "mass_kg: 17.9", "mass_kg: heavy",
     r"platform.yaml: mass_kg: expected a number, got 'heavy'"),
    ("winch.yaml", "zeta: 0.44", "zeta: 0.44\nzetta: 1",
     r"winch.yaml: zetta: unknown key \(did you mean 'zeta'\?\)"),
    ("environment.yaml", "rho_air_kg_m3: 1.2", "rho_air_kg_m3: 12",
     r"environment.yaml: rho_air_kg_m3: must be in \(0, 2\] kg/m\^3, got 12"),
])
def test_bad_parts_files(config_copy: Path, file: str, old: str, new: str, match: str) -> None:
    path = config_copy / file
    text = path.read_text()
    assert old in text
    path.write_text(text.replace(old, new, 1))
    with pytest.raises(LarConfigError, match=match):
        load_scenario(config_copy / "scenarios" / "symmetric.yaml")


def test_circular_aerostat_inheritance(config_copy: Path) -> None:
    path = config_copy / "aerostats.yaml"
    path.write_text(path.read_text().replace("bob:\n  model: streamlined\n",
                                             "bob:\n  base: streamlined_light\n"
                                             "  model: streamlined\n"))
    with pytest.raises(LarConfigError, match=r"circular inheritance: .*bob -> "
                                             r"streamlined_light -> bob|streamlined_light -> "
                                             r"bob -> streamlined_light"):
        load_parts(config_copy)


def test_every_error_is_a_single_line() -> None:
    for override in ("wind.sped_mps=3", "tether=x", "geometry.zenith_deg=90", "=1"):
        with pytest.raises(LarConfigError) as info:
            load_scenario(SCENARIOS / "symmetric.yaml", [override])
        assert "\n" not in str(info.value)
        assert isinstance(info.value, ValueError)


def test_every_key_is_documented_in_config_readme() -> None:
    """config/README.md names every key the loader accepts."""
    from lar_sim_node.config import schema as cs
    readme = (CONFIG / "README.md").read_text(encoding="utf-8")
    tables = [cs.MATERIAL, cs.LINE, cs.PLATFORM, cs.WINCH, cs.ENVIRONMENT, cs.AEROSTAT,
              *cs.SECTIONS.values()]
    keys = {key for table in tables for key in table} | set(cs.SCENARIO_KEYS)
    accessory = ("flying_harness", "tail_lines", "handling_harness", "other_lines")
    missing = sorted(k for k in keys if f"`{k}`" not in readme
                     and not (k.startswith(accessory) and "`<line>_length_m`" in readme))
    assert missing == []


def test_wind_section_becomes_one_wind_spec() -> None:
    """The loader builds the lar_wind record itself; the physics errors of the record come
    back under the YAML key of the field at fault."""
    from lar_wind.spec import WindSpec

    sc = load_scenario("symmetric", ["wind.direction_deg=90", "wind.trend=[[0, 1], [10, 2]]"])
    assert type(sc.wind) is WindSpec
    assert sc.wind.direction == pytest.approx(math.pi / 2) and sc.wind.trend == ((0.0, 1.0),
                                                                                 (10.0, 2.0))
    with pytest.raises(LarConfigError,
                       match=r"symmetric.yaml: wind.turbulence_intensity: must be 0 in still "
                             r"air \(speed 0 m/s; sigma_u = TI \* U\), got 0.14$"):
        load_scenario("symmetric", ["wind.speed_mps=0"])
