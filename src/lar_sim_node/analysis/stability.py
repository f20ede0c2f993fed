"""RK4 stability of the plant at its equilibrium (section 3.7): the Jacobian's spectrum
against the RK4 stability region, for the step the plant actually takes.

The fastest eigenvalues are the overdamped axial modes of the tether elements,
λ ≈ −2(b l)/(l_u m) per node (−2450 s⁻¹ for the reference system), so the limit is set
by the damping, not the stiffness; it shrinks as a bottom element is reeled in.
"""

from __future__ import annotations

import numpy as np

from lar_sim_node.kernels import tethers as kn
from lar_sim_node.model import layout
from lar_sim_node.plant import H_LAMBDA, Plant

__all__ = ["jacobian", "rk4_amplification", "stability_report"]


def rk4_amplification(z: np.ndarray) -> np.ndarray:
    """|R(z)| of classical RK4, R(z) = 1 + z + z²/2 + z³/6 + z⁴/24."""
    return np.abs(1 + z + z**2 / 2 + z**3 / 6 + z**4 / 24)


def jacobian(plant: Plant, u: np.ndarray | None = None, delta: float = 1e-6) -> np.ndarray:
    """∂ẋ/∂x by central differences (eq. 3.33) at the plant's state, still air, payouts
    ``u`` [m] (default 0)."""
    A, _ = plant.jacobian(plant.state, u, delta=delta,
                          workspace=plant.workspace(still_air=True))
    return A


def _limit_step(ev: np.ndarray) -> float:
    """Largest h with max |R(h λ)| ≤ 1 (bisection) over the eigenvalues with |λ| > 1 s⁻¹
    (the slow pendulum modes sit at the origin, where finite differences leave ±1e-9
    real parts that say nothing about the step)."""
    ev = ev[np.abs(ev) > 1.0]
    lo, hi = 0.0, 10.0 / np.max(np.abs(ev))
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if np.max(rk4_amplification(mid * ev)) <= 1.0 + 1e-7:  # FD noise on neutral modes
            lo = mid
        else:
            hi = mid
    return lo


def stability_report(plant: Plant, payouts: tuple[float, ...] = (0.0,)) -> list[dict[str, float]]:
    """For each payout u [m] applied to every bottom element: the spectral radius, the
    Gershgorin bound the plant uses, the RK4 limit step, the sub-steps taken at the
    plant's output step and the largest RK4 amplification at that sub-step."""
    rows = []
    s = plant.system
    for u in payouts:
        uu = np.full(s.n_tethers, float(u))
        ev = np.linalg.eigvals(jacobian(plant, uu))
        bound = kn.stability_bound(s.EI, s.E, s.C, uu, 1e-6)
        n_sub = max(plant.n_sub_min, int(np.ceil(plant.dt * bound / H_LAMBDA)))
        h = plant.dt / n_sub
        rows.append({
            "payout_m": float(u),
            "bottom_element_m": float(s.E[s.bottom_elements[0], layout.E_LU0] + u),
            "max_abs_eig": float(np.max(np.abs(ev))),
            "min_real_eig": float(np.min(ev.real)),
            "gershgorin_bound": float(bound),
            "rk4_limit_step_ms": 1e3 * _limit_step(ev),
            "substeps": n_sub,
            "max_amplification": float(np.max(rk4_amplification(h * ev[np.abs(ev) > 1.0]))),
        })
    return rows
