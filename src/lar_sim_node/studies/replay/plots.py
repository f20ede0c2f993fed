"""Figures of a replay, in the thesis' style: time histories, PSDs, tensions.

Each function takes a :class:`~lar_sim_node.studies.replay.run.ReplayResult` and returns
a :class:`matplotlib.figure.Figure` built without ``pyplot`` (so no backend is chosen
and no global figure state is left behind); the caller saves it.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from lar_sim_node.studies.replay.run import ReplayResult

__all__ = ["positions_figure", "psd_figure", "tensions_figure", "welch_psd"]


def welch_psd(y: np.ndarray, fs: float) -> tuple[np.ndarray, np.ndarray]:
    """Welch PSD of ``y`` minus its mean: frequencies [Hz] and density [unit²/Hz].

    Segments of a power of two, about a quarter of the record (at least 64 samples).
    """
    from scipy.signal import welch

    n = int(min(len(y), max(64, 2 ** int(math.log2(max(len(y) // 4, 64))))))
    return welch(y - np.mean(y), fs=fs, nperseg=n)


def positions_figure(res: ReplayResult) -> Figure:
    """Platform x, y, z minus their means, measured and simulated (Figures 4.5/5.6–5.9 a)."""
    from matplotlib.figure import Figure

    t = res.t
    lab_sim = f"simulated ({res.controller})"
    fig = Figure(figsize=(9, 7))
    axes = fig.subplots(3, 1, sharex=True)
    for j, ax in enumerate(axes):
        m, s = res.measured_position[:, j], res.simulated_position[:, j]
        ax.plot(t, m - m.mean(), lw=0.7, label=f"measured (mean {m.mean():.3f} m)")
        ax.plot(t, s - s.mean(), lw=0.7, label=f"{lab_sim} (mean {s.mean():.3f} m)")
        ax.set_ylabel(f"{'xyz'[j]} − mean [m]")
        ax.legend(loc="upper right", fontsize=7)
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("t [s]")
    fig.suptitle(f"Platform position: {res.source} ({res.scenario})", fontsize=9)
    fig.tight_layout()
    return fig


def psd_figure(res: ReplayResult) -> Figure:
    """Welch PSD of the platform x, y, z, measured and simulated (Figures 5.6–5.9 b)."""
    from matplotlib.figure import Figure

    lab_sim = f"simulated ({res.controller})"
    fs = 1.0 / float(np.median(np.diff(res.t)))
    fig = Figure(figsize=(11, 3.6))
    axes = fig.subplots(1, 3)
    for j, ax in enumerate(axes):
        for y, lab in ((res.measured_position[:, j], "measured"),
                       (res.simulated_position[:, j], lab_sim)):
            f, p = welch_psd(y, fs)
            ax.loglog(f[1:], p[1:], lw=0.8, label=lab)
        ax.set_xlabel("f [Hz]")
        ax.set_title(f"{'xyz'[j]}", fontsize=9)
        ax.grid(alpha=0.3, which="both")
    axes[0].set_ylabel("PSD [m²/Hz]")
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    return fig


def tensions_figure(res: ReplayResult) -> Figure:
    """Tether tensions at the platform, measured and simulated, one panel per tether."""
    from matplotlib.figure import Figure

    lab_sim = f"simulated ({res.controller})"
    n = res.measured_tension.shape[1]
    fig = Figure(figsize=(9, 2.2 * n))
    axes = fig.subplots(n, 1, sharex=True, squeeze=False)
    for i in range(n):
        ax = axes[i, 0]
        ax.plot(res.t, res.measured_tension[:, i], lw=0.7, label="measured")
        ax.plot(res.t, res.simulated_tension[:, i], lw=0.7, label=lab_sim)
        ax.set_ylabel(f"T{i + 1} [N]")
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=7)
    axes[-1, 0].set_xlabel("t [s]")
    fig.tight_layout()
    return fig
