"""Turbulence statistics by height: ESDU intensities (eq. 3.27) and scale lengths (eq. 3.28).

Heights are metres above the ground. The ESDU fits start at 10 m ((h − 10)^0.25 is
not real below it) and the thesis extends them past the 300 m top of the ESDU data up
to the boundary-layer top h_g (section 3.6, "the intensities continue to vary"). Here
every statistic is evaluated at ``clip(h, H_MIN, h_g)`` with ``H_MIN = 10 m``: constant
below 10 m, following eqs. 3.27–3.28 between 10 m and h_g, constant above h_g.

A measured intensity at one height scales the whole σ_u/U profile (section 4.2.2,
step 4: "extrapolated from the measurement location using empirical data"):

.. math:: \\frac{\\sigma_u}{U}(h) = \\frac{TI_{meas}}{TI_{ESDU}(h_{ref})}\\,TI_{ESDU}(h)

and the ratios σ_v/σ_u, σ_w/σ_u keep their eq. 3.27 profiles (or a σ_w/σ_u override,
since the rig measures no vertical wind).

Note on eq. 3.27 as printed: σ_v/σ_u = 0.8 + h/100 and σ_w/σ_u = 0.5 + h/250 exceed 1
above 20 m and 125 m (2.55 and 1.2 at 175 m). We implement them as printed, since the
thesis is the specification; with the σ_u/U fit the products σ_v/U ≈ 0.28–0.33 and
σ_w/U ≈ 0.14–0.19 stay nearly constant with height. ``lateral_ratio`` /
``vertical_ratio`` overrides exist for studies with other assumptions.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from lar_wind.errors import WindParameterError

__all__ = [
    "H_MIN",
    "intensity_esdu",
    "intensity_ratios",
    "scale_lengths",
    "turbulence_sigmas",
]

H_MIN = 10.0  # lowest height of the ESDU fits [m]


def _heights(h: ArrayLike, h_g: float) -> np.ndarray:
    harr = np.asarray(h, dtype=float)
    if not np.all(np.isfinite(harr)):
        msg = "wind: heights must be finite, got NaN or inf"
        raise WindParameterError(msg)
    if np.any(harr < 0.0):
        msg = f"wind: heights must be >= 0 m, got {float(np.min(harr))}"
        raise WindParameterError(msg)
    if not (math.isfinite(h_g) and h_g > H_MIN):
        msg = f"wind: boundary_layer_height must be > {H_MIN} m, got {h_g}"
        raise WindParameterError(msg)
    clipped: np.ndarray = np.clip(harr, H_MIN, h_g)
    return clipped


def intensity_esdu(h: ArrayLike, h_g: float = 500.0) -> np.ndarray:
    """ESDU longitudinal turbulence intensity σ_u/U at height ``h``.

    .. math:: \\sigma_u / U = 0.35 - 0.0635\\,(h - 10)^{0.25}

    Parameters
    ----------
    h : array_like
        Height [m], ≥ 0 (clipped to [10 m, h_g]).
    h_g : float
        Boundary-layer height [m] (top of the extrapolation).

    Returns
    -------
    ndarray
        σ_u/U [-], shape of ``h`` (0.35 at and below 10 m, 0.1224 at 175 m).

    Notes
    -----
    Eq. 3.27, extended to h_g as described after it.
    """
    hs = _heights(h, h_g)
    return 0.35 - 0.0635 * (hs - H_MIN) ** 0.25


def intensity_ratios(h: ArrayLike, h_g: float = 500.0) -> tuple[np.ndarray, np.ndarray]:
    """Component ratios σ_v/σ_u = 0.8 + h/100 and σ_w/σ_u = 0.5 + h/250 (eq. 3.27).

    Parameters
    ----------
    h : array_like
        Height [m], ≥ 0 (clipped to [10 m, h_g]).
    h_g : float
        Boundary-layer height [m].

    Returns
    -------
    (ratio_v, ratio_w) : tuple of ndarray
        σ_v/σ_u and σ_w/σ_u [-].
    """
    hs = _heights(h, h_g)
    return 0.8 + hs / 100.0, 0.5 + hs / 250.0


def scale_lengths(h: ArrayLike, h_g: float = 500.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Turbulence scale lengths L_u, L_v, L_w (eq. 3.28).

    .. math::

        L_u = 280 (h/h_g)^{0.35},\\quad L_v = 140 (h/h_g)^{0.48},\\quad
        L_w = 0.35 h\\ (h \\le 400\\,m),\\ 140\\,m\\ (h > 400\\,m)

    Parameters
    ----------
    h : array_like
        Height [m], ≥ 0 (clipped to [10 m, h_g]).
    h_g : float
        Boundary-layer height [m] (500).

    Returns
    -------
    (L_u, L_v, L_w) : tuple of ndarray
        Scale lengths [m].
    """
    hs = _heights(h, h_g)
    r = hs / h_g
    L_w = np.where(hs <= 400.0, 0.35 * hs, 140.0)
    return 280.0 * r**0.35, 140.0 * r**0.48, L_w


def turbulence_sigmas(
    h: ArrayLike,
    U: ArrayLike,
    *,
    turbulence_intensity: float,
    reference_height: float,
    h_g: float = 500.0,
    vertical_ratio: float | None = None,
    lateral_ratio: float | None = None,
) -> np.ndarray:
    """Standard deviations σ_u, σ_v, σ_w of the gusts at heights ``h``.

    Parameters
    ----------
    h : array_like, shape (K,)
        Heights [m], ≥ 0.
    U : array_like, shape (K,)
        Mean speed at those heights [m/s] (eq. 3.26).
    turbulence_intensity : float
        Measured σ_u/U at ``reference_height`` [-], ≥ 0.
    reference_height : float
        Height of the measurement [m], > 0.
    h_g : float
        Boundary-layer height [m].
    vertical_ratio, lateral_ratio : float or None
        Overrides of σ_w/σ_u and σ_v/σ_u at every height [-]; None = eq. 3.27.

    Returns
    -------
    ndarray, shape (K, 3)
        σ_u, σ_v, σ_w [m/s].

    Notes
    -----
    Eq. 3.27 scaled by TI_meas / TI_ESDU(h_ref) (section 4.2.2, step 4).
    """
    if not (math.isfinite(turbulence_intensity) and turbulence_intensity >= 0.0):
        msg = f"wind: turbulence_intensity must be finite and >= 0, got {turbulence_intensity}"
        raise WindParameterError(msg)
    if not (math.isfinite(reference_height) and reference_height > 0.0):
        msg = f"wind: reference_height must be > 0 m, got {reference_height}"
        raise WindParameterError(msg)
    for name, value in (("vertical_ratio", vertical_ratio), ("lateral_ratio", lateral_ratio)):
        if value is not None and not (math.isfinite(value) and value >= 0.0):
            msg = f"wind: {name} must be finite and >= 0, got {value}"
            raise WindParameterError(msg)
    harr = np.atleast_1d(np.asarray(h, dtype=float))
    Uarr = np.broadcast_to(np.asarray(U, dtype=float), harr.shape)
    scale = turbulence_intensity / float(intensity_esdu(reference_height, h_g))
    sigma_u = scale * intensity_esdu(harr, h_g) * Uarr
    rv, rw = intensity_ratios(harr, h_g)
    if lateral_ratio is not None:
        rv = np.full_like(rv, lateral_ratio)
    if vertical_ratio is not None:
        rw = np.full_like(rw, vertical_ratio)
    return np.column_stack([sigma_u, rv * sigma_u, rw * sigma_u])
