"""The wind specification: one frozen, validated record from the scenario to the field.

:class:`WindSpec` holds the physical parameters of a scenario's wind (section 3.6,
section 4.2.2) in SI units and radians, under the names used everywhere downstream:
the config loader builds it from the ``wind:`` YAML keys (``speed_mps`` →
:attr:`~WindSpec.speed`, ``reference_height_m`` → :attr:`~WindSpec.reference_height`,
``direction_deg`` → :attr:`~WindSpec.direction` in rad, ...), the scenario carries it,
and :func:`lar_wind.field.build_wind_field` and :func:`lar_wind.turbulence.generate_gusts`
take it as it is. It is validated once, in ``__post_init__``; nothing downstream checks
these values again.

The numerical settings of the gust synthesis (record length, level spacing, sample
interval, ...) are not part of the wind and stay keyword arguments of the builders.

Examples
--------
>>> spec = WindSpec(speed=5.0, reference_height=175.0, turbulence_intensity=0.14)
>>> round(spec.gradient_speed, 4)
6.8509
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from lar_msgs.errors import shown
from lar_wind.errors import WindParameterError
from lar_wind.profile import check_profile_parameters, check_reference, gradient_speed, mean_speed
from lar_wind.statistics import turbulence_sigmas

__all__ = ["WindSpec"]

Knots = tuple[tuple[float, float], ...]


def _finite(parameter: str, value: object) -> float:
    try:
        number = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise WindParameterError.of(parameter, f"must be a number, got {shown(value)}") from None
    if not math.isfinite(number):
        raise WindParameterError.of(parameter, f"must be finite, got {number}")
    return number


def _ratio(parameter: str, value: float | None) -> float | None:
    if value is None:
        return None
    number = float(value)
    if not (math.isfinite(number) and number >= 0.0):
        raise WindParameterError.of(parameter, f"must be finite and >= 0, got {number}")
    return number


def _knots(trend: object) -> Knots:
    """Validate trend knots ``((t [s], factor [-]), ...)``; return them as float tuples."""
    try:
        knots = np.asarray(trend, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        reason = f"must be a sequence of (t_s, factor) pairs, got {shown(trend)}"
        raise WindParameterError.of("trend", reason) from exc
    if knots.size == 0:
        return ()
    if knots.ndim != 2 or knots.shape[1] != 2:
        reason = f"must be a sequence of (t_s, factor) pairs, got shape {knots.shape}"
        raise WindParameterError.of("trend", reason)
    if not np.all(np.isfinite(knots)):
        raise WindParameterError.of("trend", "knots must be finite")
    if np.any(np.diff(knots[:, 0]) <= 0.0):
        reason = f"knot times must increase strictly, got {knots[:, 0].tolist()}"
        raise WindParameterError.of("trend", reason)
    if np.any(knots[:, 1] < 0.0):
        raise WindParameterError.of("trend", f"factors must be >= 0, got {knots[:, 1].tolist()}")
    return tuple((float(t), float(f)) for t, f in knots)


@dataclass(frozen=True)
class WindSpec:
    """Wind of a scenario (section 3.6, 4.2.2), SI units, validated on construction.

    Attributes
    ----------
    speed : float
        Mean wind speed U at ``reference_height`` [m/s], ≥ 0.
    reference_height : float
        Height where ``speed`` and ``turbulence_intensity`` apply [m], > 0 (the platform
        anemometer's height for the flights).
    direction : float
        θ_w, direction the wind blows toward [rad], from +X toward +Y (π blows along −X,
        section 4.3.3).
    gamma : float
        Power-law exponent γ of eq. 3.26 [-], in [0, 1] (0.30).
    boundary_layer_height : float
        h_g of eq. 3.26 [m], > 0 (500).
    turbulence_intensity : float
        σ_u/U at ``reference_height`` [-], ≥ 0; 0 = steady wind. The ESDU height profile
        (eq. 3.27) is scaled to pass through it; > 0 needs ``speed`` > 0.
    vertical_ratio : float or None
        σ_w/σ_u override at every height [-], ≥ 0; None = eq. 3.27.
    lateral_ratio : float or None
        σ_v/σ_u override at every height [-], ≥ 0; None = eq. 3.27 (which, as printed,
        grows to ≈ 4 at the aerostat; see docs/wind.md and docs/validation.md).
    trend : tuple of (t [s], factor [-])
        Knots of a piecewise-linear factor on the mean speed (section 4.2.2 step 1),
        times strictly increasing, factors ≥ 0; empty = none.

    Raises
    ------
    WindParameterError
        On construction, naming the field (:attr:`WindParameterError.parameter`) and
        the value, e.g. ``"wind: reference_height must be > 0 m, got -5.0"``.
    """

    speed: float = 0.0
    reference_height: float = 175.0
    direction: float = math.pi
    gamma: float = 0.30
    boundary_layer_height: float = 500.0
    turbulence_intensity: float = 0.0
    vertical_ratio: float | None = None
    lateral_ratio: float | None = None
    trend: Knots = ()

    def __post_init__(self) -> None:
        U = _finite("speed", self.speed)
        h_ref = _finite("reference_height", self.reference_height)
        h_g = _finite("boundary_layer_height", self.boundary_layer_height)
        gamma = _finite("gamma", self.gamma)
        TI = _finite("turbulence_intensity", self.turbulence_intensity)
        check_reference(U, h_ref)
        check_profile_parameters(U, h_g, gamma)
        if TI < 0.0:
            raise WindParameterError.of("turbulence_intensity", f"must be >= 0, got {TI}")
        if TI > 0.0 and U == 0.0:
            raise WindParameterError.of(
                "turbulence_intensity",
                f"must be 0 in still air (speed 0 m/s; sigma_u = TI * U), got {TI:g}")
        values: dict[str, object] = {
            "speed": U, "reference_height": h_ref,
            "direction": _finite("direction", self.direction), "gamma": gamma,
            "boundary_layer_height": h_g, "turbulence_intensity": TI,
            "vertical_ratio": _ratio("vertical_ratio", self.vertical_ratio),
            "lateral_ratio": _ratio("lateral_ratio", self.lateral_ratio),
            "trend": _knots(self.trend)}
        for name, value in values.items():
            object.__setattr__(self, name, value)

    @property
    def steady(self) -> bool:
        """True if the wind has no turbulence (``turbulence_intensity == 0``)."""
        return self.turbulence_intensity == 0.0

    @property
    def gradient_speed(self) -> float:
        """U_g of eq. 3.26 [m/s] that gives ``speed`` at ``reference_height``."""
        return gradient_speed(self.speed, self.reference_height, self.boundary_layer_height,
                              self.gamma)

    def without_turbulence(self) -> WindSpec:
        """The same mean wind (profile, direction, trend) with no gusts."""
        return dataclasses.replace(self, turbulence_intensity=0.0)

    def mean_speed(self, h: ArrayLike) -> np.ndarray | float:
        """Mean speed U(h) [m/s] of eq. 3.26 at heights ``h`` [m] (no trend)."""
        return mean_speed(h, self.gradient_speed, self.boundary_layer_height, self.gamma)

    def sigmas(self, h: ArrayLike, U: ArrayLike) -> np.ndarray:
        """σ_u, σ_v, σ_w [m/s] at heights ``h`` [m] with mean speeds ``U`` [m/s], (K, 3).

        Notes
        -----
        Eq. 3.27 scaled to ``turbulence_intensity`` at ``reference_height``
        (:func:`lar_wind.statistics.turbulence_sigmas`).
        """
        return turbulence_sigmas(h, U, turbulence_intensity=self.turbulence_intensity,
                                 reference_height=self.reference_height,
                                 h_g=self.boundary_layer_height,
                                 vertical_ratio=self.vertical_ratio,
                                 lateral_ratio=self.lateral_ratio)
