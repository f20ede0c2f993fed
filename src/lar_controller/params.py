"""Parameter schemas of the controllers: one table used by ``configure`` and by the node.

After ros2_controllers' ``pid_controller.yaml`` (generate_parameter_library): every
parameter has a name, a type, a default, a unit, a description and a validator. The same
:class:`ParamSpec` rows serve

* :func:`validate_params` — the whole mapping given to ``Controller.configure``
  (unknown names, wrong types and bad values raise :class:`ControllerConfigError`);
* :func:`validate_param` — one value, for the controller node's
  ``add_on_set_parameters_callback`` (use the error message as the ``reason``);
* :func:`ros_defaults` — ``(name, default)`` pairs for ``declare_parameter``.

Names are ROS-parameter friendly (snake_case, unit in the description, scalar types).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from enum import Enum

from lar_controller.errors import ControllerConfigError
from lar_msgs.errors import shown

__all__ = [
    "FF_PARAMS",
    "FF_PID_PARAMS",
    "LQG_PARAMS",
    "PID_PARAMS",
    "AntiWindup",
    "ParamSpec",
    "bounds",
    "choices",
    "non_negative",
    "one_of",
    "positive",
    "ros_defaults",
    "validate_param",
    "validate_params",
]

Validator = Callable[[object], str | None]
"""Returns ``None`` if the value is acceptable, else the reason (e.g. ``"must be >= 0"``)."""


class AntiWindup(Enum):
    """Integrator protection of the PID when the command saturates."""

    NONE = "none"
    CLAMP = "clamp"  # conditional integration: freeze while saturated in the same direction
    BACK_CALCULATION = "back_calculation"  # bleed the integrator by (u_limited - u_raw)/T_t


def non_negative(value: object) -> str | None:
    """Validator: a finite number >= 0."""
    v = float(value)  # type: ignore[arg-type]
    return None if math.isfinite(v) and v >= 0.0 else "must be >= 0"


def positive(value: object) -> str | None:
    """Validator: a finite number > 0."""
    v = float(value)  # type: ignore[arg-type]
    return None if math.isfinite(v) and v > 0.0 else "must be > 0"


def one_of(*choices: str) -> Validator:
    """Validator factory: the value is one of ``choices``."""

    def check(value: object) -> str | None:
        return None if value in choices else f"must be one of {list(choices)}"

    check.choices = tuple(choices)  # type: ignore[attr-defined]  # read by the descriptors
    return check


def bounds(validator: Validator | None) -> tuple[float, float, bool] | None:
    """``(low, high, low_open)`` of a numeric validator, for ROS parameter descriptors.

    ``non_negative`` is ``[0, inf]``; ``positive`` is ``(0, inf]`` (``low_open``: the
    node's set-parameters callback refuses 0 itself; a ROS range is closed). ``None``
    for validators without a numeric range.
    """
    if validator is non_negative:
        return 0.0, math.inf, False
    if validator is positive:
        return 0.0, math.inf, True
    return None


def choices(validator: Validator | None) -> tuple[str, ...]:
    """The allowed values of a :func:`one_of` validator (empty for any other)."""
    return tuple(getattr(validator, "choices", ()))


@dataclass(frozen=True)
class ParamSpec:
    """One row of a parameter schema.

    Attributes
    ----------
    name : str
        Parameter name (ROS parameter name without the controller prefix).
    type : type
        ``float``, ``int``, ``bool``, ``str`` or ``object`` (not a ROS parameter).
    default : object
        Value used when the parameter is not given.
    unit : str
        Unit, e.g. ``"1/s"``; ``"-"`` for dimensionless.
    description : str
        One line for ``lar ... --help`` and the ROS parameter descriptor.
    validator : callable or None
        Extra check after the type check; returns ``None`` or a reason.
    ros_default : object
        For ``type is object`` rows that a node can still expose (``gains`` as the path
        of a ``.npz``): the ROS parameter's default; ``None`` = not a ROS parameter.
    """

    name: str
    type: type
    default: object
    unit: str
    description: str
    validator: Validator | None = None
    ros_default: object = None

    def coerce(self, value: object, *, owner: str) -> object:
        """Type-check (ints are accepted as floats) and validate ``value``."""
        if self.type is object:
            return value
        is_bool = isinstance(value, bool)
        ok = isinstance(value, self.type) and (self.type is bool or not is_bool)
        if self.type is float and isinstance(value, int) and not is_bool:
            value, ok = float(value), True
        if not ok:
            msg = (
                f"{owner}: parameter {shown(self.name)} must be of type {self.type.__name__}, "
                f"got {type(value).__name__} {shown(value)}"
            )
            raise ControllerConfigError(msg)
        if self.validator is not None:
            reason = self.validator(value)
            if reason is not None:
                msg = (f"{owner}: parameter {shown(self.name)} {reason} [{self.unit}], "
                       f"got {shown(value)}")
                raise ControllerConfigError(msg)
        return value


def validate_param(
    schema: Iterable[ParamSpec], name: str, value: object, *, owner: str
) -> object:
    """Validate one parameter value against ``schema``; return the coerced value.

    Raises
    ------
    ControllerConfigError
        Unknown name, wrong type or rejected value; the message names ``owner``, the
        parameter, the rule and the value.
    """
    table = {p.name: p for p in schema}
    if name not in table:
        msg = f"{owner}: unknown parameter {shown(name)}; known: {', '.join(sorted(table))}"
        raise ControllerConfigError(msg)
    return table[name].coerce(value, owner=owner)


def validate_params(
    schema: Iterable[ParamSpec], params: Mapping[str, object], *, owner: str
) -> dict[str, object]:
    """Validate a whole parameter mapping and fill in the defaults.

    Parameters
    ----------
    schema : iterable of ParamSpec
        The table, e.g. :data:`PID_PARAMS`.
    params : mapping
        Given values; names not in ``schema`` are an error.
    owner : str
        Controller name used in messages.

    Returns
    -------
    dict
        Every schema name mapped to its (coerced) value.
    """
    rows = list(schema)
    out = {p.name: p.default for p in rows}
    for name, value in params.items():
        out[name] = validate_param(rows, name, value, owner=owner)
    return out


def ros_defaults(schema: Iterable[ParamSpec]) -> list[tuple[str, object]]:
    """``(name, default)`` for ``declare_parameter`` of every ROS-declarable row.

    Rows of ``type is object`` are included with their ``ros_default`` (e.g.
    ``("gains", "")``: the node passes the path of the gain file), or skipped.
    """
    out: list[tuple[str, object]] = []
    for p in schema:
        if p.type is not object:
            out.append((p.name, p.default))
        elif p.ros_default is not None:
            out.append((p.name, p.ros_default))
    return out


_ANTI_WINDUP = one_of(*(a.value for a in AntiWindup))

PID_PARAMS: tuple[ParamSpec, ...] = (
    ParamSpec("kp", float, 0.3, "1/s", "proportional gain K_P (eq. 3.24; Tables 5.2/5.3)",
              non_negative),
    ParamSpec("ki", float, 0.05, "1/s^2", "integral gain K_I (eq. 3.24; Table 5.2)",
              non_negative),
    ParamSpec("kd", float, 0.05, "-", "derivative gain K_D (eq. 3.24; Table 5.2)",
              non_negative),
    ParamSpec("derivative_filter_tau", float, 0.2, "s",
              "time constant of the first-order filter on the measured length rate; 0 = raw",
              non_negative),
    ParamSpec("anti_windup", str, AntiWindup.CLAMP.value, "-",
              "integrator protection under saturation: none, clamp, back_calculation",
              _ANTI_WINDUP),
    ParamSpec("tracking_tau", float, 1.0, "s",
              "back-calculation tracking time constant T_t", positive),
    ParamSpec("integral_limit", float, 0.23, "m/s",
              "bound on the integral term K_I*int(e)dt (also limited to max_speed)",
              non_negative),
)
"""Parameters of the field PID (:class:`lar_controller.laws.pid.PidController`)."""

LQG_PARAMS: tuple[ParamSpec, ...] = (
    ParamSpec("gains", object, None, "-",
              "GainSet (or path to its .npz) from lar_controller.design.pipeline", None,
              ros_default=""),
    ParamSpec("geometry_hash", str, "", "-",
              "hash of the geometry in use; '' skips the hash check", None),
    ParamSpec("force", bool, False, "-",
              "use the gains even if designed for another geometry or rate", None),
)
"""Parameters of the model-based controllers (LQG, FF+LQG)."""

FF_PARAMS: tuple[ParamSpec, ...] = (
    ParamSpec("ff_scale", float, 1.0, "-",
              "multiplier of the feedforward term -K_ff w (eq. 6.26); 0 disables it",
              non_negative),
)
"""Extra parameters of the feedforward controllers (FF+PID, FF+LQG)."""

FF_PID_PARAMS: tuple[ParamSpec, ...] = (
    *FF_PARAMS,
    ParamSpec("ff_mode", str, "payout", "-",
              "FF+PID feedforward: 'payout' (static payout offset -Kff_payout w, sent as "
              "its rate) or 'velocity' (-Kff w added to the rate, section 6.4.2 as printed)",
              one_of("payout", "velocity")),
    ParamSpec("ff_filter_tau", float, 0.0, "s",
              "first-order low-pass on w before the payout-mode difference; 0 = none",
              non_negative),
)
"""Extra parameters of the FF+PID."""
