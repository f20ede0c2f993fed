"""Gauss–Markov models of the leash disturbance and the shaping filter of the Kalman filter.

The leash force per unit platform mass, ``w(t)`` [m/s²], is not white. The Kalman filter
models each component as the output of a first- or second-order Gauss–Markov (GM) process
driven by zero-mean white Gaussian noise (section 6.3.5, eqs. 6.17–6.23, Table 6.3):

* first order (eq. 6.17): ``ẇ* = −w*/τ + n``, noise intensity ``Q = 2σ²/τ``, autocorrelation
  ``Ψ(t) = σ² exp(−|t|/τ)``;
* second order (eqs. 6.18–6.20): ``H(s) = (a s + b)/(s² + 2ζω_n s + ω_n²)`` with unit
  intensity (``Q = 1``) and ``a = (2σ²ω_n sin α)^½``, ``b = (2σ²ω_n³ sin α)^½``,
  ``c = b − 2aζω_n``, ``α = atan(ζ/√(1−ζ²))``. For these ``b = aω_n`` and (derived here,
  from the Lyapunov equation) the autocorrelation is exactly
  ``Ψ(t) = σ² exp(−ζω_n|t|) cos(ω_n√(1−ζ²) t)``, which is what :func:`fit_gauss_markov`
  fits.

Notes on Table 6.3: ``Q = 2σ²/τ`` reproduces ``Q_z = 0.888`` but gives 0.019 (not 0.015)
for ``w_x``; the second-order entries ``a = 0.0255``, ``c = 0.0227``, ``ζ = 0.1`` imply
``ω_n ≈ 1.11 rad/s`` through ``c = aω_n − 2aζω_n`` but a variance of about 0.003, not
3.26. :data:`TABLE_6_3` keeps σ², τ and ζ of the table and that ω_n. Eq. 6.22 prints
``+τ⁻¹`` on the diagonal of ``F*``; the stable ``−τ⁻¹`` of eq. 6.17 is used.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from lar_controller.errors import DesignError

__all__ = [
    "TABLE_6_3",
    "GaussMarkov",
    "autocorrelation",
    "fit_disturbance",
    "fit_gauss_markov",
    "shaping_filter",
]


@dataclass(frozen=True)
class GaussMarkov:
    """A first- or second-order Gauss–Markov process (eqs. 6.17–6.20).

    Attributes
    ----------
    order : int
        1 or 2.
    sigma2 : float
        Variance σ² of the output [(m/s²)²].
    tau : float
        Correlation time τ [s] (order 1; ``nan`` otherwise).
    zeta : float
        Damping ratio ζ [-] (order 2; ``nan`` otherwise).
    omega_n : float
        Natural frequency ω_n [rad/s] (order 2; ``nan`` otherwise).
    """

    order: int
    sigma2: float
    tau: float = math.nan
    zeta: float = math.nan
    omega_n: float = math.nan

    def __post_init__(self) -> None:
        if self.order not in (1, 2):
            msg = f"GaussMarkov: order must be 1 or 2, got {self.order!r}"
            raise DesignError(msg)
        if not self.sigma2 > 0.0:
            msg = f"GaussMarkov: sigma2 must be > 0, got {self.sigma2!r}"
            raise DesignError(msg)
        if self.order == 1 and not self.tau > 0.0:
            msg = f"GaussMarkov: tau must be > 0 s, got {self.tau!r}"
            raise DesignError(msg)
        if self.order == 2 and not (0.0 < self.zeta < 1.0 and self.omega_n > 0.0):
            msg = (f"GaussMarkov: need 0 < zeta < 1 and omega_n > 0 rad/s, "
                   f"got zeta={self.zeta!r}, omega_n={self.omega_n!r}")
            raise DesignError(msg)

    @property
    def Q(self) -> float:
        """Intensity of the driving white noise: ``2σ²/τ`` (order 1) or 1 (order 2)."""
        return 2.0 * self.sigma2 / self.tau if self.order == 1 else 1.0

    @property
    def abc(self) -> tuple[float, float, float]:
        """``(a, b, c)`` of eq. 6.20 (order 2); ``(1, nan, nan)`` for order 1."""
        if self.order == 1:
            return 1.0, math.nan, math.nan
        sin_alpha = math.sin(math.atan(self.zeta / math.sqrt(1.0 - self.zeta**2)))
        a = math.sqrt(2.0 * self.sigma2 * self.omega_n * sin_alpha)
        b = math.sqrt(2.0 * self.sigma2 * self.omega_n**3 * sin_alpha)
        return a, b, b - 2.0 * a * self.zeta * self.omega_n

    def state_space(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(F, H, C)`` with ``ẋ = F x + H n``, ``w* = C x`` (eqs. 6.17, 6.19)."""
        if self.order == 1:
            return np.array([[-1.0 / self.tau]]), np.array([[1.0]]), np.array([[1.0]])
        a, _, c = self.abc
        F = np.array([[0.0, 1.0], [-self.omega_n**2, -2.0 * self.zeta * self.omega_n]])
        return F, np.array([[a], [c]]), np.array([[1.0, 0.0]])

    def autocorrelation(self, lags: np.ndarray) -> np.ndarray:
        """Model autocorrelation ``Ψ(t)`` at ``lags`` [s] (units of σ²)."""
        t = np.abs(np.asarray(lags, dtype=float))
        if self.order == 1:
            return self.sigma2 * np.exp(-t / self.tau)
        wd = self.omega_n * math.sqrt(1.0 - self.zeta**2)
        return self.sigma2 * np.exp(-self.zeta * self.omega_n * t) * np.cos(wd * t)


# Table 6.3 (see the module notes for the ω_n of w_y).
TABLE_6_3: tuple[GaussMarkov, GaussMarkov, GaussMarkov] = (
    GaussMarkov(order=1, sigma2=1.15, tau=120.0),
    GaussMarkov(order=2, sigma2=3.26, zeta=0.1, omega_n=0.0227 / (0.0255 * (1.0 - 0.2))),
    GaussMarkov(order=1, sigma2=6.66, tau=15.0),
)
"""Shaping filters of the May 27, 2005 leash disturbance (w_x, w_y, w_z), Table 6.3."""


def autocorrelation(record: np.ndarray, max_lag: int) -> np.ndarray:
    """Biased sample autocorrelation of a record, lags ``0 .. max_lag`` (samples).

    The mean is removed first; computed with an FFT (zero padded, no wrap-around).
    """
    x = np.asarray(record, dtype=float).reshape(-1)
    x = x - x.mean()
    n = x.size
    nfft = 1 << (2 * n - 1).bit_length()
    f = np.fft.rfft(x, nfft)
    acf = np.fft.irfft(f * np.conj(f), nfft)[: max_lag + 1]
    return acf / n


def fit_gauss_markov(
    record: np.ndarray,
    dt: float,
    *,
    order: int = 1,
    max_lag: float | None = None,
) -> GaussMarkov:
    """Fit a first- or second-order Gauss–Markov model to a record's autocorrelation.

    Parameters
    ----------
    record : array_like, shape (k,)
        One disturbance component, uniformly sampled [any unit; σ² is in its square].
    dt : float
        Sample interval [s].
    order : {1, 2}, keyword-only
        Model order (Table 6.3 uses 1 for w_x, w_z and 2 for w_y).
    max_lag : float, optional, keyword-only
        Longest lag fitted [s]; default a tenth of the record length.

    Returns
    -------
    GaussMarkov
        σ² is the sample variance; τ (order 1) or ζ, ω_n (order 2) minimise the
        squared error of the normalised autocorrelation over ``0 .. max_lag``.

    Notes
    -----
    Section 6.3.5, Figure 6.19, Table 6.3.
    """
    x = np.asarray(record, dtype=float).reshape(-1)
    if not dt > 0.0:
        msg = f"fit_gauss_markov: dt must be > 0 s, got {dt!r}"
        raise DesignError(msg)
    if x.size < 16 or not np.all(np.isfinite(x)):
        n_finite = int(np.isfinite(x).sum())
        msg = f"fit_gauss_markov: need >= 16 finite samples, got {x.size} ({n_finite} finite)"
        raise DesignError(msg)
    if order not in (1, 2):
        msg = f"fit_gauss_markov: order must be 1 or 2, got {order!r}"
        raise DesignError(msg)
    window = max_lag if max_lag is not None else x.size * dt / 10.0
    n_lag = max(4, min(x.size - 1, round(window / dt)))
    acf = autocorrelation(x, n_lag)
    sigma2 = float(acf[0])
    if not sigma2 > 0.0:
        msg = "fit_gauss_markov: the record is constant (zero variance)"
        raise DesignError(msg)
    rho = acf / sigma2
    t = np.arange(n_lag + 1) * dt
    if order == 1:
        below = np.nonzero(rho < math.exp(-1.0))[0]
        tau0 = t[below[0]] if below.size else t[-1]
        res = least_squares(lambda p: np.exp(-t / np.exp(p[0])) - rho, [math.log(max(tau0, dt))])
        return GaussMarkov(order=1, sigma2=sigma2, tau=float(np.exp(res.x[0])))
    spec = np.abs(np.fft.rfft(x - x.mean()))
    freqs = np.fft.rfftfreq(x.size, dt) * 2.0 * math.pi
    w0 = max(float(freqs[1 + np.argmax(spec[1:])]), 2.0 * math.pi / (x.size * dt))

    def resid(p: np.ndarray) -> np.ndarray:
        zeta, wn = 1.0 / (1.0 + np.exp(-p[0])), np.exp(p[1])
        return np.exp(-zeta * wn * t) * np.cos(wn * math.sqrt(1.0 - zeta**2) * t) - rho

    res = least_squares(resid, [math.log(0.2 / 0.8), math.log(w0)])
    zeta = float(1.0 / (1.0 + np.exp(-res.x[0])))
    return GaussMarkov(order=2, sigma2=sigma2, zeta=zeta, omega_n=float(np.exp(res.x[1])))


def fit_disturbance(
    record: np.ndarray,
    dt: float,
    *,
    orders: Sequence[int] = (1, 2, 1),
    max_lag: float | None = None,
) -> tuple[GaussMarkov, ...]:
    """Fit one Gauss–Markov model per column of a disturbance record (``lar fit-gm``).

    Parameters
    ----------
    record : array_like, shape (k, p)
        Disturbance components per unit platform mass [m/s²], e.g. (w_x, w_y, w_z).
    dt : float
        Sample interval [s].
    orders : sequence of int, keyword-only
        Model order per column; Table 6.3 uses (1, 2, 1).
    max_lag : float, optional, keyword-only
        Longest lag fitted [s] (see :func:`fit_gauss_markov`).
    """
    w = np.asarray(record, dtype=float)
    if w.ndim != 2 or w.shape[1] != len(orders):
        msg = (f"fit_disturbance: record must have shape (k, {len(orders)}) to match "
               f"orders {tuple(orders)}, got {w.shape}")
        raise DesignError(msg)
    return tuple(fit_gauss_markov(w[:, j], dt, order=o, max_lag=max_lag)
                 for j, o in enumerate(orders))


def shaping_filter(
    models: Sequence[GaussMarkov],
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Block-diagonal shaping filter of the disturbance components (eqs. 6.22–6.23).

    Parameters
    ----------
    models : sequence of GaussMarkov
        One model per disturbance component (w_x, w_y, w_z).

    Returns
    -------
    F : numpy.ndarray, shape (n_s, n_s)
        Shaping dynamics ``F*``.
    H : numpy.ndarray, shape (n_s, n_w)
        White-noise input ``H*`` (one column per component).
    Cw : numpy.ndarray, shape (n_w, n_s)
        Output map ``w* = Cw s``.
    Qn : numpy.ndarray, shape (n_w, n_w)
        Intensities of the driving noises, ``diag(Q_i)`` (eq. 6.23).
    """
    if len(models) == 0:
        msg = "shaping_filter: need at least one Gauss-Markov model"
        raise DesignError(msg)
    blocks = [m.state_space() for m in models]
    n_s = sum(b[0].shape[0] for b in blocks)
    n_w = len(models)
    F, H, Cw = np.zeros((n_s, n_s)), np.zeros((n_s, n_w)), np.zeros((n_w, n_s))
    i = 0
    for j, (Fj, Hj, Cj) in enumerate(blocks):
        k = Fj.shape[0]
        F[i:i + k, i:i + k] = Fj
        H[i:i + k, j:j + 1] = Hj
        Cw[j:j + 1, i:i + k] = Cj
        i += k
    return F, H, Cw, np.diag([m.Q for m in models])
