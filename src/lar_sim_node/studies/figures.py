"""Figures of the analysis commands: the Bode plot of Figure 5.1 and the gust PSD of Figure 4.6.

``lar bode`` and ``lar wind psd`` compute; these functions draw. Each returns a
:class:`matplotlib.figure.Figure` built without ``pyplot`` (no backend chosen, no global
figure state); the command saves it. The inertial-range slope fit that the gust figure
annotates is :func:`inertial_slope`, so the command can print the same numbers.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["bode_figure", "gust_psd_figure", "inertial_slope"]


def bode_figure(f: np.ndarray, mag: np.ndarray, ph: np.ndarray, title: str) -> Figure:
    """Magnitude [dB re 1 m/m] and phase [deg] of winch → platform x, y, z (Figure 5.1).

    Parameters
    ----------
    f : numpy.ndarray, shape (k,)
        Frequencies [Hz].
    mag, ph : numpy.ndarray, shape (3, k)
        |Δx/Δu|, |Δy/Δu|, |Δz/Δu| [m/m] and their phases [deg].
    title : str
        Figure title.
    """
    from matplotlib.figure import Figure

    fig = Figure(figsize=(12, 6))
    axes = fig.subplots(2, 3, sharex=True)
    for k, name in enumerate("xyz"):
        axes[0, k].semilogx(f, 20.0 * np.log10(np.maximum(mag[k], 1e-300)))
        axes[0, k].set_title(f"platform {name}")
        axes[1, k].semilogx(f, ph[k])
        axes[1, k].set_xlabel("frequency [Hz]")
        for ax in axes[:, k]:
            ax.grid(True, which="both", alpha=0.3)
    axes[0, 0].set_ylabel("magnitude [dB re 1 m/m]")
    axes[1, 0].set_ylabel("phase [deg]")
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def inertial_slope(f: np.ndarray, S: np.ndarray, band: np.ndarray) -> float:
    """Log-log slope of the PSD ``S`` over the frequencies in ``band`` (NaN if ≤ 3 points).

    Von Kármán's inertial range has slope −5/3 (eq. 3.29 at high frequency).
    """
    if band.sum() <= 3:
        return math.nan
    return float(np.polyfit(np.log(f[band]), np.log(S[band]), 1)[0])


def gust_psd_figure(f: np.ndarray, S: np.ndarray, X: np.ndarray, targets: np.ndarray,
                    sigma: np.ndarray, band: np.ndarray, title: str) -> Figure:
    """Welch PSD of the u, v, w gusts against the von Kármán target and −5/3 (Figure 4.6).

    Parameters
    ----------
    f : numpy.ndarray, shape (k,)
        Welch frequencies [Hz] (``f[0] = 0`` is not drawn).
    S : numpy.ndarray, shape (k, 3)
        Simulated PSD of u, v, w [m²/s²/Hz].
    X : numpy.ndarray, shape (T, 3)
        The gust records (for their σ in the panel titles) [m/s].
    targets : numpy.ndarray, shape (3, k - 1)
        Von Kármán PSD at ``f[1:]`` (eq. 3.29) [m²/s²/Hz].
    sigma : numpy.ndarray, shape (3,)
        Target σ_u, σ_v, σ_w (eq. 3.27) [m/s].
    band : numpy.ndarray of bool, shape (k,)
        The inertial range where the −5/3 line is fitted and drawn.
    title : str
        Figure title.
    """
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.0, 9.0))
    axes = fig.subplots(3, 1, sharex=True)
    names = ("along-wind u", "lateral v", "vertical w")
    for c, ax in enumerate(axes):
        ax.loglog(f[1:], S[1:, c], lw=0.8, label="simulated (Welch)")
        ax.loglog(f[1:], targets[c], "k--", lw=1.2, label="von Kármán target (eq. 3.29)")
        slope = inertial_slope(f, S[:, c], band)
        if band.sum() > 3:
            f0 = f[band][0]
            ax.loglog(f[band], S[band, c][0] * (f[band] / f0) ** (-5.0 / 3.0), ":",
                      color="tab:red", lw=1.5, label=f"−5/3 (fit {slope:.2f})")
        ax.set_ylabel(f"S {names[c][-1]} [m²/s²/Hz]")
        ax.set_title(f"{names[c]}: σ = {np.std(X[:, c]):.3f} m/s (target {sigma[c]:.3f})",
                     fontsize=9)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8, loc="lower left")
    axes[-1].set_xlabel("frequency [Hz]")
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig
