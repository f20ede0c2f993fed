"""The one builder of the compiled kernel's workspace: held inputs and scratch arrays of
:func:`lar_sim_node.kernels.tethers.rhs` / :func:`~lar_sim_node.kernels.tethers.node_forces`.

Outside the step loop (which allocates its own), every evaluation of the right-hand side —
the static solver's residual check, the linearisation, the stability analysis, the
benchmark — goes through :func:`build_workspace`, usually by way of
:meth:`lar_sim_node.plant.Plant.workspace`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from lar_sim_node.kernels import aerostat as ak
from lar_sim_node.kernels import tethers as kn
from lar_sim_node.kernels.records import Held, Scratch, Structure
from lar_sim_node.model.assembly import Mode, TetherSystem

__all__ = ["KernelWorkspace", "build_workspace", "structure_of"]

WindFn = Callable[[np.ndarray], np.ndarray]


def structure_of(system: TetherSystem, P_aero: np.ndarray | None = None) -> Structure:
    """The kernel's :class:`~lar_sim_node.kernels.records.Structure` record of ``system``.

    Parameters
    ----------
    system : TetherSystem
    P_aero : (90,) or None  Packed aerostat parameters (BODY mode); None: a placeholder.
    """
    le = system.leash_elements
    return Structure(system.EI, system.E, system.C, system.anchors,
                     np.zeros(1) if P_aero is None else P_aero,
                     np.ascontiguousarray(system.top_elements),
                     np.ascontiguousarray(system.bottom_elements),
                     int(le[-1]) if len(le) else -1, int(le[0]) if len(le) else -1)


@dataclass(frozen=True)
class KernelWorkspace:
    """Everything :func:`lar_sim_node.kernels.tethers.rhs` takes besides ``t, x, u, u̇``.

    Attributes
    ----------
    system : TetherSystem  Topology and element table (``EI``, ``E``, ``C``).
    structure : Structure  The kernel's record of ``system`` and the aerostat parameters.
    held : Held  Wind held at the element midpoints, the platform and the aerostat's cm
        [m/s]; the prescribed leash-force series [s], [N] (one row: constant).
    scratch : Scratch  Node positions [m], velocities [m/s], forces [N], masses [kg],
        element tensions [N] and the leash force [N] of the last evaluation.
    """

    system: TetherSystem
    structure: Structure
    held: Held
    scratch: Scratch

    def rhs(self, x: np.ndarray, u: np.ndarray, udot: np.ndarray | None = None,
            t: float = 0.0) -> np.ndarray:
        """ẋ of the compiled kernel at state ``x``, payouts ``u`` [m] and speeds ``u̇``
        [m/s] (default 0), time ``t`` [s] (for the force series)."""
        nt = self.system.n_tethers
        ud = np.zeros(nt) if udot is None else np.ascontiguousarray(udot, dtype=float)
        xd = np.zeros_like(x)
        kn.rhs(t, x, np.ascontiguousarray(u, dtype=float), ud, self.structure, self.held,
               self.scratch, xd)
        return xd

    def node_forces(self, x: np.ndarray, u: np.ndarray | None = None,
                    udot: np.ndarray | None = None, t: float = 0.0) -> np.ndarray:
        """Net force [N] on every node (free nodes first, then the anchors and the
        attachment point) at rest-or-moving state ``x``; tensions land in
        ``scratch.tension``."""
        nt = self.system.n_tethers
        uu = np.zeros(nt) if u is None else np.ascontiguousarray(u, dtype=float)
        ud = np.zeros(nt) if udot is None else np.ascontiguousarray(udot, dtype=float)
        h, sc = self.held, self.scratch
        kn._force_at(t, h.wt, h.wv, sc.w_force)
        kn.node_forces(t, x, uu, ud, self.structure, h, sc)
        return sc.force.copy()


def build_workspace(system: TetherSystem, x: np.ndarray, *, wind: WindFn | None,
                    P_aero: np.ndarray | None = None,
                    series: tuple[np.ndarray, np.ndarray] | None = None,
                    force: np.ndarray | None = None) -> KernelWorkspace:
    """Workspace for kernel evaluations around state ``x``.

    Parameters
    ----------
    system : TetherSystem
    x : (n_state,)  State whose geometry places the wind samples (layout:
        :mod:`lar_sim_node.kernels.tethers`).
    wind : callable or None  Wind [m/s] at points (n, 3) → (n, 3), sampled once at the
        element midpoints, the platform and the aerostat's cm of ``x`` and held; None =
        still air.
    P_aero : (90,) or None  Packed aerostat parameters (required in BODY mode).
    series : (wt, wv) or None  Prescribed leash-force series [s], [N].
    force : (3,) or None  A constant prescribed force [N] instead of ``series``
        (default: zero).
    """
    if system.mode is Mode.BODY and P_aero is None:
        raise ValueError("build_workspace: BODY mode needs the aerostat parameters P_aero")
    P = np.zeros(1) if P_aero is None else P_aero
    nt, nf, ne = system.n_tethers, system.n_free, system.EI.shape[0]
    nn = nf + nt + 1
    pos = np.zeros((nn, 3))
    pos[nf:nf + nt] = system.anchors
    if wind is None:
        wind_el, wind_p, wind_cm = np.zeros((ne, 3)), np.zeros(3), np.zeros(3)
    else:
        positions, _, body = system.unpack(x)
        allpos = pos.copy()
        allpos[:nf] = positions
        if body is not None:
            kin = np.empty(6)
            ak.attachment_kinematics(np.ascontiguousarray(body), P, kin)
            allpos[nf + nt] = kin[:3]
        mid = 0.5 * (allpos[system.EI[:, 0]] + allpos[system.EI[:, 1]])
        wind_el = np.ascontiguousarray(wind(mid))
        wind_p = np.ascontiguousarray(wind(positions[system.platform_node][None, :])[0])
        if body is not None:
            cm = np.array([body[1], body[3], body[5]])
            wind_cm = np.ascontiguousarray(wind(cm[None, :])[0])
        else:
            wind_cm = wind_p.copy()
    if series is not None:
        wt, wv = series
    else:
        w = np.zeros(3) if force is None else np.asarray(force, dtype=float)
        wt, wv = np.zeros(1), np.ascontiguousarray(w[None, :])
    scratch = Scratch(pos, np.zeros((nn, 3)), np.zeros((nn, 3)), np.zeros(nn), np.zeros(ne),
                      np.zeros(3))
    return KernelWorkspace(system, structure_of(system, P),
                           Held(wind_el, wind_p, wind_cm, wt, wv), scratch)
