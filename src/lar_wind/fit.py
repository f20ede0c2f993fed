"""Recreating a measured wind (section 4.2.2): fit a record's statistics.

Input: a record of horizontal wind speed and direction at one height (the platform
anemometer). CSV with a header row and columns

- ``time_s`` — time [s], strictly increasing (any origin);
- ``speed_mps`` — horizontal speed [m/s], ≥ 0;
- ``direction_deg`` — θ_w, the direction the wind blows TOWARD, from +X (north)
  toward +Y (west) [deg], the convention of the scenario's ``wind.direction_deg``;
  or instead ``direction_from_deg`` — the meteorological direction the wind comes
  FROM, clockwise from north [deg] (converted: θ_w = −(from + 180°)).

Steps (numbered as in section 4.2.2):

3. **Direction** (done first): θ̄ = the direction of the mean wind vector
   (vector average of speed·(cos θ, sin θ)); the thesis also averages the aerostat's
   mean yaw, pass the combined value to the scenario if available.
1. **Trend**: the samples are projected on θ̄ — along-wind u = speed·cos(θ − θ̄),
   lateral v = speed·sin(θ − θ̄) — and a least-squares polynomial of degree
   ``trend_degree`` (default 2) in time is fitted through u; its mean over the record
   is the mean speed U, and the trend goes to the scenario as ``trend_knots`` knots
   of factor p(t)/U (piecewise linear in the kernel), times from the record's start.
2. **Profile**: the power law of eq. 3.26 through U at the measurement height.
4. **Intensity**: TI = σ(u − p) / U, the detrended longitudinal intensity. (The
   plain speed is not used: with σ_v/σ_u = 2.55 at 175 m (eq. 3.27) its
   v²/2U term would inflate σ by ~15 %.) Other heights follow eq. 3.27 scaled by
   TI / TI_ESDU(h_ref) (:func:`lar_wind.statistics.turbulence_sigmas`). σ_v = σ(v)
   is reported for comparison with eq. 3.27 but not used (the thesis uses eq. 3.27).
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from lar_wind.errors import WindRecordError
from lar_wind.spec import WindSpec
from lar_wind.statistics import intensity_esdu, intensity_ratios, turbulence_sigmas

__all__ = ["WindFit", "WindRecord", "fit_record", "read_record"]


@dataclass(frozen=True, eq=False)
class WindRecord:
    """A measured wind record at one height.

    Attributes
    ----------
    t : ndarray  Time [s], strictly increasing.
    speed : ndarray  Horizontal speed [m/s].
    direction : ndarray  θ_w, direction blown toward, from +X toward +Y [rad].
    """

    t: np.ndarray
    speed: np.ndarray
    direction: np.ndarray

    def __post_init__(self) -> None:
        n = self.t.shape[0]
        if self.t.ndim != 1 or self.speed.shape != (n,) or self.direction.shape != (n,):
            msg = (f"wind record: time, speed and direction must be 1-D of equal length, "
                   f"got {self.t.shape}, {self.speed.shape}, {self.direction.shape}")
            raise WindRecordError(msg)
        if n < 10:
            msg = f"wind record: need at least 10 samples, got {n}"
            raise WindRecordError(msg)
        for name, a in (("time_s", self.t), ("speed_mps", self.speed),
                        ("direction", self.direction)):
            if not np.all(np.isfinite(a)):
                i = int(np.flatnonzero(~np.isfinite(a))[0])
                msg = f"wind record: {name} must be finite, got {a[i]} at data row {i + 1}"
                raise WindRecordError(msg)
        if np.any(np.diff(self.t) <= 0.0):
            i = int(np.flatnonzero(np.diff(self.t) <= 0.0)[0])
            msg = f"wind record: time_s must increase strictly, data row {i + 2}: {self.t[i + 1]}"
            raise WindRecordError(msg)
        if np.any(self.speed < 0.0):
            msg = f"wind record: speed_mps must be >= 0, got {float(self.speed.min())}"
            raise WindRecordError(msg)


def read_record(path: str | Path) -> WindRecord:
    """Read a wind record CSV (module docstring for the columns).

    Raises
    ------
    WindRecordError
        Missing file or column, non-numeric or non-finite value, time not increasing.
    """
    p = Path(path)
    try:
        with p.open(newline="") as fh:
            rows = list(csv.reader(line for line in fh if not line.lstrip().startswith("#")))
    except OSError as exc:
        msg = f"wind record {p}: cannot read ({exc.strerror})"
        raise WindRecordError(msg) from exc
    except (UnicodeDecodeError, csv.Error) as exc:  # a binary file; its bytes are not shown
        msg = f"wind record {p}: not a CSV text file ({type(exc).__name__})"
        raise WindRecordError(msg) from None
    if not rows:
        msg = f"wind record {p}: empty file"
        raise WindRecordError(msg)
    header = [h.strip() for h in rows[0]]
    dir_col = "direction_deg" if "direction_deg" in header else "direction_from_deg"
    for col in ("time_s", "speed_mps", dir_col):
        if col not in header:
            msg = (f"wind record {p}: missing column {col!r} (the header line has "
                   f"{len(header)} columns; need time_s, speed_mps and direction_deg or "
                   "direction_from_deg)")
            raise WindRecordError(msg)
    idx = [header.index(c) for c in ("time_s", "speed_mps", dir_col)]
    try:
        data = np.array([[float(r[i]) for i in idx] for r in rows[1:] if r], dtype=float)
    except (ValueError, IndexError) as exc:
        msg = f"wind record {p}: a non-numeric or missing value ({type(exc).__name__})"
        raise WindRecordError(msg) from None
    if data.shape[0] == 0:
        msg = f"wind record {p}: no data rows"
        raise WindRecordError(msg)
    deg = data[:, 2] if dir_col == "direction_deg" else -(data[:, 2] + 180.0)
    return WindRecord(data[:, 0], data[:, 1], np.radians(deg))


@dataclass(frozen=True)
class WindFit:
    """Fitted statistics of a wind record.

    Attributes
    ----------
    speed : float  Mean speed U over the record [m/s].
    direction : float  Circular-mean θ_w [rad] in (−π, π].
    turbulence_intensity : float  Detrended σ_u/U [-].
    sigma_u : float  Detrended speed standard deviation [m/s].
    sigma_v_estimate : float  σ of the lateral component [m/s] (reported, not used).
    reference_height : float  Measurement height [m].
    trend : tuple of (t [s], factor [-])  Trend knots from the record start.
    trend_coefficients : tuple of float  Polynomial coefficients, highest power first,
        in t − t_0 [s].
    duration : float  Record length [s].
    """

    speed: float
    direction: float
    turbulence_intensity: float
    sigma_u: float
    sigma_v_estimate: float
    reference_height: float
    trend: tuple[tuple[float, float], ...]
    trend_coefficients: tuple[float, ...]
    duration: float

    def wind_spec(self, *, gamma: float = 0.30,
                  boundary_layer_height: float = 500.0) -> WindSpec:
        """The :class:`~lar_wind.spec.WindSpec` of this wind (eq. 3.27 σ ratios), for
        :func:`lar_wind.field.build_wind_field` (``duration`` = :attr:`duration`)."""
        return WindSpec(speed=self.speed, reference_height=self.reference_height,
                        direction=self.direction, gamma=gamma,
                        boundary_layer_height=boundary_layer_height,
                        turbulence_intensity=self.turbulence_intensity, trend=self.trend)

    def profile(self, heights: np.ndarray, *, gamma: float = 0.30,
                boundary_layer_height: float = 500.0) -> np.ndarray:
        """σ_u/U, σ_v/U, σ_w/U [-] at ``heights`` [m] (eq. 3.27 scaled), shape (K, 3)."""
        h = np.atleast_1d(np.asarray(heights, dtype=float))
        sig = turbulence_sigmas(h, np.ones_like(h), turbulence_intensity=self.turbulence_intensity,
                                reference_height=self.reference_height, h_g=boundary_layer_height)
        return sig

    def summary(self) -> dict[str, object]:
        """JSON-friendly summary (degrees for the direction)."""
        rv, _ = intensity_ratios(self.reference_height)
        return {
            "speed_mps": self.speed, "direction_deg": math.degrees(self.direction),
            "turbulence_intensity": self.turbulence_intensity, "sigma_u_mps": self.sigma_u,
            "sigma_v_estimate_mps": self.sigma_v_estimate,
            "sigma_v_over_sigma_u_measured": (self.sigma_v_estimate / self.sigma_u
                                              if self.sigma_u > 0 else None),
            "sigma_v_over_sigma_u_eq_3_27": float(rv),
            "esdu_intensity_at_height": float(intensity_esdu(self.reference_height)),
            "reference_height_m": self.reference_height, "duration_s": self.duration,
            "trend": [list(k) for k in self.trend],
            "trend_coefficients": list(self.trend_coefficients),
        }


def fit_record(record: WindRecord, *, reference_height: float, trend_degree: int = 2,
               trend_knots: int = 11) -> WindFit:
    """Fit the mean trend, mean direction and turbulence intensity of a record.

    Parameters
    ----------
    record : WindRecord
        Measured speed and direction at ``reference_height``.
    reference_height : float
        Measurement height [m], > 0.
    trend_degree : int
        Degree of the trend polynomial (0 = constant mean, no trend), 0–5.
    trend_knots : int
        Number of knots of the piecewise-linear trend handed to the scenario (≥ 2).

    Returns
    -------
    WindFit

    Raises
    ------
    WindRecordError
        Parameters out of range or zero mean speed.

    Notes
    -----
    Section 4.2.2, steps 1–4; see the module docstring.
    """
    if not (math.isfinite(reference_height) and reference_height > 0.0):
        msg = f"wind fit: reference_height must be > 0 m, got {reference_height}"
        raise WindRecordError(msg)
    if not 0 <= trend_degree <= 5:
        msg = f"wind fit: trend_degree must be in 0..5, got {trend_degree}"
        raise WindRecordError(msg)
    if trend_knots < 2:
        msg = f"wind fit: trend_knots must be >= 2, got {trend_knots}"
        raise WindRecordError(msg)
    t = record.t - record.t[0]
    T = float(t[-1])
    C = float(np.mean(record.speed * np.cos(record.direction)))
    S = float(np.mean(record.speed * np.sin(record.direction)))
    theta = math.atan2(S, C)
    u = record.speed * np.cos(record.direction - theta)
    v = record.speed * np.sin(record.direction - theta)
    U = float(np.mean(u))
    if not U > 0.0:
        msg = "wind fit: the mean speed of the record is 0 m/s; no intensity can be formed"
        raise WindRecordError(msg)
    coef = np.polyfit(t / T, u, trend_degree)  # scaled time: well conditioned
    sigma_u = float(np.std(u - np.polyval(coef, t / T)))
    sigma_v = float(np.std(v))
    knots: tuple[tuple[float, float], ...] = ()
    if trend_degree > 0:
        tk = np.linspace(0.0, T, trend_knots)
        fk = np.polyval(coef, tk / T) / U
        knots = tuple((float(a), float(b)) for a, b in zip(tk, np.maximum(fk, 0.0), strict=True))
    coef_t = coef / T ** np.arange(trend_degree, -1, -1)  # back to seconds
    return WindFit(speed=U, direction=theta, turbulence_intensity=sigma_u / U,
                   sigma_u=sigma_u, sigma_v_estimate=sigma_v,
                   reference_height=float(reference_height), trend=knots,
                   trend_coefficients=tuple(float(c) for c in coef_t), duration=T)
