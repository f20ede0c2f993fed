"""Instrument platform (section 3.4): a point mass with sphere drag, the NumPy reference.

The platform is the node where the tethers' top elements and the leash's bottom element
meet (:mod:`lar_sim_node.model.assembly` numbers it); on top of the elements' shares it
carries its own mass (17.9 kg), weight and the drag of a sphere of the plate's diameter
(0.8 m). The compiled loop (:func:`lar_sim_node.kernels.tethers.node_forces`) repeats
these lines and is tested against them.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from lar_sim_node.model.environment import Environment
    from lar_sim_node.model.scenario import PlatformParams

__all__ = ["platform_forces", "sphere_drag"]


def sphere_drag(v_rel: np.ndarray, area: float, C_D: float, rho: float) -> np.ndarray:
    r"""Drag of a sphere moving at ``v_rel`` through the air.

    .. math:: \mathbf D_p = -\tfrac12 \rho A_p C_{D_{sph}} |\mathbf v| \mathbf v

    Parameters
    ----------
    v_rel : array_like, shape (3,)
        Velocity relative to the air [m/s] (platform velocity minus wind).
    area : float
        Frontal area A_p [m²].
    C_D : float
        Sphere drag coefficient C_Dsph [-] (0.15–0.4 with the Reynolds number).
    rho : float
        Air density [kg/m³].

    Returns
    -------
    D : ndarray, shape (3,)
        Drag [N], opposite to ``v_rel``.

    Notes
    -----
    Eq. 3.22, the magnitude ½ ρ A_p V² C_Dsph along −v.
    """
    v = np.asarray(v_rel, dtype=float)
    kd = 0.5 * rho * area * C_D * np.linalg.norm(v)
    return -kd * v  # type: ignore[no-any-return]


def platform_forces(velocity: np.ndarray, wind: np.ndarray, platform: PlatformParams,
                    env: Environment) -> np.ndarray:
    """Weight and sphere drag of the platform [N] (3,), the elements' forces excluded.

    Parameters
    ----------
    velocity : array_like, shape (3,)
        Platform velocity [m/s].
    wind : array_like, shape (3,)
        Wind at the platform [m/s].
    platform : PlatformParams
        ``mass`` [kg], ``area`` [m²], ``drag_coefficient`` [-].
    env : Environment
        ``g`` [m/s²], ``rho_air`` [kg/m³].

    Notes
    -----
    Section 3.4, eq. 3.22.
    """
    v_rel = np.asarray(velocity, dtype=float) - np.asarray(wind, dtype=float)
    weight = np.array([0.0, 0.0, -platform.mass * env.g])
    return weight + sphere_drag(v_rel, platform.area, platform.drag_coefficient, env.rho_air)
