"""Report figures: built without pyplot, the slope fit they annotate."""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

from lar_sim_node.studies.figures import bode_figure, gust_psd_figure, inertial_slope


def test_inertial_slope_of_an_exact_power_law() -> None:
    f = np.linspace(0.0, 5.0, 201)
    S = np.r_[1.0, 0.3 * f[1:] ** (-5.0 / 3.0)]
    band = (f > 0.5) & (f < 4.0)
    assert inertial_slope(f, S, band) == pytest.approx(-5.0 / 3.0, rel=1e-10)
    assert math.isnan(inertial_slope(f, S, np.zeros_like(band)))


def test_figures_have_the_thesis_panels_and_leave_no_pyplot_state(tmp_path) -> None:
    f = np.logspace(-2, 0.5, 50)
    fig = bode_figure(f, np.ones((3, 50)), np.zeros((3, 50)), "winch 1")
    assert len(fig.axes) == 6 and fig.axes[0].get_title() == "platform x"
    fig.savefig(tmp_path / "bode.png", dpi=50)
    assert (tmp_path / "bode.png").stat().st_size > 1000
    fw = np.linspace(0.0, 5.0, 100)
    S = np.r_[np.ones((1, 3)), np.tile(fw[1:, None] ** (-5 / 3), (1, 3))]
    g = gust_psd_figure(fw, S, np.zeros((10, 3)), S[1:].T, np.ones(3), fw > 1.0, "psd")
    assert [len(ax.lines) for ax in g.axes] == [3, 3, 3]  # simulated, target, −5/3
    assert _pyplot_free()


def _pyplot_free() -> bool:
    """In a fresh interpreter, drawing a figure does not import matplotlib.pyplot."""
    code = ("import sys, numpy as np; from lar_sim_node.studies.figures import bode_figure; "
            "bode_figure(np.ones(3), np.ones((3, 3)), np.ones((3, 3)), 't'); "
            "sys.exit('matplotlib.pyplot' in sys.modules)")
    return subprocess.run([sys.executable, "-c", code], check=False).returncode == 0
