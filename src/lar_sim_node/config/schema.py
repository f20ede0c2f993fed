"""Key schemas of the YAML configuration and the checks that turn raw YAML into clean values.

One :class:`Field` per key: its kind, default, physical range and unit. :func:`check_section`
validates a mapping against a schema and returns plain Python values (floats, ints, strings,
tuples), still in the YAML's units; :mod:`lar_sim_node.config.loader` converts and builds the
records.
The tables at the end (``GEOMETRY``, ``WIND``, …) are the one definition of every key, its
default and its physical range; ``config/README.md`` documents the same keys.
Every failure is one :class:`~lar_sim_node.errors.LarConfigError` line naming the file and the
key path, e.g. ``"symmetric.yaml: wind.sped_mps: unknown key (did you mean 'speed_mps'?)"``.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Mapping
from dataclasses import dataclass
from enum import Enum

from lar_msgs.errors import SHOWN_CHARS, shown
from lar_sim_node.errors import LarConfigError
from lar_sim_node.model.scenario import AerostatModel, LeashForceMode

__all__ = [
    "AEROSTAT",
    "AEROSTAT_NUMBERS",
    "AEROSTAT_REQUIRED",
    "CONTROLLER",
    "DISCRETIZATION",
    "ENVIRONMENT",
    "GEOMETRY",
    "LEASH",
    "LEASH_FORCE",
    "LINE",
    "LINE_KEYS",
    "MATERIAL",
    "PLATFORM",
    "REQUIRED",
    "SCENARIO_KEYS",
    "SECTIONS",
    "SIMULATION",
    "WINCH",
    "WIND",
    "Field",
    "Kind",
    "Values",
    "Where",
    "check_section",
    "check_value",
    "integer",
    "pairs",
    "real",
    "text",
    "unknown_key_message",
    "vec3",
]


class _Required:
    """Sentinel type of :data:`REQUIRED` (a key without a default)."""

    def __repr__(self) -> str:
        return "REQUIRED"


REQUIRED = _Required()


class Kind(Enum):
    """Value kinds a key may hold."""

    REAL = "a number"
    INT = "an integer"
    TEXT = "a string"
    VEC3 = "a list of 3 numbers"
    PAIRS = "a list of [time_s, factor] pairs"


@dataclass(frozen=True)
class Field:
    """Schema of one key.

    Attributes
    ----------
    kind : Kind  Value kind.
    default : object  Default value, or :data:`REQUIRED`.
    ge, gt, le, lt : float | None  Inclusive / exclusive bounds of a number.
    choices : tuple[str, ...]  Allowed strings (empty = any).
    nullable : bool  Whether ``null`` is accepted.
    unit : str  Unit, for messages and documentation.
    """

    kind: Kind
    default: object = REQUIRED
    ge: float | None = None
    gt: float | None = None
    le: float | None = None
    lt: float | None = None
    choices: tuple[str, ...] = ()
    nullable: bool = False
    unit: str = ""


def real(default: object = REQUIRED, *, ge: float | None = None, gt: float | None = None,
         le: float | None = None, lt: float | None = None, nullable: bool = False,
         unit: str = "") -> Field:
    """A real-number key (YAML int or float), optionally bounded."""
    return Field(Kind.REAL, default, ge, gt, le, lt, nullable=nullable, unit=unit)


def integer(default: object = REQUIRED, *, ge: int | None = None, le: int | None = None) -> Field:
    """An integer key (YAML int only, not 3.0 nor true)."""
    return Field(Kind.INT, default, ge=ge, le=le)


def text(default: object = REQUIRED, *, choices: tuple[str, ...] = (),
         nullable: bool = False) -> Field:
    """A string key, optionally one of ``choices``."""
    return Field(Kind.TEXT, default, choices=choices, nullable=nullable)


def vec3(default: object = REQUIRED, *, nullable: bool = False, unit: str = "") -> Field:
    """A 3-vector key, a YAML list of three numbers."""
    return Field(Kind.VEC3, default, nullable=nullable, unit=unit)


def pairs(default: object = ()) -> Field:
    """A list of ``[time_s, factor]`` knots: time ≥ 0 and strictly increasing, factor ≥ 0."""
    return Field(Kind.PAIRS, default)


@dataclass(frozen=True)
class Where:
    """Location of a value for error messages: the file and the key path inside it."""

    file: str
    path: tuple[str, ...] = ()

    def child(self, key: str) -> Where:
        """The location of ``key`` inside this one."""
        return Where(self.file, (*self.path, str(key)))

    def error(self, message: str) -> LarConfigError:
        """A one-line error ``"<file>: <a.b.c>: <message>"``."""
        where = ".".join(k if len(k) <= SHOWN_CHARS else k[: SHOWN_CHARS - 3] + "..."
                         for k in self.path)  # a key of a file is a user value too
        prefix = f"{self.file}: {where}" if where else self.file
        return LarConfigError(f"{prefix}: {message}")


def _is_number(value: object) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def _g(bound: float) -> str:
    """A bound for a message: an integer exactly, a float in ``%g``."""
    return str(bound) if isinstance(bound, int) else f"{bound:g}"


def _check_bounds(value: float, spec: Field, where: Where) -> None:
    """Raise unless ``value`` lies in the field's range (``value`` is int or float)."""
    unit = f" {spec.unit}" if spec.unit else ""
    if not math.isfinite(value):
        raise where.error(f"must be a finite number, got {shown(value)}")
    lo_ok = (spec.ge is None or value >= spec.ge) and (spec.gt is None or value > spec.gt)
    hi_ok = (spec.le is None or value <= spec.le) and (spec.lt is None or value < spec.lt)
    if lo_ok and hi_ok:
        return
    low = f"[{_g(spec.ge)}" if spec.ge is not None else (f"({_g(spec.gt)}" if spec.gt is not None
                                                        else "(-inf")
    high = f"{_g(spec.le)}]" if spec.le is not None else (f"{_g(spec.lt)})" if spec.lt is not None
                                                         else "inf)")
    if spec.gt is not None and spec.le is None and spec.lt is None and spec.ge is None:
        rule = f"must be > {_g(spec.gt)}{unit}"
    elif spec.ge is not None and spec.le is None and spec.lt is None:
        rule = f"must be >= {_g(spec.ge)}{unit}"
    else:
        rule = f"must be in {low}, {high}{unit}"
    raise where.error(f"{rule}, got {shown(value)}")


def _check_pairs(value: object, where: Where) -> tuple[tuple[float, float], ...]:
    if not isinstance(value, list | tuple):
        raise where.error(f"expected {Kind.PAIRS.value}, got {shown(value)}")
    knots: list[tuple[float, float]] = []
    for i, item in enumerate(value):
        if not (isinstance(item, list | tuple) and len(item) == 2
                and all(_is_number(v) for v in item)):
            raise where.child(str(i)).error(f"expected a [time_s, factor] pair, got {shown(item)}")
        t, factor = float(item[0]), float(item[1])
        if t < 0.0 or factor < 0.0 or not (math.isfinite(t) and math.isfinite(factor)):
            raise where.child(str(i)).error(f"time and factor must be >= 0, got {shown(item)}")
        if knots and t <= knots[-1][0]:
            raise where.child(str(i)).error(
                f"times must increase strictly, got {t:g} s after {knots[-1][0]:g} s")
        knots.append((t, factor))
    return tuple(knots)


def check_value(value: object, spec: Field, where: Where) -> object:
    """Validate one value against its field; returns the clean value.

    Raises
    ------
    LarConfigError
        Wrong type (``"expected an integer, got 'three'"``), out of range, not a choice.
    """
    if value is None:
        if spec.nullable:
            return None
        raise where.error(f"expected {spec.kind.value}, got null")
    if spec.kind is Kind.REAL:
        if not _is_number(value):
            raise where.error(f"expected {spec.kind.value}, got {shown(value)}")
        _check_bounds(value, spec, where)  # type: ignore[arg-type]
        return float(value)  # type: ignore[arg-type]
    if spec.kind is Kind.INT:
        if not isinstance(value, int) or isinstance(value, bool):
            raise where.error(f"expected {spec.kind.value}, got {shown(value)}")
        _check_bounds(value, spec, where)
        return int(value)
    if spec.kind is Kind.TEXT:
        if not isinstance(value, str):
            raise where.error(f"expected {spec.kind.value}, got {shown(value)}")
        if spec.choices and value not in spec.choices:
            raise where.error(f"must be one of {', '.join(spec.choices)}, got {shown(value)}")
        return value
    if spec.kind is Kind.VEC3:
        if not (isinstance(value, list | tuple) and len(value) == 3
                and all(_is_number(v) and math.isfinite(v) for v in value)):
            raise where.error(f"expected {spec.kind.value}, got {shown(value)}")
        return tuple(float(v) for v in value)
    return _check_pairs(value, where)


class Values(dict[str, object]):
    """A validated section: a plain ``dict`` with typed accessors for the checked values."""

    def num(self, key: str) -> float:
        """The number at ``key`` as a float."""
        value = self[key]
        if not isinstance(value, int | float):
            raise TypeError(f"{key}: expected a number, got {shown(value)}")
        return float(value)

    def opt_num(self, key: str) -> float | None:
        """The number at ``key`` as a float, or None."""
        return None if self.get(key) is None else self.num(key)

    def whole(self, key: str) -> int:
        """The integer at ``key``."""
        value = self[key]
        if not isinstance(value, int):
            raise TypeError(f"{key}: expected an integer, got {shown(value)}")
        return value

    def vec(self, key: str) -> tuple[float, float, float] | None:
        """The 3-vector at ``key``, or None."""
        value = self.get(key)
        if value is None:
            return None
        if not (isinstance(value, tuple) and len(value) == 3):
            raise TypeError(f"{key}: expected a 3-vector, got {shown(value)}")
        return (float(value[0]), float(value[1]), float(value[2]))

    def rad(self, key: str) -> float:
        """The angle at ``key`` (degrees) in radians."""
        return math.radians(self.num(key))


def unknown_key_message(key: str, valid: list[str]) -> str:
    """``"unknown key (did you mean 'x'?)"``, or the list of valid keys if none is close."""
    close = difflib.get_close_matches(key, valid, n=1, cutoff=0.6)
    if close:
        return f"unknown key (did you mean {shown(close[0])}?)"
    if len(valid) > 16:
        return "unknown key (config/README.md lists the valid keys)"
    return f"unknown key (valid keys: {', '.join(sorted(valid))})"


def check_section(raw: object, schema: Mapping[str, Field], where: Where, *,
                  fill_defaults: bool = True) -> Values:
    """Validate a mapping against ``schema``.

    Parameters
    ----------
    raw : object
        The YAML value of the section (must be a mapping; ``None`` counts as empty).
    schema : Mapping[str, Field]
        Key name → field.
    where : Where
        Location of the section, for messages.
    fill_defaults : bool
        Add missing optional keys with their defaults (and fail on missing required
        ones); ``False`` returns only the keys present (for override sections).

    Returns
    -------
    Values
        Clean values (a dict), keys in schema order.
    """
    if raw is None:
        raw = {}
    if not isinstance(raw, Mapping):
        raise where.error(f"expected a mapping of keys, got {shown(raw)}")
    for key in raw:
        if key not in schema:
            raise where.child(str(key)).error(unknown_key_message(str(key), list(schema)))
    out = Values()
    for key, spec in schema.items():
        if key in raw:
            out[key] = check_value(raw[key], spec, where.child(key))
        elif fill_defaults:
            if spec.default is REQUIRED:
                raise where.child(key).error("missing required key")
            out[key] = spec.default
    return out


# ---------------------------------------------------------------- schemas of the parts files
MATERIAL = {
    "density_kg_m3": real(gt=0.0, le=25000.0, unit="kg/m^3"),
    "ultimate_stress_Pa": real(gt=0.0, unit="Pa"),
    "youngs_modulus_Pa": real(gt=0.0, unit="Pa"),
    "description": text(""),
}
LINE_KEYS = {  # a line type's physical keys (also overridable from a scenario)
    "diameter_m": real(gt=0.0, le=0.2, unit="m"),
    "core_diameter_m": real(gt=0.0, le=0.2, unit="m"),
    "youngs_modulus_Pa": real(None, gt=0.0, nullable=True, unit="Pa"),
    "linear_density_kg_m": real(None, gt=0.0, le=50.0, nullable=True, unit="kg/m"),
    "drag_coefficient": real(ge=0.0, le=3.0),
    "damping_bl_Ns": real(ge=0.0, unit="N s"),
    "break_strength_N": real(None, gt=0.0, nullable=True, unit="N"),
}
LINE = {"description": text(""), "material": text(None, nullable=True), **LINE_KEYS}
PLATFORM = {
    "mass_kg": real(gt=0.0, le=1000.0, unit="kg"),
    "diameter_m": real(gt=0.0, le=10.0, unit="m"),
    "drag_coefficient": real(ge=0.0, le=2.0),
}
WINCH = {
    "zeta": real(gt=0.0, le=10.0),
    "omega_n_rad_s": real(gt=0.0, le=1e5, unit="rad/s"),
    "max_speed_mps": real(gt=0.0, le=10.0, unit="m/s"),
    "max_accel_mps2": real(gt=0.0, le=1000.0, unit="m/s^2"),
    "rate_hz": real(gt=0.0, le=1e5, unit="Hz"),
    "watchdog_s": real(gt=0.0, le=3600.0, unit="s"),
}
ENVIRONMENT = {
    "g_mps2": real(gt=0.0, le=30.0, unit="m/s^2"),
    "rho_air_kg_m3": real(gt=0.0, le=2.0, unit="kg/m^3"),
}
_POSITIVE_AEROSTAT = (
    "total_mass_kg", "buoyancy_N", "helium_mass_kg", "air_mass_kg", "envelope_mass_kg",
    "helium_volume_m3", "ballonet_volume_m3", "max_net_lift_N", "Ixx_kg_m2", "Iyy_kg_m2",
    "Izz_kg_m2", "length_m", "diameter_m", "volume_m3", "surface_area_m2", "fineness_ratio",
    "S_h_m2", "J1_m2", "J2_m3", "fin_area_m2", "fin_aspect_ratio", "fin_chord_m",
    "fin_thickness_m", "fin_oswald_e", "re_supercritical", "re_subcritical"
)
_NONNEGATIVE_AEROSTAT = (
    "k1", "k3", "eta_k", "Cdc_h", "Cd_h0", "fin_CL_alpha", "fin_CD0", "fin_Cf_turb",
    "accessory_area_m2", "accessory_efficiency", "drag_coefficient", "cd_supercritical",
    "cd_subcritical", "fin_ac_radius_m", "I1_m2", "kI", "fin_alpha_stall_deg",
    *(f"{line}_{q}" for line in ("flying_harness", "tail_lines", "handling_harness", "other_lines")
      for q in ("length_m", "diameter_m", "area_m2")),
)
_SIGNED_AEROSTAT = (
    "Ixz_kg_m2", "I3_m3", "cm_x_m", "cm_z_m", "cb_x_m", "cb_z_m", "confluence_x_m",
    "confluence_z_m", "fin_ac_x_m", "fin_roll_deg"
)
AEROSTAT_NUMBERS: dict[str, Field] = {
    "net_lift_N": real(None, gt=0.0, le=1e6, nullable=True, unit="N"),
    **{k: real(None, gt=0.0, nullable=True) for k in _POSITIVE_AEROSTAT},
    **{k: real(None, ge=0.0, nullable=True) for k in _NONNEGATIVE_AEROSTAT},
    **{k: real(None, nullable=True) for k in _SIGNED_AEROSTAT},
}
AEROSTAT = {
    "model": text(None, choices=("streamlined", "sphere"), nullable=True),
    "base": text(None, nullable=True),
    "description": text(""),
    **AEROSTAT_NUMBERS,
}
#: keys an aerostat of each model must have (after inheritance), for ``drag_area`` and mass
AEROSTAT_REQUIRED = {
    "streamlined": ("net_lift_N", "total_mass_kg", "Cd_h0", "S_h_m2", "fin_area_m2", "fin_CD0",
                    "accessory_area_m2", "accessory_efficiency"),
    "sphere": ("net_lift_N", "total_mass_kg", "diameter_m", "drag_coefficient"),
}

# ---------------------------------------------------------------- schemas of a scenario file
GEOMETRY = {
    "n_tethers": integer(3, ge=3, le=6),
    "base_radius_m": real(gt=0.0, le=10000.0, unit="m"),
    "zenith_deg": real(ge=0.0, le=60.0, unit="deg"),
    "azimuth_deg": real(0.0, ge=-360.0, le=360.0, unit="deg"),
    "focal_length_m": real(gt=0.0, le=10000.0, unit="m"),
    "first_winch_bearing_deg": real(0.0, ge=-360.0, le=360.0, unit="deg"),
}
DISCRETIZATION = {
    "tether_elements": integer(10, ge=1, le=200),
    "leash_elements": integer(2, ge=1, le=50),
}
WIND = {
    "speed_mps": real(ge=0.0, le=40.0, unit="m/s"),
    "reference_height_m": real(None, gt=0.0, le=5000.0, nullable=True, unit="m"),
    "direction_deg": real(180.0, ge=-360.0, le=360.0, unit="deg"),
    "gamma": real(0.30, gt=0.0, lt=1.0),
    "boundary_layer_height_m": real(500.0, gt=0.0, le=10000.0, unit="m"),
    "turbulence_intensity": real(0.0, ge=0.0, le=1.0),
    "vertical_ratio": real(None, gt=0.0, le=2.0, nullable=True),
    "lateral_ratio": real(None, gt=0.0, le=5.0, nullable=True),
    "trend": pairs(()),
}
LEASH = {"name": text("leash_12mm"), "length_m": real(160.0, gt=0.0, le=5000.0, unit="m")}
LEASH_FORCE = {
    "mode": text("top", choices=tuple(m.value for m in LeashForceMode)),
    "steady_N": vec3(None, nullable=True, unit="N"),
    "series_file": text(None, nullable=True),
}
SIMULATION = {
    "duration_s": real(60.0, gt=0.0, le=1e7, unit="s"),
    "seed": integer(0, ge=0, le=2**63 - 1),  # a 64-bit ROS 2 integer parameter
    "dt_s": real(0.001, gt=0.0, le=0.01, unit="s"),
    "gps_sigma_m": real(0.005, ge=0.0, le=10.0, unit="m"),
    "payout_sigma_m": real(0.001, ge=0.0, le=10.0, unit="m"),
    "integrator": text("rk4", choices=("rk4", "ros2")),
    "integrator_step_s": real(0.01, gt=0.0, le=0.01, unit="s"),
}
#: the loop's keys of a ``controller`` section; the others are the named controller's
#: parameters (``lar_controller.params``), checked by :func:`lar_sim_node.config.loader._controller`
CONTROLLER = {
    "name": text("none"),
    "rate_hz": real(10.0, gt=0.0, le=10000.0, unit="Hz"),
}
SCENARIO_KEYS = ("name", "description", "tether", "leash", "aerostat", "leash_force",
                 "platform", "winch", "environment", "geometry", "discretization", "wind",
                 "simulation", "controller")
SECTIONS: dict[str, Mapping[str, Field]] = {
    "geometry": GEOMETRY, "discretization": DISCRETIZATION, "wind": WIND,
    "leash_force": LEASH_FORCE, "simulation": SIMULATION, "controller": CONTROLLER,
    "platform": PLATFORM, "winch": WINCH, "environment": ENVIRONMENT,
    "leash": {**LEASH, **LINE_KEYS}, "tether": {"name": text(), **LINE_KEYS},
    "aerostat": {"name": text(), "model": text(choices=tuple(m.value for m in AerostatModel)),
                 **AEROSTAT_NUMBERS},
}
