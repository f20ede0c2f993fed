"""Static trim of the aerostat on its leash: the BODY-mode initial condition (section 3.7).

Glue between :func:`lar_sim_node.aerostat.aerostat_trim` (the pinned aerostat's attitude
and the force it exerts on the leash) and the static solver's leash (a chain hanging
from the platform with that force at its top). The two are iterated because the trim
depends on the wind at the aerostat's height (eq. 3.26), which depends on the leash's
shape; two or three passes reach 1 mm.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from lar_sim_node.errors import StaticSolveError
from lar_sim_node.model import aerostat as aero_model

if TYPE_CHECKING:
    from collections.abc import Callable

    from lar_sim_node.model.scenario import Scenario

__all__ = ["trim_with_leash"]


def trim_with_leash(sc: Scenario, r_p: np.ndarray,
                    wind: Callable[[np.ndarray], np.ndarray], *, tol: float = 1e-4,
                    max_iter: int = 20,
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray,
                               dict[str, np.ndarray]]:
    """Aerostat trim and leash shape above the platform at ``r_p``.

    Parameters
    ----------
    sc : Scenario  Streamlined or sphere aerostat.
    r_p : (3,)  Platform position [m].
    wind : callable  Mean wind [m/s] at points (n, 3) → (n, 3).
    tol : float  Convergence of the attachment point between passes [m].
    max_iter : int  Passes allowed.

    Returns
    -------
    w : (3,) [N]  Force of the aerostat on the leash at the attachment point.
    leash_P : (N_L+1, 3) [m]  Leash nodes, platform (0) to attachment point (N_L).
    leash_T : (N_L,) [N]  Element tensions.
    f_leash : (3,) [N]  Tension force of the bottom element on the platform.
    f_lump : (3,) [N]  Share of the bottom element's weight and drag at the platform node.
    aero : dict  ``params`` (packed P), ``body_state`` (12), ``attachment`` (3), ``position``
        (cm, 3), ``euler`` (3) [rad], ``force`` (= w), ``cm_offset`` (3).

    Raises
    ------
    StaticSolveError  The trim fails or the iteration does not settle.

    Notes
    -----
    The leash's top node is the attachment point; its lumped half-element weight and
    drag are part of the leash chain, so the force on the aerostat in the dynamic model,
    the net force at that node, equals −w at rest.
    """
    from lar_sim_node.analysis.static import _solve_leash

    P = aero_model.pack_params(sc.aerostat, sc.environment, sc.leash.drag_coefficient)
    rho, g = sc.environment.rho_air, sc.environment.g
    NL, L = sc.discretization.leash_elements, sc.leash_length
    top = np.asarray(r_p, dtype=float) + np.array([0.0, 0.0, L])
    offset = np.zeros(3)
    for _ in range(max_iter):
        cm = top + offset
        U = wind(cm[None, :])[0]
        aero_model.set_vortex_shedding(P, float(np.hypot(U[0], U[1])), leash_length=L)
        tr = aero_model.aerostat_trim(U, P)
        leash_P, leash_T, f_leash, f_lump = _solve_leash(
            np.asarray(r_p, dtype=float), tr.force, sc.leash, NL, L, rho, g, wind)
        new_top = leash_P[-1]
        moved = float(np.max(np.abs(new_top - top)))
        top, offset = new_top, tr.cm_offset
        if moved < tol:
            break
    else:
        raise StaticSolveError(f"aerostat trim on the leash did not settle in {max_iter} "
                               f"passes (attachment still moving {moved:.3g} m)")
    body = tr.state(top)
    aero = {"params": P, "body_state": body, "attachment": top.copy(),
            "position": body[1:6:2].copy(), "euler": tr.euler.copy(),
            "force": tr.force.copy(), "cm_offset": tr.cm_offset.copy()}
    return tr.force.copy(), leash_P, leash_T, f_leash, f_lump, aero
