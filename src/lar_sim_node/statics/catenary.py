"""The elastic catenary (Irvine, *Cable Structures*, 1981): a closed-form reference for one
tether hanging between two points under its own weight, used as the initial guess of
the static solver and as the analytic check of the lumped-mass discretization.

Parametrised by the unstretched arc length ``s`` from the lower end; with horizontal
tension ``H`` and vertical tension component ``V₀`` at the lower end (``V(s) = V₀ + w s``):

.. math::

    x(s) = \\frac{H s}{EA} + \\frac{H}{w}\\left[\\sinh^{-1}\\frac{V(s)}{H} -
           \\sinh^{-1}\\frac{V_0}{H}\\right], \\qquad
    z(s) = \\frac{w s^2}{2EA} + \\frac{V_0 s}{EA} +
           \\frac{1}{w}\\left[\\sqrt{H^2+V(s)^2} - \\sqrt{H^2+V_0^2}\\right]
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import fsolve

from lar_sim_node.errors import StaticSolveError

__all__ = ["CatenarySolution", "elastic_catenary"]


@dataclass(frozen=True)
class CatenarySolution:
    """Elastic catenary between a lower end at the origin and an upper end at
    (span, rise) in its vertical plane.

    Attributes
    ----------
    H : float  Horizontal tension component [N] (constant along the cable).
    V0 : float  Vertical tension component at the lower end [N] (upward positive).
    w : float  Weight per unstretched length [N/m].
    EA : float  Axial stiffness [N].
    L : float  Unstretched length [m].
    """

    H: float
    V0: float
    w: float
    EA: float
    L: float

    def tension(self, s: np.ndarray | float) -> np.ndarray:
        """Tension magnitude [N] at arc length ``s`` [m] from the lower end."""
        V = self.V0 + self.w * np.asarray(s, dtype=float)
        return np.hypot(self.H, V)

    @property
    def top_tension(self) -> float:
        """Tension at the upper end [N]."""
        return float(self.tension(self.L))

    def profile(self, s: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
        """Horizontal and vertical coordinates [m] of the point at arc length ``s``."""
        return _profile(self.H, self.V0, self.w, self.EA, np.asarray(s, dtype=float))


def _profile(H: float, V0: float, w: float, EA: float,
             s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    V = V0 + w * s
    x = H * s / EA + (H / w) * (np.arcsinh(V / H) - np.arcsinh(V0 / H))
    z = w * s**2 / (2 * EA) + V0 * s / EA + (np.hypot(H, V) - np.hypot(H, V0)) / w
    return x, z


def elastic_catenary(span: float, rise: float, L: float, w: float,
                     EA: float) -> CatenarySolution:
    """Solve the elastic catenary for the end tensions.

    Parameters
    ----------
    span : float  Horizontal distance between the ends [m] (> 0).
    rise : float  Height of the upper end above the lower end [m].
    L : float  Unstretched length [m] (> 0).
    w : float  Weight per unstretched length [N/m] (> 0).
    EA : float  Axial stiffness [N] (> 0).

    Returns
    -------
    CatenarySolution

    Raises
    ------
    StaticSolveError
        If the equations have no converged solution.
    """
    if min(span, L, w, EA) <= 0:
        raise StaticSolveError(f"elastic catenary: span, L, w, EA must be > 0, got "
                               f"{span}, {L}, {w}, {EA}")
    chord = float(np.hypot(span, rise))
    wL = w * L

    def res(p: np.ndarray) -> np.ndarray:
        H = math.exp(min(float(p[0]), 600.0))
        x, z = _profile(H, p[1] * wL, w, EA, np.array(L))
        return np.array([(x - span) / chord, (z - rise) / chord])

    # initial guesses: taut string from the strain, then a ladder of horizontal tensions
    strain_T = EA * max(chord - L, 0.0) / L
    guesses = [max(strain_T, 1e-3 * wL) * span / chord]
    guesses += list(wL * np.logspace(-2, 4, 13))
    best = None
    for H0 in guesses:
        for v0 in (rise / chord - 0.5, -0.5, 0.0, -1.0):
            sol, _, _ier, _msg = fsolve(res, [math.log(H0), v0], full_output=True, xtol=1e-14)
            r = float(np.max(np.abs(res(sol))))
            if best is None or r < best[0]:
                best = (r, sol)
            if r < 1e-11:
                return CatenarySolution(math.exp(float(sol[0])), float(sol[1]) * wL, w, EA, L)
    raise StaticSolveError(f"elastic catenary did not converge (span {span:.1f} m, rise "
                           f"{rise:.1f} m, L {L:.1f} m): residual {best[0] if best else 'n/a'}")
