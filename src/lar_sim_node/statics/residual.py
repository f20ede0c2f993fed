"""The static residual check: the largest net force on any free node of the assembled
model at rest, from the NumPy element laws of :mod:`lar_sim_node.model`.

It is independent of the solver's per-tether chains: it starts from the assembled
:class:`~lar_sim_node.model.assembly.TetherSystem` (its element table, numbering and the
packed state), samples the wind at the element midpoints once, and sums, per element,
tension, weight and drag (:func:`lar_sim_node.model.tether.chain_forces`, eqs. 3.1–3.5),
the platform's weight and sphere drag (:func:`lar_sim_node.model.platform.platform_forces`,
eq. 3.22) and the prescribed force (TOP/PLATFORM modes). In BODY mode the leash's top
end is the aerostat's attachment point, placed from the body state (eq. 3.8 rotation).

This is the same sum the compiled :func:`lar_sim_node.kernels.tethers.node_forces`
makes (the two are held together by ``tests/lar_sim_node/kernels/test_kernels_vs_model.py``
and ``tests/lar_sim_node/statics/test_residual.py``), written in NumPy so that the static
solver, and ``lar static``, need no numba.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from lar_sim_node.model import layout
from lar_sim_node.model.aerostat import rotation_matrix
from lar_sim_node.model.assembly import Mode, TetherSystem
from lar_sim_node.model.platform import platform_forces
from lar_sim_node.model.scenario import LineParams, Scenario
from lar_sim_node.model.tether import chain_forces

__all__ = ["node_forces_at_rest", "static_residual"]

WindFn = Callable[[np.ndarray], np.ndarray]


def _all_positions(system: TetherSystem, state: np.ndarray,
                   P_aero: np.ndarray | None) -> np.ndarray:
    """Positions [m] of every node: free nodes, anchors, then the attachment point."""
    nf, nt = system.n_free, system.n_tethers
    pos = np.zeros((nf + nt + 1, 3))
    positions, _, body = system.unpack(state)
    pos[:nf] = positions
    pos[nf:nf + nt] = system.anchors
    if body is not None:
        if P_aero is None:
            raise ValueError("static residual: BODY mode needs the aerostat parameters")
        R = rotation_matrix(body[7], body[9], body[11])
        r_a = P_aero[layout.P_RA:layout.P_RA + 3]
        pos[nf + nt] = np.array([body[1], body[3], body[5]]) + R @ r_a
    return pos


def node_forces_at_rest(sc: Scenario, system: TetherSystem, state: np.ndarray,
                        w: np.ndarray, wind: WindFn,
                        P_aero: np.ndarray | None = None) -> np.ndarray:
    """Net force [N] on every node (free nodes first, then anchors and the attachment
    point) of ``system`` at rest at ``state``, in the mean ``wind`` [m/s].

    Parameters
    ----------
    sc : Scenario  Line, platform and environment parameters.
    system : TetherSystem  Assembled model (element lengths set).
    state : (n_state,)  Packed state; its velocities are ignored (at rest).
    w : (3,) [N]  Prescribed force at the top leash node (TOP) or the platform
        (PLATFORM); ignored in BODY mode.
    wind : callable  Mean wind [m/s] at points (n, 3) → (n, 3).
    P_aero : (90,) or None  Packed aerostat parameters (BODY mode).
    """
    pos = _all_positions(system, state, P_aero)
    env = sc.environment
    wind_el = wind(0.5 * (pos[system.EI[:, 0]] + pos[system.EI[:, 1]]))
    F = np.zeros_like(pos)
    lines: list[tuple[LineParams, np.ndarray]] = [
        (sc.tether, np.arange(i * system.n_el, (i + 1) * system.n_el))
        for i in range(system.n_tethers)]
    if len(system.leash_elements):
        lines.append((sc.leash, system.leash_elements))
    for line, els in lines:
        nodes = np.concatenate([[system.EI[els[0], 0]], system.EI[els, 1]])
        Fi, _ = chain_forces(pos[nodes], system.E[els, layout.E_LU0], line, env.rho_air,
                             env.g, wind_el[els])
        np.add.at(F, nodes, Fi)
    p = system.platform_node
    F[p] += platform_forces(np.zeros(3), wind(pos[p][None, :])[0], sc.platform, env)
    if system.mode is Mode.TOP:
        F[int(system.C[layout.C_TOP])] += w
    elif system.mode is Mode.PLATFORM:
        F[p] += w
    return F


def static_residual(sc: Scenario, system: TetherSystem, state: np.ndarray, w: np.ndarray,
                    wind: WindFn, P_aero: np.ndarray | None = None) -> float:
    """Largest net force component [N] on any free node at rest
    (:func:`node_forces_at_rest`): the ``max_residual_N`` of a static solution."""
    F = node_forces_at_rest(sc, system, state, w, wind, P_aero)
    return float(np.max(np.abs(F[: system.n_free])))
