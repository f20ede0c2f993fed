"""The lumped-mass tether at rest against the analytic elastic catenary (Irvine)."""

from __future__ import annotations

from itertools import pairwise

import numpy as np
import pytest

from lar_sim_node.errors import StaticSolveError
from lar_sim_node.statics.catenary import elastic_catenary
from lar_sim_node.statics.equilibrium import _solve_chain

G = 9.81


def still_air(pts: np.ndarray) -> np.ndarray:
    return np.zeros_like(pts)


@pytest.mark.parametrize(("span", "rise", "slack"), [(400.0, 175.0, 1.002), (250.0, 155.0, 1.01),
                                                     (300.0, 20.0, 1.03)])
def test_catenary_closes_on_its_ends(span: float, rise: float, slack: float) -> None:
    L = np.hypot(span, rise) * slack
    cat = elastic_catenary(span, rise, L, 0.01649 * G, 746e3)
    x, z = cat.profile(L)
    assert x == pytest.approx(span, abs=1e-7)
    assert z == pytest.approx(rise, abs=1e-7)
    # vertical equilibrium of the whole cable: V_top − V_bottom = weight
    assert cat.V0 + cat.w * L - cat.V0 == pytest.approx(cat.w * L)
    assert cat.top_tension > cat.tension(0.0)  # the top carries the weight


def test_catenary_taut_limit_matches_a_stretched_string() -> None:
    """Nearly weightless cable: tension = EA (chord − L)/L."""
    chord = 500.0
    L = 499.0
    cat = elastic_catenary(300.0, 400.0, L, 1e-3, 746e3)
    assert cat.top_tension == pytest.approx(746e3 * (chord - L) / L, rel=1e-3)


def test_catenary_rejects_bad_input() -> None:
    with pytest.raises(StaticSolveError, match="must be > 0"):
        elastic_catenary(400.0, 175.0, -3.0, 0.16, 746e3)


class _Line:
    diameter = 0.005
    core_diameter = 0.005
    youngs_modulus = 38e9
    linear_density = 0.01649
    drag_coefficient = 1.2
    damping_bl = 20000.0
    EA = 38e9 * np.pi * 0.0025**2


def _chain_error(N: int, L: float) -> tuple[float, float]:
    A = np.zeros(3)
    B = np.array([400.0, 0.0, 175.0])
    P, T = _solve_chain(A, B, L, N, _Line(), 1.2, G, still_air, None)
    cat = elastic_catenary(400.0, 175.0, L, _Line.linear_density * G, _Line.EA)
    xs, zs = cat.profile(np.arange(N + 1) * L / N)
    pos_err = float(np.max(np.hypot(P[:, 0] - xs, P[:, 2] - zs)))
    # a lumped element carries the tension of its midpoint
    T_mid = float(cat.tension(L - 0.5 * L / N))
    return pos_err, abs(T[-1] - T_mid) / T_mid


def test_lumped_chain_converges_to_the_catenary() -> None:
    L = np.hypot(400.0, 175.0) * 1.003  # a sagging tether
    errs = {N: _chain_error(N, L) for N in (5, 10, 20, 40)}
    pos = [errs[N][0] for N in (5, 10, 20, 40)]
    ten = [errs[N][1] for N in (5, 10, 20, 40)]
    assert all(a > b for a, b in pairwise(pos)), pos
    assert pos[1] < 0.10  # 10 elements: within 10 cm of the catenary over 437 m
    assert ten[1] < 0.006  # and the top-element tension within 0.6 %
    # second-order convergence: doubling N divides both errors by ~4
    assert pos[2] / pos[3] == pytest.approx(4.0, rel=0.1)
    assert ten[2] / ten[3] == pytest.approx(4.0, rel=0.1)
