"""Assembly of the tethered structure: the one place that numbers nodes and elements and
packs/unpacks the state vector (eq. 6.2 order), like MoorPy's ``System`` get/set.

Numbering (checked on entry; see also :mod:`lar_sim_node.kernels.tethers`; the columns of
the element table and the constants vector are in :mod:`lar_sim_node.model.layout`):

* free node of tether ``i`` (0-based), level ``j`` = 1…N−1 from the winch up:
  ``i·(N−1) + j − 1``; the platform is node ``n·(N−1)``;
* leash node ``k`` = 1…N_L−1 above the platform: ``platform + k``; in
  prescribed-force-at-top mode the top leash node ``platform + N_L`` is free too;
* anchors (winch ``i``): ``n_free + i``; the aerostat attachment point (body mode):
  ``n_free + n``;
* element ``j`` (from the winch, 0-based) of tether ``i``: ``i·N + j``; leash element
  ``k`` (from the platform): ``n·N + k``.

With 3 tethers × 10 elements the platform velocity/position rows of the state are
163…168 (1-based), as in eq. 6.2.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

import numpy as np

from lar_sim_node.model import layout

__all__ = ["Mode", "TetherSystem"]


class Mode(Enum):
    """How the top of the system is modelled."""

    TOP = "top"  # leash modelled, prescribed force at its free top node (section 4.2.1)
    PLATFORM = "platform"  # no leash, prescribed force at the platform (section 6.2)
    BODY = "body"  # leash modelled, rigid-body aerostat at its top (section 3.7)


@dataclass
class TetherSystem:
    """Topology and element table of one tethered structure (no state).

    Attributes
    ----------
    n_tethers, n_el, n_leash_el : int
        Tethers, elements per tether (N) and leash elements (N_L; 0 in PLATFORM mode).
    mode : Mode
    EI : ndarray (ne, 3) int64  Element end nodes (a lower, b upper) and winch index (−1).
    E : ndarray (ne, 6)  l_u0 [m], EA [N], b·l [N·s], d [m], C_d [-], μ [kg/m].
    C : ndarray (11,)  Constants (``layout.C_*``): g, ρ, counts, node ids, platform.
    anchors : ndarray (n, 3)  Winch positions [m].
    """

    n_tethers: int
    n_el: int
    n_leash_el: int
    mode: Mode
    EI: np.ndarray
    E: np.ndarray
    C: np.ndarray
    anchors: np.ndarray

    # ---- numbering ------------------------------------------------------------------
    @property
    def n_free(self) -> int:
        """Number of free (state) nodes."""
        return int(self.C[layout.C_NFREE])

    @property
    def platform_node(self) -> int:
        return self.n_tethers * (self.n_el - 1)

    @property
    def n_state(self) -> int:
        """Length of the state vector (6 per free node, +12 with an aerostat)."""
        return 6 * self.n_free + (12 if self.mode is Mode.BODY else 0)

    def tether_node(self, i: int, j: int) -> int:
        """Node index of level ``j`` (0 = anchor … N = platform) of tether ``i``."""
        if j == 0:
            return self.n_free + i
        if j == self.n_el:
            return self.platform_node
        return i * (self.n_el - 1) + j - 1

    def leash_node(self, k: int) -> int:
        """Node index of leash level ``k`` (0 = platform … N_L = top/attachment)."""
        if k == self.n_leash_el and self.mode is Mode.BODY:
            return self.n_free + self.n_tethers
        return self.platform_node + k

    @property
    def top_elements(self) -> np.ndarray:
        """Element index of the top (platform-end) element of each tether."""
        return np.arange(self.n_tethers, dtype=np.int64) * self.n_el + self.n_el - 1

    @property
    def bottom_elements(self) -> np.ndarray:
        """Element index of the bottom (winch-end) element of each tether."""
        return np.arange(self.n_tethers, dtype=np.int64) * self.n_el

    @property
    def leash_elements(self) -> np.ndarray:
        base = self.n_tethers * self.n_el
        return np.arange(base, base + self.n_leash_el, dtype=np.int64)

    # ---- construction ---------------------------------------------------------------
    @classmethod
    def build(cls, *, n_tethers: int, n_el: int, n_leash_el: int, mode: Mode,
              anchors: np.ndarray, tether_lengths: np.ndarray, tether: object,
              leash: object, leash_length: float, platform: object, g: float,
              rho: float) -> TetherSystem:
        """Build the element table for given tether unstretched lengths [m].

        ``tether``/``leash`` are :class:`~lar_sim_node.model.scenario.LineParams`,
        ``platform`` a :class:`~lar_sim_node.model.scenario.PlatformParams`.
        """
        if mode is Mode.PLATFORM:
            n_leash_el = 0
        n_free = n_tethers * (n_el - 1) + 1 + max(n_leash_el - 1, 0)
        if mode is Mode.TOP:
            n_free += 1
        ne = n_tethers * n_el + n_leash_el
        EI = np.full((ne, 3), -1, dtype=np.int64)
        E = np.zeros((ne, layout.N_ECOLS))
        C = np.zeros(layout.N_CONSTS)
        C[layout.C_NFREE] = n_free
        self = cls(n_tethers, n_el, n_leash_el, mode, EI, E, C,
                   np.ascontiguousarray(anchors, dtype=float))
        for i in range(n_tethers):
            for j in range(n_el):
                e = i * n_el + j
                EI[e, 0] = self.tether_node(i, j)
                EI[e, 1] = self.tether_node(i, j + 1)
                EI[e, 2] = i if j == 0 else -1
                E[e] = _line_row(tether, tether_lengths[i] / n_el)
        for k in range(n_leash_el):
            e = n_tethers * n_el + k
            EI[e, 0] = self.leash_node(k)
            EI[e, 1] = self.leash_node(k + 1)
            E[e] = _line_row(leash, leash_length / n_leash_el)
        C[layout.C_G] = g
        C[layout.C_RHO] = rho
        C[layout.C_PLAT] = self.platform_node
        C[layout.C_TOP] = self.leash_node(n_leash_el) if mode is Mode.TOP else -1
        C[layout.C_MPLAT] = platform.mass
        C[layout.C_PDRAG] = platform.area * platform.drag_coefficient
        C[layout.C_FNODE] = {Mode.TOP: C[layout.C_TOP], Mode.PLATFORM: self.platform_node,
                         Mode.BODY: -1}[mode]
        C[layout.C_HASBODY] = 1.0 if mode is Mode.BODY else 0.0
        C[layout.C_ATTACH] = n_free + n_tethers if mode is Mode.BODY else -1
        C[layout.C_NANCH] = n_tethers
        return self

    # ---- state packing --------------------------------------------------------------
    def pack(self, positions: np.ndarray, velocities: np.ndarray | None = None,
             body: np.ndarray | None = None) -> np.ndarray:
        """State vector from free-node positions/velocities (n_free, 3) [m, m/s] and the
        12 aerostat states (BODY mode)."""
        positions = np.asarray(positions, dtype=float)
        if positions.shape != (self.n_free, 3):
            raise ValueError(f"positions: expected shape ({self.n_free}, 3), "
                             f"got {positions.shape}")
        vel = np.zeros_like(positions) if velocities is None else np.asarray(velocities)
        x = np.zeros(self.n_state)
        nodes = x[: 6 * self.n_free].reshape(self.n_free, 3, 2)
        nodes[:, :, 0] = vel
        nodes[:, :, 1] = positions
        if self.mode is Mode.BODY:
            if body is None or np.shape(body) != (12,):
                raise ValueError("body: the 12 aerostat states are required in BODY mode")
            x[6 * self.n_free:] = body
        return x

    def unpack(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        """(positions, velocities, body) views of a state vector."""
        if len(x) != self.n_state:
            raise ValueError(f"state: expected length {self.n_state}, got {len(x)}")
        nodes = np.asarray(x)[: 6 * self.n_free].reshape(self.n_free, 3, 2)
        body = np.asarray(x)[6 * self.n_free:] if self.mode is Mode.BODY else None
        return nodes[:, :, 1], nodes[:, :, 0], body


def _line_row(line: object, lu: float) -> np.ndarray:
    """Element-table row for a cable of type ``line`` and unstretched length ``lu`` [m]."""
    row = np.zeros(layout.N_ECOLS)
    row[layout.E_LU0] = lu
    row[layout.E_EA] = line.EA  # type: ignore[attr-defined]
    row[layout.E_BL] = line.damping_bl  # type: ignore[attr-defined]
    row[layout.E_D] = line.diameter  # type: ignore[attr-defined]
    row[layout.E_CD] = line.drag_coefficient  # type: ignore[attr-defined]
    row[layout.E_MU] = line.linear_density  # type: ignore[attr-defined]
    return row
