"""Mean wind: the power-law boundary-layer profile (eq. 3.26).

.. math:: U(h) = U_g \\left(\\frac{h}{h_g}\\right)^{\\gamma}

with γ = 0.30 and h_g = 500 m for the hilly terrain of the DRAO site (section 3.6).
Heights are metres above the ground (the inertial frame's Z). Below the ground the
mean speed is zero; above the boundary layer top it stays at ``U_g``.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from lar_wind.errors import WindParameterError

__all__ = ["check_profile_parameters", "check_reference", "gradient_speed", "mean_speed"]


def _finite(name: str, value: float) -> float:
    value = float(value)
    if not math.isfinite(value):
        raise WindParameterError.of(name, f"must be finite, got {value}")
    return value


def check_reference(U_ref: float, h_ref: float) -> None:
    """Validate a mean speed and the height it applies at; raise :class:`WindParameterError`.

    Parameters
    ----------
    U_ref : float
        Mean speed at the reference height [m/s], ≥ 0 (the scenario's ``speed``).
    h_ref : float
        Reference height [m], > 0 (the scenario's ``reference_height``).
    """
    if _finite("speed", U_ref) < 0.0:
        raise WindParameterError.of("speed", f"must be >= 0 m/s, got {U_ref}")
    if _finite("reference_height", h_ref) <= 0.0:
        raise WindParameterError.of("reference_height", f"must be > 0 m, got {h_ref}")


def check_profile_parameters(U_g: float, h_g: float, gamma: float) -> None:
    """Validate the parameters of eq. 3.26; raise :class:`WindParameterError` if bad.

    Parameters
    ----------
    U_g : float
        Gradient wind speed at the top of the boundary layer [m/s], ≥ 0.
    h_g : float
        Boundary-layer height [m], > 0.
    gamma : float
        Power-law exponent [-], in [0, 1].
    """
    if _finite("gradient speed U_g", U_g) < 0.0:
        msg = f"wind: gradient speed U_g must be >= 0 m/s, got {U_g}"
        raise WindParameterError(msg)
    if _finite("boundary_layer_height", h_g) <= 0.0:
        raise WindParameterError.of("boundary_layer_height", f"must be > 0 m, got {h_g}")
    if not 0.0 <= _finite("gamma", gamma) <= 1.0:
        raise WindParameterError.of("gamma", f"(power-law exponent) must be in [0, 1], got {gamma}")


def mean_speed(h: ArrayLike, U_g: float, h_g: float = 500.0,
               gamma: float = 0.30) -> np.ndarray | float:
    """Mean wind speed of the boundary-layer power law at height ``h``.

    .. math:: U = U_g (h / h_g)^{\\gamma}

    Parameters
    ----------
    h : array_like
        Height above the ground [m]. Values below 0 are clipped to 0 (speed 0);
        values above ``h_g`` are clipped to ``h_g`` (speed ``U_g``).
    U_g : float
        Gradient wind speed at the top of the boundary layer [m/s].
    h_g : float
        Boundary-layer height [m] (500).
    gamma : float
        Power-law exponent [-] (0.30).

    Returns
    -------
    U : ndarray or float
        Mean speed [m/s], same shape as ``h`` (a float for scalar ``h``).

    Raises
    ------
    WindParameterError
        If a parameter is out of range, or ``h`` is not finite.

    Notes
    -----
    Eq. 3.26 (section 3.6).
    """
    check_profile_parameters(U_g, h_g, gamma)
    harr = np.asarray(h, dtype=float)
    if not np.all(np.isfinite(harr)):
        msg = "wind: heights must be finite, got NaN or inf"
        raise WindParameterError(msg)
    hc = np.clip(harr, 0.0, h_g)
    U: np.ndarray = U_g * (hc / h_g) ** gamma
    if np.ndim(U) == 0:
        return float(U)
    return U


def gradient_speed(U_ref: float, h_ref: float, h_g: float = 500.0,
                   gamma: float = 0.30) -> float:
    """Gradient speed U_g that gives the mean speed ``U_ref`` at height ``h_ref``.

    Parameters
    ----------
    U_ref : float
        Mean speed at the reference height [m/s], ≥ 0.
    h_ref : float
        Reference height [m], > 0 (e.g. the platform anemometer).
    h_g : float
        Boundary-layer height [m].
    gamma : float
        Power-law exponent [-].

    Returns
    -------
    U_g : float
        Gradient wind speed [m/s] (eq. 3.26 inverted; ``U_ref`` itself if
        ``h_ref >= h_g``).
    """
    check_reference(U_ref, h_ref)
    check_profile_parameters(U_ref, h_g, gamma)
    return float(U_ref / (min(h_ref, h_g) / h_g) ** gamma)
