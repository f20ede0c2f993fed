"""Static trim of the aerostat on its leash: the BODY-mode initial condition (section 3.7).

Glue between :func:`lar_sim_node.model.aerostat.aerostat_trim` (the pinned aerostat's
attitude and the force it exerts on the leash) and the leash at rest
(:func:`lar_sim_node.statics.leash.solve_leash`, a chain hanging from the platform with
that force at its top). The two are iterated because the trim
depends on the wind at the aerostat's height (eq. 3.26), which depends on the leash's
shape; two or three passes reach 1 mm.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from lar_sim_node.errors import StaticSolveError
from lar_sim_node.model import aerostat as aero_model
from lar_sim_node.statics.leash import LeashShape, solve_leash

if TYPE_CHECKING:
    from collections.abc import Callable

    from lar_sim_node.model.scenario import Scenario

__all__ = ["AerostatEquilibrium", "trim_with_leash"]


@dataclass(frozen=True)
class AerostatEquilibrium:
    """The aerostat's trim on its leash (BODY mode), world frame.

    Attributes
    ----------
    params : (90,)  Packed parameters of :func:`lar_sim_node.model.aerostat.pack_params`
        (vortex-shedding frequency set for the mean wind).
    body_state : (12,)  Rigid-body state at rest (layout: :mod:`lar_sim_node.kernels.aerostat`).
    attachment : (3,) [m]  Leash attachment point (top leash node).
    position : (3,) [m]  Centre of mass.
    euler : (3,) [rad]  Roll, pitch, yaw.
    force : (3,) [N]  Force of the aerostat on the leash at the attachment point (w).
    cm_offset : (3,) [m]  Centre of mass minus attachment point.
    """

    params: np.ndarray
    body_state: np.ndarray
    attachment: np.ndarray
    position: np.ndarray
    euler: np.ndarray
    force: np.ndarray
    cm_offset: np.ndarray


def trim_with_leash(sc: Scenario, r_p: np.ndarray,
                    wind: Callable[[np.ndarray], np.ndarray], *, tol: float = 1e-4,
                    max_iter: int = 20) -> tuple[LeashShape, AerostatEquilibrium]:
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
    leash : LeashShape  Leash nodes (platform to attachment point), tensions, and the
        bottom element's tension force and lumped loads on the platform.
    aero : AerostatEquilibrium  The trim; ``aero.force`` is the w at the top of the leash.

    Raises
    ------
    StaticSolveError  The trim fails or the iteration does not settle.

    Notes
    -----
    The leash's top node is the attachment point; its lumped half-element weight and
    drag are part of the leash chain, so the force on the aerostat in the dynamic model,
    the net force at that node, equals −w at rest.
    """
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
        leash = solve_leash(np.asarray(r_p, dtype=float), tr.force, sc.leash, NL, L, rho, g,
                            wind)
        new_top = leash.nodes[-1]
        moved = float(np.max(np.abs(new_top - top)))
        top, offset = new_top, tr.cm_offset
        if moved < tol:
            break
    else:
        raise StaticSolveError(f"aerostat trim on the leash did not settle in {max_iter} "
                               f"passes (attachment still moving {moved:.3g} m)")
    body = tr.state(top)
    aero = AerostatEquilibrium(params=P, body_state=body, attachment=top.copy(),
                               position=body[1:6:2].copy(), euler=tr.euler.copy(),
                               force=tr.force.copy(), cm_offset=tr.cm_offset.copy())
    return leash, aero
