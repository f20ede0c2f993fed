"""Load and validate YAML configuration into :class:`~lar_sim_node.model.scenario.Scenario` records.

A scenario file (``scenarios/*.yaml`` of a config directory) names its parts
(``tether: plasma_6mm``, ``aerostat: bob``), which live in the parts files of the
``config/`` directory next to the
``scenarios/`` folder (``tethers.yaml``, ``aerostats.yaml``, ``platform.yaml``, ``winch.yaml``,
``environment.yaml``), and sets the geometry, wind and run settings. Every key, unit and
thesis source is listed in ``config/README.md`` (shipped in the package as
``lar_sim_node/resources/config/README.md``). A bare scenario name (``symmetric``) is looked
up in the user's directories (``--config-dir``, ``$LAR_CONFIG_PATH``), then in the shipped
``config/`` (:mod:`lar_sim_node.config.search`).

Loading validates everything and converts to SI radians; any problem is one
:class:`~lar_sim_node.errors.LarConfigError` line naming the file and the key path (the
``lar`` CLI prints it and exits with status 2). ``--set key.path=value`` overrides any
scenario key before validation.

The key tables (defaults, ranges, units) live in :mod:`lar_sim_node.config.schema`, the
parts library reader in :mod:`lar_sim_node.config.parts`; this module composes them.

Examples
--------
>>> sc = load_scenario("symmetric", ["wind.speed_mps=3.2"])
>>> sc.wind.speed, sc.tether.EA  # doctest: +SKIP
(3.2, 746128.3...)
"""

from __future__ import annotations

import copy
import dataclasses
import difflib
import math
from collections.abc import Mapping, Sequence
from enum import Enum
from pathlib import Path
from typing import TYPE_CHECKING

import yaml

from lar_msgs.errors import SHOWN_CHARS, shown
from lar_sim_node.config.parts import (
    PART_FILES,
    Parts,
    check_core,
    default_config_dir,
    load_parts,
    read_mapping,
    read_yaml,
    unknown_name_error,
    yaml_load,
)
from lar_sim_node.config.schema import (
    AEROSTAT_REQUIRED,
    CONTROLLER,
    DISCRETIZATION,
    ENVIRONMENT,
    GEOMETRY,
    LEASH,
    LEASH_FORCE,
    LINE_KEYS,
    PLATFORM,
    SCENARIO_KEYS,
    SECTIONS,
    SIMULATION,
    WINCH,
    WIND,
    Field,
    Values,
    Where,
    check_section,
    check_value,
    text,
    unknown_key_message,
)
from lar_sim_node.config.search import scenario_files, search_dirs, where_looked
from lar_sim_node.errors import LarConfigError
from lar_sim_node.model.environment import Environment
from lar_sim_node.model.forcing import read_force_series
from lar_sim_node.model.scenario import (
    AerostatModel,
    AerostatParams,
    Discretization,
    Geometry,
    LeashForceMode,
    LeashForceSpec,
    LineParams,
    PlatformParams,
    Scenario,
    SimulationParams,
    WinchParams,
)
from lar_wind.errors import WindParameterError
from lar_wind.spec import WindSpec

if TYPE_CHECKING:
    import argparse

__all__ = [
    "PART_FILES",
    "Parts",
    "add_config_dir_argument",
    "add_scenario_arguments",
    "apply_overrides",
    "available_scenarios",
    "build_scenario",
    "controller_schema",
    "default_config_dir",
    "drag_area",
    "load_parts",
    "load_scenario",
    "parse_override",
    "read_yaml",
    "resolve_scenario_path",
    "scenario_from_args",
    "scenario_to_dict",
    "validate_field",
]


def _find_parts_dir(scenario: Path, parts_dir: str | Path | None) -> Path:
    if parts_dir is not None:
        return Path(parts_dir)
    candidates = [scenario.parent.parent, scenario.parent, default_config_dir()]
    for c in candidates:
        if all((c / f).is_file() for f in PART_FILES):
            return c
    return candidates[0]  # load_parts reports the first missing file


# ---------------------------------------------------------------- --set overrides
def parse_override(text_: str) -> tuple[tuple[str, ...], object]:
    """Split ``"wind.speed_mps=3.2"`` into ``(("wind", "speed_mps"), 3.2)``.

    The value is parsed as a YAML scalar or flow list (``3.2``, ``pid``, ``null``,
    ``[0, 0, 2178.2]``).

    Raises
    ------
    LarConfigError
        No ``=``, an empty key or key segment, or a value that is not valid YAML.
    """
    key, sep, value = text_.partition("=")
    path = tuple(part.strip() for part in key.strip().split("."))
    if not sep or not key.strip() or any(not part for part in path):
        raise LarConfigError(f"--set {shown(text_)}: expected KEY.PATH=VALUE, "
                             "e.g. wind.speed_mps=3.2")
    try:
        parsed = yaml_load(value) if value.strip() else None
    except yaml.YAMLError as exc:
        problem = str(getattr(exc, "problem", None) or "")
        why = f" ({problem[:2 * SHOWN_CHARS]})" if problem else ""
        raise LarConfigError(f"--set {shown(text_)}: value {shown(value)} is not valid "
                             f"YAML{why}") from None
    return path, parsed


def apply_overrides(raw: Mapping[str, object], overrides: Sequence[str]) -> dict[str, object]:
    """A deep copy of the scenario mapping ``raw`` with each ``KEY.PATH=VALUE`` applied.

    Missing intermediate sections are created; a part given by name (``aerostat: bob``)
    becomes ``{name: bob}`` when a key below it is set. Values are validated later, with
    the rest of the scenario.

    Raises
    ------
    LarConfigError
        Bad ``--set`` syntax, or a path that runs through a value that is not a section.
    """
    if isinstance(overrides, str):  # one override given bare, not in a list
        overrides = [overrides]
    out: dict[str, object] = copy.deepcopy(dict(raw))
    for item in overrides:
        path, value = parse_override(item)
        node: dict[str, object] = out
        for depth, key in enumerate(path[:-1]):
            child = node.get(key)
            if child is None:
                child = node[key] = {}
            elif isinstance(child, str) and depth == 0 and key in ("tether", "aerostat", "leash"):
                child = node[key] = {"name": child}
            if not isinstance(child, dict):
                where = ".".join(path[: depth + 1])
                raise LarConfigError(f"--set {shown(item)}: {shown(where)} is a value "
                                     f"({shown(child)}), not a section")
            node = child
        node[path[-1]] = value
    return out


# ---------------------------------------------------------------- building the records
def _part_ref(raw: object, where: Where) -> dict[str, object]:
    """``"bob"`` or ``{name: bob, ...}`` → a mapping with a ``name``."""
    if isinstance(raw, str):
        return {"name": raw}
    if isinstance(raw, Mapping):
        if "name" not in raw:
            raise where.child("name").error("missing required key")
        return dict(raw)
    raise where.error(f"expected a part name or a mapping with 'name', got {shown(raw)}")


def _line(ref: Mapping[str, object], parts: Parts, schema: Mapping[str, Field],
          where: Where) -> tuple[LineParams, dict[str, object]]:
    """A :class:`LineParams` from a part reference with optional key overrides."""
    sel = check_section(ref, schema, where, fill_defaults=False)
    name = str(sel["name"])
    if name not in parts.line_types:
        raise unknown_name_error("line type", name, list(parts.line_types), where.child("name"))
    v = Values({**parts.line_types[name], **{k: x for k, x in sel.items() if k in LINE_KEYS}})
    for key in ("youngs_modulus_Pa", "linear_density_kg_m"):
        if v[key] is None:
            raise where.child(key).error("cannot be null in a scenario")
    check_core(v, where)
    line = LineParams(name=name, diameter=v.num("diameter_m"),
                      core_diameter=v.num("core_diameter_m"),
                      youngs_modulus=v.num("youngs_modulus_Pa"),
                      linear_density=v.num("linear_density_kg_m"),
                      drag_coefficient=v.num("drag_coefficient"), damping_bl=v.num("damping_bl_Ns"))
    return line, sel


def drag_area(body: Mapping[str, object], cable_cd: float) -> float:
    """Zero-angle drag area of an aerostat part [m²].

    Streamlined: (Cd_h)_0 S_h + 3 A_f C_D0 + μ_fh A_fh C_d, the hull (eq. 3.13 at α = 0),
    the three fins' parasitic drag (eqs. 3.15-3.16 at C_L = 0) and the accessory cables
    (eq. 3.19, with the cable drag coefficient ``cable_cd`` of eq. 3.1). Sphere:
    C_Dsph π D²/4 (section 4.3.2).
    """
    f = {k: float(v) for k, v in body.items() if isinstance(v, int | float)}
    if body["model"] == "sphere":
        return f["drag_coefficient"] * math.pi * f["diameter_m"] ** 2 / 4.0
    return (f["Cd_h0"] * f["S_h_m2"] + 3.0 * f["fin_area_m2"] * f["fin_CD0"]
            + f["accessory_efficiency"] * f["accessory_area_m2"] * cable_cd)


def _aerostat(raw: object, parts: Parts, cable_cd: float, where: Where) -> AerostatParams:
    """The scenario's aerostat: the named part, its overrides, and the model to fly."""
    sel = check_section(_part_ref(raw, where), SECTIONS["aerostat"], where, fill_defaults=False)
    name = str(sel.pop("name"))
    if name not in parts.aerostats:
        raise unknown_name_error("aerostat", name, list(parts.aerostats), where.child("name"))
    body = Values({**parts.aerostats[name], **{k: v for k, v in sel.items() if k != "model"}})
    flown = str(sel.get("model", body["model"]))
    if flown != AerostatModel.PRESCRIBED.value:
        body["model"] = flown  # its keys must be there, and it sets the drag area
    for key in AEROSTAT_REQUIRED[str(body["model"])]:
        if body.get(key) is None:
            raise where.child(key).error(f"missing or null for model {shown(body['model'])} "
                                         f"(aerostat {shown(name)})")
    extra: dict[str, float] = {"accessory_drag_coefficient": cable_cd}
    for key, value in body.items():
        if key in ("net_lift_N", "total_mass_kg") or not isinstance(value, float):
            continue
        if key.endswith("_deg"):
            extra[key[:-4] + "_rad"] = math.radians(value)
        else:
            extra[key] = value
    return AerostatParams(name=name, model=AerostatModel(flown),
                          net_lift=body.num("net_lift_N"), total_mass=body.num("total_mass_kg"),
                          drag_area=drag_area(body, cable_cd), extra=extra)


def _geometry(raw: object, where: Where) -> Geometry:
    g = check_section(raw, GEOMETRY, where)
    return Geometry(n_tethers=g.whole("n_tethers"), base_radius=g.num("base_radius_m"),
                    zenith=g.rad("zenith_deg"), azimuth=g.rad("azimuth_deg"),
                    focal_length=g.num("focal_length_m"),
                    first_winch_bearing=g.rad("first_winch_bearing_deg"))


#: WindSpec field -> its YAML key under ``wind:`` (the unit-spelling boundary names)
_WIND_KEYS = {"speed": "speed_mps", "reference_height": "reference_height_m",
              "direction": "direction_deg", "boundary_layer_height": "boundary_layer_height_m"}


def _wind(raw: object, geometry: Geometry, where: Where) -> WindSpec:
    """Wind record; ``reference_height_m`` defaults to the platform's target height.

    The YAML ranges are checked by the schema (:data:`WIND`), the physics (e.g. no
    turbulence in still air) by :class:`~lar_wind.spec.WindSpec` itself; its error is
    reported under the YAML key of the field at fault.
    """
    w = check_section(raw, WIND, where)
    ref = w.opt_num("reference_height_m")
    if ref is None:
        ref = geometry.focal_length * math.cos(geometry.zenith)
    trend = w["trend"]
    assert isinstance(trend, tuple)
    try:
        return WindSpec(speed=w.num("speed_mps"), reference_height=ref,
                        direction=w.rad("direction_deg"), gamma=w.num("gamma"),
                        boundary_layer_height=w.num("boundary_layer_height_m"),
                        turbulence_intensity=w.num("turbulence_intensity"),
                        vertical_ratio=w.opt_num("vertical_ratio"),
                        lateral_ratio=w.opt_num("lateral_ratio"), trend=trend)
    except WindParameterError as exc:
        if exc.parameter is None:
            raise where.error(str(exc)) from exc
        key = _WIND_KEYS.get(exc.parameter, exc.parameter)
        raise where.child(key).error(exc.reason) from exc


def _leash_force(raw: object, model: AerostatModel, source: Path, where: Where) -> LeashForceSpec:
    lf = check_section(raw, LEASH_FORCE, where)
    mode = LeashForceMode(str(lf["mode"]))
    if mode is LeashForceMode.PLATFORM and model is not AerostatModel.PRESCRIBED:
        raise where.child("mode").error(
            f"'platform' needs aerostat.model 'prescribed' (no leash is modelled), "
            f"got {shown(model.value)}")
    series = lf["series_file"]
    if series is not None:
        path = Path(str(series))
        path = path if path.is_absolute() else (source.parent / path).resolve()
        try:
            path.is_file()
        except OSError as exc:  # e.g. a name longer than the file system takes
            raise where.child("series_file").error(
                f"not a usable path ({exc.strerror}): {shown(str(path))}") from None
        if not path.is_file():
            what = "not a regular file" if path.exists() else "file not found"
            raise where.child("series_file").error(f"{what}: {path}")
        try:
            read_force_series(path)  # the whole file checked now, before anything runs
        except LarConfigError as exc:
            raise where.child("series_file").error(str(exc)) from None
        series = str(path)
    return LeashForceSpec(mode=mode, steady=lf.vec("steady_N"),
                          series_file=None if series is None else str(series))


def _whole(r: float) -> bool:
    """True if ``r`` is a positive whole number (to 1e-9 relative)."""
    return round(r) >= 1 and abs(r - round(r)) <= 1e-9 * max(1.0, r)


def _simulation(raw: object, where: Where) -> SimulationParams:
    s = check_section(raw, SIMULATION, where)
    dt, step = s.num("dt_s"), s.num("integrator_step_s")
    if s["integrator"] == "ros2" and not (_whole(step / dt) and _whole(0.01 / step)):
        raise where.child("integrator_step_s").error(
            f"must be a whole number of dt_s ({shown(dt)} s) that divides the 10 ms truth period, "
            f"got {shown(step)}")
    return SimulationParams(duration=s.num("duration_s"), seed=s.whole("seed"), dt=dt,
                            gps_sigma=s.num("gps_sigma_m"), payout_sigma=s.num("payout_sigma_m"),
                            integrator=str(s["integrator"]), integrator_step=step)


def controller_schema(name: str, where: Where) -> dict[str, object]:
    """The parameter table of controller ``name`` from :mod:`lar_controller` (name → spec).

    Raises
    ------
    LarConfigError
        ``name`` is not a registered controller; the message lists the available ones.
    """
    from lar_controller.errors import ControllerConfigError
    from lar_controller.registry import available_controllers, make_controller

    if name not in available_controllers():
        raise unknown_name_error("controller", name, available_controllers(), where)
    try:
        controller = make_controller(name)
    except ControllerConfigError as exc:  # pragma: no cover - registry and names agree
        raise where.error(str(exc)) from None
    return {spec.name: spec for spec in getattr(controller, "schema", ())}


def _all_controller_keys() -> set[str]:
    from lar_controller.registry import available_controllers

    where = Where("<controllers>")
    keys: set[str] = set()
    for n in available_controllers():
        try:
            keys |= set(controller_schema(n, where))
        except LarConfigError:  # a broken plugin: reported when it is asked for by name
            continue
    return keys


def _controller(raw: object, where: Where) -> dict[str, object]:
    """Controller name, loop rate and the controller's own parameters.

    ``name`` and ``rate_hz`` are the loop's keys (:data:`CONTROLLER`); every other key
    must be a parameter of that controller's table in :mod:`lar_controller.params` and is
    checked by it (type, range). Parameters not given keep the controller's defaults. For
    ``none``, other controllers' parameters are ignored (a tuned scenario switched off).
    """
    from lar_controller.errors import ControllerConfigError

    if raw is None:
        raw = {}
    if not isinstance(raw, Mapping):
        raise where.error(f"expected a mapping of keys, got {shown(raw)}")
    loop = check_section({k: v for k, v in raw.items() if k in CONTROLLER}, CONTROLLER, where)
    name = str(loop["name"])
    schema = controller_schema(name, where.child("name"))
    out: dict[str, object] = dict(loop)
    for key, value in raw.items():
        if key in CONTROLLER:
            continue
        w = where.child(str(key))
        if key not in schema and name == "none" and key in _all_controller_keys():
            continue  # switching a tuned scenario off (--set controller.name=none) keeps its gains
        if key not in schema:
            valid = [*CONTROLLER, *schema]
            raise w.error(unknown_key_message(str(key), valid) + f" for controller {shown(name)}")
        try:
            out[str(key)] = schema[key].coerce(value, owner=name)  # type: ignore[attr-defined]
        except ControllerConfigError as exc:
            raise w.error(str(exc)) from None
    return out


def _single(parts_value: Mapping[str, object], raw: object, schema: Mapping[str, Field],
            where: Where) -> Values:
    """A single-record part (platform, winch, environment) with the scenario's overrides."""
    return Values({**parts_value, **check_section(raw, schema, where, fill_defaults=False)})


def _environment(parts: Parts, raw: object, where: Where) -> Environment:
    env = _single(parts.environment, raw, ENVIRONMENT, where)
    return Environment(g=env.num("g_mps2"), rho_air=env.num("rho_air_kg_m3"))


def _platform(parts: Parts, raw: object, where: Where) -> PlatformParams:
    p = _single(parts.platform, raw, PLATFORM, where)
    return PlatformParams(mass=p.num("mass_kg"), diameter=p.num("diameter_m"),
                          drag_coefficient=p.num("drag_coefficient"))


def _winch(parts: Parts, raw: object, where: Where) -> WinchParams:
    w = _single(parts.winch, raw, WINCH, where)
    return WinchParams(zeta=w.num("zeta"), omega_n=w.num("omega_n_rad_s"),
                       max_speed=w.num("max_speed_mps"), max_accel=w.num("max_accel_mps2"),
                       rate_hz=w.num("rate_hz"), watchdog_s=w.num("watchdog_s"))


def _discretization(raw: object, where: Where) -> Discretization:
    d = check_section(raw, DISCRETIZATION, where)
    return Discretization(tether_elements=d.whole("tether_elements"),
                          leash_elements=d.whole("leash_elements"))


def _check_top(raw: Mapping[str, object], where: Where) -> None:
    for key in raw:
        if key not in SCENARIO_KEYS:
            raise where.child(str(key)).error(unknown_key_message(str(key), list(SCENARIO_KEYS)))
    for key in ("tether", "aerostat", "geometry", "wind"):
        if key not in raw:
            raise where.child(key).error("missing required key")
    for key in ("name", "description"):
        if key in raw:
            check_value(raw[key], text(), where.child(key))


def build_scenario(raw: Mapping[str, object], parts: Parts, *, source: str | Path) -> Scenario:
    """Validate a scenario mapping (already overridden) against ``parts`` and build it.

    Parameters
    ----------
    raw : Mapping[str, object]
        The scenario file's top-level mapping.
    parts : Parts
        The parts library (:func:`load_parts`).
    source : str | Path
        The scenario file: named in messages, base of relative ``series_file`` paths.
    """
    src = Path(source)
    where = Where(str(src))
    _check_top(raw, where)
    tether, _ = _line(_part_ref(raw["tether"], where.child("tether")), parts,
                      SECTIONS["tether"], where.child("tether"))
    leash_ref = {"name": "leash_12mm", **_part_ref(raw.get("leash") or {"name": "leash_12mm"},
                                                   where.child("leash"))}
    leash, leash_sel = _line(leash_ref, parts, SECTIONS["leash"], where.child("leash"))
    aerostat = _aerostat(raw["aerostat"], parts, tether.drag_coefficient, where.child("aerostat"))
    geometry = _geometry(raw["geometry"], where.child("geometry"))
    scenario = Scenario(
        name=str(raw.get("name", src.stem)), description=str(raw.get("description", "")),
        environment=_environment(parts, raw.get("environment"), where.child("environment")),
        tether=tether, leash=leash,
        leash_length=Values({"length_m": LEASH["length_m"].default, **leash_sel}).num("length_m"),
        platform=_platform(parts, raw.get("platform"), where.child("platform")),
        aerostat=aerostat,
        leash_force=_leash_force(raw.get("leash_force"), aerostat.model, src,
                                 where.child("leash_force")),
        winch=_winch(parts, raw.get("winch"), where.child("winch")),
        geometry=geometry,
        discretization=_discretization(raw.get("discretization"), where.child("discretization")),
        wind=_wind(raw["wind"], geometry, where.child("wind")),
        simulation=_simulation(raw.get("simulation"), where.child("simulation")),
        controller=_controller(raw.get("controller"), where.child("controller")),
        source_path=str(src),
    )
    _check_loop_rates(scenario, where)
    return scenario


def _check_loop_rates(sc: Scenario, where: Where) -> None:
    """The multi-rate loop's periods must nest (plant step | drive period | control
    period), the same rule as :func:`lar_sim_node.sim.loop.loop_timing`, checked when
    the scenario is loaded so that every command refuses such a file at once."""
    drive, control = sc.winch.rate_hz, float(sc.controller.get("rate_hz", 10.0))  # type: ignore[arg-type]
    if not _whole(drive / control):
        raise where.child("controller").child("rate_hz").error(
            f"drive rate / control rate must be an integer multiple, got {drive:g}/{control:g}"
            f" = {drive / control:.6g} (winch.rate_hz {drive:g} Hz: e.g. 10, 20, 25, 50 Hz)")
    if not _whole(1.0 / drive / sc.simulation.dt):
        raise where.child("winch").child("rate_hz").error(
            f"drive period / plant step must be an integer multiple, got "
            f"{1.0 / drive:g} s / {sc.simulation.dt:g} s")


def load_scenario(path: str | Path, overrides: Sequence[str] = (), *,
                  parts_dir: str | Path | None = None,
                  config_dirs: Sequence[str | Path] = ()) -> Scenario:
    """Load, override and validate one scenario file.

    Parameters
    ----------
    path : str | Path
        Scenario YAML file, or the bare name of one in the search path (``"symmetric"``),
        see :func:`resolve_scenario_path`.
    overrides : Sequence[str]
        ``KEY.PATH=VALUE`` strings applied before validation (``--set``).
    parts_dir : str | Path | None
        Directory of the parts files; default: the ``config/`` directory that holds the
        scenario's ``scenarios/`` folder (its parent's parent), else the scenario's own
        folder, else the shipped ``config/``.
    config_dirs : Sequence[str | Path]
        User directories searched first for a bare name (``--config-dir``).

    Returns
    -------
    Scenario
        SI units, angles in radians.

    Raises
    ------
    LarConfigError
        Any problem in the scenario, its parts or the overrides (one line).
    """
    p = resolve_scenario_path(path, config_dirs)
    raw = apply_overrides(read_mapping(p), overrides)
    parts = load_parts(_find_parts_dir(p, parts_dir))
    return build_scenario(raw, parts, source=p)


def available_scenarios(config_dir: str | Path | None = None, *,
                        config_dirs: Sequence[str | Path] = ()) -> list[str]:
    """Scenario names: those of ``config_dir`` alone, else of the whole search path.

    The search path is ``config_dirs``, then ``$LAR_CONFIG_PATH``, then the shipped
    ``config/`` (:func:`~lar_sim_node.config.search.search_dirs`, which raises
    :class:`LarConfigError` for a user directory that does not exist).
    """
    if config_dir is not None:
        return sorted(scenario_files(Path(config_dir)))
    return sorted({n for d in search_dirs(config_dirs) for n in scenario_files(d.path)})


def resolve_scenario_path(name_or_path: str | Path,
                          config_dirs: Sequence[str | Path] = ()) -> Path:
    """The file of a scenario given as a path or as a bare name (``"calm"``).

    A bare name is looked up in ``config_dirs``, ``$LAR_CONFIG_PATH`` and the shipped
    ``config/``, in that order; the first directory that has it wins.

    Raises
    ------
    LarConfigError
        Neither a file nor a known scenario name; lists the known names and every
        directory searched with its number of scenarios. Or a user directory that does
        not exist.
    """
    p = Path(name_or_path)
    try:
        if p.is_file():
            return p
    except OSError as exc:  # e.g. a name longer than the file system takes
        raise LarConfigError(f"{shown(str(p))}: not a usable path ({exc.strerror})") from None
    if p.suffix == "" and len(p.parts) == 1:
        dirs = search_dirs(config_dirs)
        for d in dirs:
            found = scenario_files(d.path).get(p.name)
            if found is not None:
                return found
        names = sorted({n for d in dirs for n in scenario_files(d.path)})
        close = difflib.get_close_matches(p.name, names, n=1, cutoff=0.6)
        hint = f"did you mean {shown(close[0])}? " if close else ""
        raise LarConfigError(f"{p}: no such scenario file or name ({hint}available: "
                             f"{', '.join(names) or 'none'}; {where_looked(dirs)})")
    raise LarConfigError(f"{p}: file not found")


def validate_field(key_path: str, value: object, *, controller: str = "pid") -> object:
    """Validate one scenario value by its key path (for ROS parameter callbacks).

    ``validate_field("wind.speed_mps", 3.2)`` returns ``3.2`` (YAML units, degrees
    unconverted); a bad value raises the same message the loader would give, naming
    ``<parameter>`` instead of a file. Keys of named parts (tether, aerostat) are checked
    for type and range only; ``controller.<key>`` is checked against the parameters of
    the controller named by ``controller``.
    """
    where = Where("<parameter>")
    section, _, key = key_path.partition(".")
    if section in ("name", "description") and not key:
        return check_value(value, text(), where.child(section))
    if section == "controller" and key not in CONTROLLER:
        out = _controller({"name": controller, key: value}, where.child("controller"))
        return out[key]
    if section not in SECTIONS or not key or "." in key:
        raise where.child(key_path).error(
            unknown_key_message(key_path, [f"{s}.{k}" for s in SECTIONS for k in SECTIONS[s]]))
    schema = SECTIONS[section]
    if key not in schema:
        raise where.child(section).child(key).error(unknown_key_message(key, list(schema)))
    return check_value(value, schema[key], where.child(section).child(key))


def scenario_to_dict(sc: Scenario) -> dict[str, object]:
    """A JSON-ready view of a loaded scenario (SI, radians) plus derived values.

    Derived keys: ``tether_EA_N``, ``leash_EA_N``, ``platform_target_m`` (3) and
    ``winch_positions_m`` (n × 3), so a user can check what a file and its ``--set``
    overrides amount to (``lar config SCENARIO``).
    """
    def plain(value: object) -> object:
        if isinstance(value, Enum):
            return value.value
        if isinstance(value, dict):
            return {str(k): plain(v) for k, v in value.items()}
        if isinstance(value, list | tuple):
            return [plain(v) for v in value]
        return value

    out = {f.name: plain(dataclasses.asdict(getattr(sc, f.name))
                         if dataclasses.is_dataclass(getattr(sc, f.name))
                         else getattr(sc, f.name))
           for f in dataclasses.fields(sc)}
    out["tether_EA_N"] = sc.tether.EA
    out["leash_EA_N"] = sc.leash.EA
    out["platform_target_m"] = sc.geometry.platform_target().tolist()
    out["winch_positions_m"] = sc.geometry.winch_positions().tolist()
    return out


# ---------------------------------------------------------------- CLI helpers
def _shipped_names() -> str:
    """The shipped scenario names, for help texts (never fails on a bad ``$LAR_CONFIG_PATH``)."""
    return ", ".join(available_scenarios(default_config_dir()))


def add_config_dir_argument(parser: argparse.ArgumentParser) -> None:
    """Add the repeatable ``--config-dir DIR`` option (``args.config_dirs``)."""
    parser.add_argument("--config-dir", dest="config_dirs", metavar="DIR", action="append",
                        default=[], help="a directory of your own scenarios (its scenarios/ "
                        "folder, or the YAML files in it), searched before $LAR_CONFIG_PATH "
                        "and the shipped ones (repeatable)")


def add_scenario_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the positional ``SCENARIO``, the repeatable ``--set KEY=VALUE`` and
    ``--config-dir DIR`` options."""
    parser.add_argument("scenario", metavar="SCENARIO",
                        help="scenario YAML file, or a scenario name (shipped: "
                             f"{_shipped_names()}; see lar config --list)")
    parser.add_argument("--set", dest="overrides", metavar="KEY=VALUE", action="append",
                        default=[], help="override a scenario key, e.g. --set wind.speed_mps=3.2 "
                                         "or --set leash_force.steady_N=[0,0,2000] (repeatable)")
    add_config_dir_argument(parser)


def scenario_from_args(args: argparse.Namespace) -> Scenario:
    """The scenario named by ``args.scenario`` with ``args.overrides`` applied, looked up
    in ``args.config_dirs`` first."""
    return load_scenario(args.scenario, list(getattr(args, "overrides", None) or ()),
                         config_dirs=list(getattr(args, "config_dirs", None) or ()))
