"""The leash at rest (section 3.7): the chain hanging from the platform with a force at its
top, shared by the static solver (TOP mode, :mod:`lar_sim_node.statics.equilibrium`) and the
aerostat trim (BODY mode, :mod:`lar_sim_node.statics.aerostat`).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

import numpy as np

from lar_sim_node.model.scenario import LineParams
from lar_sim_node.model.tether import chain_forces, element_tension

__all__ = ["LeashShape", "solve_leash"]


class LeashShape(NamedTuple):
    """A leash at rest (world frame, SI).

    Attributes
    ----------
    nodes : (N_L+1, 3) [m]  Platform (0) to top.
    tensions : (N_L,) [N]  Element tensions, platform end first.
    force_platform : (3,) [N]  Tension force of the bottom element on the platform.
    lump_platform : (3,) [N]  Share of the bottom element's weight and drag lumped at the
        platform node.
    """

    nodes: np.ndarray
    tensions: np.ndarray
    force_platform: np.ndarray
    lump_platform: np.ndarray


def solve_leash(r_p: np.ndarray, w_top: np.ndarray, leash: LineParams, n_el: int,
                length: float, rho: float, g: float,
                wind: Callable[[np.ndarray], np.ndarray]) -> LeashShape:
    """Leash hanging from the platform with the force ``w_top`` [N] at its top node.

    Parameters
    ----------
    r_p : (3,) [m]  Platform position.
    w_top : (3,) [N]  Force applied at the top node.
    leash : LineParams
    n_el : int  Elements N_L.
    length : float  Unstretched length [m].
    rho, g : float  Air density [kg/m³], gravity [m/s²].
    wind : callable  Mean wind [m/s] at points (n, 3) → (n, 3).

    Notes
    -----
    The shape follows by marching the tension vector down from the top (node balance
    of weight and drag, eqs. 3.1–3.3) and the positions up from the platform, iterated
    because the drag depends on the element directions (to 1e-11 m).
    """
    lu = np.full(n_el, length / n_el)
    u = w_top / np.linalg.norm(w_top)
    P = r_p + np.outer(np.arange(n_el + 1) * length / n_el, u)
    Tvec = np.zeros((n_el, 3))
    for _ in range(200):
        F, _ = chain_forces(P, lu, leash, rho, g, wind(0.5 * (P[1:] + P[:-1])))
        # external loads (weight, drag) per node: F with the tension part removed
        ext = F.copy()
        ext_T = np.zeros_like(P)
        d = P[1:] - P[:-1]
        l = np.linalg.norm(d, axis=1)
        q = d / l[:, None]
        T = element_tension(l, lu, leash.EA)
        ext_T[:-1] += T[:, None] * q
        ext_T[1:] -= T[:, None] * q
        ext -= ext_T
        # march the tension vector down from the top: T_k q_k = T_{k+1} q_{k+1} + ext_{k+1}
        Tvec[-1] = w_top + ext[-1]
        for k in range(n_el - 2, -1, -1):
            Tvec[k] = Tvec[k + 1] + ext[k + 1]
        Tm = np.linalg.norm(Tvec, axis=1)
        newP = np.empty_like(P)
        newP[0] = r_p
        for k in range(n_el):
            newP[k + 1] = newP[k] + Tvec[k] / Tm[k] * lu[k] * (1.0 + Tm[k] / leash.EA)
        delta = np.max(np.abs(newP - P))
        P = newP
        if delta < 1e-11:
            break
    return LeashShape(P, np.linalg.norm(Tvec, axis=1), Tvec[0].copy(), ext[0].copy())
