"""Lumped-mass visco-elastic tether (section 3.2, Fig. 3.2): the NumPy reference.

One element, one module, after MoorDyn's ``Line``: the readable statement of the element
law that the compiled loop (:func:`lar_sim_node.kernels.tethers.node_forces`) repeats for
speed and is tested against, and that the static solver uses as it is.

Node layout
-----------
A line of ``N`` elements has ``N + 1`` nodes. Node 0 is the lower end (a tether's winch,
the leash's platform), node ``N`` the upper end (the platform, the leash's top). Element
``j`` joins node ``j`` (its lower end ``a``) to node ``j + 1`` (its upper end ``b``); for a
tether, element 0 is the bottom element whose unstretched length follows the winch
payout. Only the internal nodes 1…N−1 are state, six entries each in the order of
eq. 6.2, ``(ẋ, x, ẏ, y, ż, z)`` [m/s, m] — ``6 (N − 1)`` entries, checked on entry by
:meth:`Tether.set_state`. The two ends are kinematic, set by
:meth:`Tether.set_end_kinematics`. The numbering of the assembled structure (every
tether, the platform and the leash in one state vector) is
:mod:`lar_sim_node.model.assembly`'s.

Element law
-----------
Strain ``ε = (l − l_u)/l_u`` (eq. 3.5) and tension ``T = EA ε + (b l) ε̇`` (eq. 3.4,
stiffness ``EA/l_u`` of eq. 3.6), tension only: a slack element (``ε ≤ 0``) carries
nothing and a taut one never pushes (``T ≥ 0``). The bottom element's unstretched length
is ``l_u0 + u`` (eq. 3.25), so its strain rate is ``ε̇ = (l̇ − (1 + ε) u̇)/l_u``. Drag
(eq. 3.1) with the loading functions ``f_p, f_q`` (eq. 3.2) acts on the element's
velocity relative to the air, the mean of its end-node velocities less the wind at its
midpoint; weight ``μ l_u g`` (eq. 3.3, ``μ = ρ_t π d²/4``). Half of each element's drag,
weight and mass goes to each end node.

Stable step
-----------
The fastest modes are the overdamped axial modes of the elements. Gershgorin's bound per
internal node (the one :func:`lar_sim_node.kernels.tethers.stability_bound` uses): the
1-DOF oscillator with ``c = 2 Σ (b l)/l_u`` and ``k = 2 Σ EA/l_u`` over its two elements
and its lumped mass ``m``, ``|λ| ≤ (c + √(c² − 4 m k))/(2m)`` ≈ ``4 (b l)/(μ l_u²)``:
2516 s⁻¹ for the 43.6 m Plasma elements of the reference system. Classical RK4 is stable
for ``h |λ| ≤ 2.785`` on the negative real axis, so ``h ≤ 1.1 ms`` there, shrinking as
``l_u²`` when the bottom element is reeled in (:meth:`Tether.stable_step`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from lar_sim_node.errors import NumericalInstabilityError

if TYPE_CHECKING:
    from lar_sim_node.model.environment import Environment
    from lar_sim_node.model.scenario import LineParams

__all__ = [
    "RK4_REAL_AXIS_LIMIT",
    "Tether",
    "chain_forces",
    "element_drag",
    "element_tension",
    "element_weight",
    "loading_functions",
]

#: classical RK4 is stable for h|λ| up to this value on the negative real axis [-]
RK4_REAL_AXIS_LIMIT = 2.785


def loading_functions(eta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    r"""Loading functions ``f_p``, ``f_q`` of the cable drag.

    .. math::
        f_p = 0.5 - 0.1\cos\eta + 0.1\sin\eta - 0.4\cos 2\eta - 0.011\sin 2\eta \\
        f_q = 0.01(2.008 - 0.3858\eta + 1.9159\eta^2 - 4.1615\eta^3 + 3.5064\eta^4
              - 1.1873\eta^5)

    Parameters
    ----------
    eta : array_like
        Angle between the element and its velocity relative to the air [rad],
        ``0 ≤ η ≤ π/2``.

    Returns
    -------
    f_p, f_q : ndarray
        Normal and tangential loading [-].

    Notes
    -----
    Eq. 3.2 (Driscoll and Nahon).
    """
    fp = (0.5 - 0.1 * np.cos(eta) + 0.1 * np.sin(eta) - 0.4 * np.cos(2 * eta)
          - 0.011 * np.sin(2 * eta))
    fq = 0.01 * (2.008 - 0.3858 * eta + 1.9159 * eta**2 - 4.1615 * eta**3
                 + 3.5064 * eta**4 - 1.1873 * eta**5)
    return fp, fq


def element_tension(l: np.ndarray, lu: np.ndarray, EA: float, b_l: float = 0.0,
                    l_dot: np.ndarray | None = None,
                    lu_dot: np.ndarray | float = 0.0) -> np.ndarray:
    r"""Tension of visco-elastic elements, tension only.

    .. math:: T = \max(EA\,\varepsilon + (b l)\,\dot\varepsilon,\ 0)\ \text{if}\
              \varepsilon > 0,\ \text{else}\ 0

    Parameters
    ----------
    l : array_like, shape (n,)
        Stretched lengths [m].
    lu : array_like, shape (n,)
        Unstretched lengths [m] (``l_u0 + u`` for a bottom element).
    EA : float
        Axial stiffness [N].
    b_l : float
        Damping ``b·l`` [N·s].
    l_dot : array_like, shape (n,), optional
        Stretching rates [m/s]; None = at rest (no damping term).
    lu_dot : array_like or float
        Rate of change of the unstretched lengths [m/s] (the payout speed ``u̇`` of a
        bottom element, 0 elsewhere).

    Returns
    -------
    T : ndarray, shape (n,)
        Tension [N].

    Notes
    -----
    Eqs. 3.4–3.5; with a paying-out winch (eq. 3.25) ``ε̇ = (l̇ − (1 + ε) u̇)/l_u``.
    """
    l = np.asarray(l, dtype=float)
    lu = np.asarray(lu, dtype=float)
    if l_dot is None:
        return np.maximum(EA * (l - lu) / lu, 0.0)
    eps = (l - lu) / lu
    eps_dot = (np.asarray(l_dot, dtype=float) - (1.0 + eps) * lu_dot) / lu
    return np.where(eps > 0.0, np.maximum(EA * eps + b_l * eps_dot, 0.0), 0.0)


def element_drag(q: np.ndarray, v_rel: np.ndarray, lu: np.ndarray, line: LineParams,
                 rho: float) -> np.ndarray:
    r"""Aerodynamic drag of whole elements (both normal components and the tangential).

    .. math::
        \mathbf{D} = -\tfrac12 \rho C_d d_t l_u |\mathbf v|^2
        \left(f_p \frac{\mathbf v_n}{|\mathbf v_n|} + f_q\,\mathrm{sign}(v_q)\,\mathbf q\right)

    Parameters
    ----------
    q : array_like, shape (n, 3)
        Unit tangents, lower to upper node [-].
    v_rel : array_like, shape (n, 3)
        Element velocity relative to the air [m/s].
    lu : array_like, shape (n,)
        Unstretched lengths [m].
    line : LineParams
        Cable (``diameter`` d_t [m], ``drag_coefficient`` C_d [-]).
    rho : float
        Air density [kg/m³].

    Returns
    -------
    D : ndarray, shape (n, 3)
        Drag [N] (world frame).

    Notes
    -----
    Eq. 3.1 with the loading functions of eq. 3.2 at ``η = arccos(|v_q|/|v|)``.
    """
    v = np.asarray(v_rel, dtype=float)
    v2 = np.einsum("ij,ij->i", v, v)
    vmag = np.sqrt(v2)
    vq = np.einsum("ij,ij->i", v, q)
    vn_vec = v - vq[:, None] * q
    vn = np.linalg.norm(vn_vec, axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        eta = np.arccos(np.clip(np.where(vmag > 1e-12, np.abs(vq) / vmag, 0.0), 0, 1))
        fp, fq = loading_functions(eta)
        K = 0.5 * rho * line.drag_coefficient * line.diameter * lu * v2
        Dn = np.where((vn > 1e-12)[:, None], -(K * fp / np.where(vn > 1e-12, vn, 1))[:, None]
                      * vn_vec, 0.0)
    Dq = (-K * fq * np.sign(vq))[:, None] * q
    return Dn + Dq  # type: ignore[no-any-return]


def element_weight(lu: np.ndarray, line: LineParams, g: float) -> np.ndarray:
    """Weight of elements, ``W = μ l_u g`` [N] (eq. 3.3; ``μ = ρ_t π d²/4`` is the
    line's ``linear_density`` [kg/m], ``lu`` [m], ``g`` [m/s²])."""
    return line.linear_density * np.asarray(lu, dtype=float) * g  # type: ignore[no-any-return]


def chain_forces(P: np.ndarray, lu: np.ndarray, line: LineParams, rho: float, g: float,
                 wind_mid: np.ndarray, V: np.ndarray | None = None,
                 lu_dot: np.ndarray | float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Nodal forces and element tensions of a chain of elements.

    Parameters
    ----------
    P : array_like, shape (N+1, 3)
        Node positions [m], node 0 the lower end.
    lu : array_like, shape (N,)
        Unstretched element lengths [m].
    line : LineParams
        Cable properties (EA [N], b·l [N·s], μ [kg/m], d [m], C_d [-]).
    rho, g : float
        Air density [kg/m³], gravity [m/s²].
    wind_mid : array_like, shape (N, 3)
        Wind at the element midpoints [m/s].
    V : array_like, shape (N+1, 3), optional
        Node velocities [m/s]; None = at rest (no damping, drag from the wind alone).
    lu_dot : array_like, shape (N,), or float
        Rates of the unstretched lengths [m/s] (the bottom element's payout speed).

    Returns
    -------
    F : ndarray, shape (N+1, 3)
        Net force of the elements on each node [N]: tension, half of each adjoining
        element's weight and drag.
    T : ndarray, shape (N,)
        Element tensions [N].

    Notes
    -----
    Eqs. 3.1–3.5 and 3.25 (see the module docstring).
    """
    d = P[1:] - P[:-1]
    l = np.linalg.norm(d, axis=1)
    q = d / l[:, None]
    if V is None:
        T = element_tension(l, lu, line.EA)
        v = -wind_mid  # element velocity relative to the air
    else:
        l_dot = np.einsum("ij,ij->i", V[1:] - V[:-1], q)
        T = element_tension(l, lu, line.EA, line.damping_bl, l_dot, lu_dot)
        v = 0.5 * (V[1:] + V[:-1]) - wind_mid
    me = line.linear_density * lu
    half = 0.5 * element_drag(q, v, lu, line, rho)
    half[:, 2] -= 0.5 * me * g
    F = np.zeros_like(P)
    F[:-1] += T[:, None] * q + half
    F[1:] += -T[:, None] * q + half
    return F, T


@dataclass
class Tether:
    """One line of ``N`` lumped-mass elements between two kinematic ends.

    Attributes
    ----------
    line : LineParams
        Cable properties: EA [N], b·l [N·s], μ [kg/m], d [m], C_d [-].
    lu : ndarray, shape (N,)
        Unstretched element lengths [m], the bottom one ``l_u0 + u`` (eq. 3.25).
    lu_dot : ndarray, shape (N,)
        Their rates [m/s] (the payout speed ``u̇`` on the bottom element, 0 elsewhere).
    env : Environment
        g [m/s²] and ρ_air [kg/m³].
    P, V : ndarray, shape (N+1, 3)
        Node positions [m] and velocities [m/s]; ends from
        :meth:`set_end_kinematics`, internal nodes from :meth:`set_state`.
    """

    line: LineParams
    lu: np.ndarray
    env: Environment
    lu_dot: np.ndarray = field(default_factory=lambda: np.zeros(0))
    P: np.ndarray = field(init=False)
    V: np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        self.lu = np.asarray(self.lu, dtype=float)
        if self.lu.ndim != 1 or len(self.lu) < 1 or np.any(self.lu <= 0.0):
            raise ValueError(f"tether: element lengths must be > 0 m, got {self.lu}")
        if len(self.lu_dot) == 0:
            self.lu_dot = np.zeros_like(self.lu)
        self.P = np.zeros((self.n_el + 1, 3))
        self.V = np.zeros((self.n_el + 1, 3))

    @property
    def n_el(self) -> int:
        """Number of elements N."""
        return len(self.lu)

    @property
    def node_mass(self) -> np.ndarray:
        """Lumped node masses [kg] (N+1,): half of each adjoining element's μ l_u."""
        me = self.line.linear_density * self.lu
        m = np.zeros(self.n_el + 1)
        m[:-1] += 0.5 * me
        m[1:] += 0.5 * me
        return m

    def set_end_kinematics(self, r0: np.ndarray, v0: np.ndarray, rN: np.ndarray,
                           vN: np.ndarray) -> None:
        """Positions [m] and velocities [m/s] of node 0 (winch) and node N (top)."""
        self.P[0], self.V[0], self.P[-1], self.V[-1] = r0, v0, rN, vN

    def set_state(self, x: np.ndarray) -> None:
        """Internal nodes from ``x`` = ``6 (N − 1)`` entries ``(ẋ, x, ẏ, y, ż, z)`` per node."""
        x = np.asarray(x, dtype=float)
        if x.shape != (6 * (self.n_el - 1),):
            raise ValueError(f"tether state: expected {6 * (self.n_el - 1)} entries for "
                             f"{self.n_el} elements, got shape {x.shape}")
        nodes = x.reshape(self.n_el - 1, 3, 2)
        self.V[1:-1] = nodes[:, :, 0]
        self.P[1:-1] = nodes[:, :, 1]

    def forces(self, wind_mid: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Nodal forces [N] (N+1, 3) and element tensions [N] (N,) in the wind at the
        element midpoints [m/s] (N, 3); see :func:`chain_forces`."""
        return chain_forces(self.P, self.lu, self.line, self.env.rho_air, self.env.g,
                            np.asarray(wind_mid, dtype=float), self.V, self.lu_dot)

    def rhs(self, wind_mid: np.ndarray) -> np.ndarray:
        """Time derivative of the internal-node state (layout of :meth:`set_state`).

        Raises
        ------
        NumericalInstabilityError
            If a node's position, velocity or acceleration is not finite (the message
            lists those nodes).
        """
        F, _ = self.forces(wind_mid)
        acc = F / self.node_mass[:, None]
        bad = ~np.all(np.isfinite(self.P) & np.isfinite(self.V) & np.isfinite(acc), axis=1)
        if bad.any():
            rows = "; ".join(f"node {j}: r = {self.P[j].tolist()} m, v = {self.V[j].tolist()} "
                             f"m/s" for j in np.flatnonzero(bad)[:6])
            raise NumericalInstabilityError(f"tether: non-finite state ({rows})")
        xd = np.empty((self.n_el - 1, 3, 2))
        xd[:, :, 0] = acc[1:-1]
        xd[:, :, 1] = self.V[1:-1]
        return xd.ravel()

    def stable_step(self) -> float:
        """Largest classical RK4 step [s] for the Gershgorin bound on the axial modes of
        the internal nodes (module docstring, ``h |λ| ≤ 2.785``)."""
        c_el = self.line.damping_bl / self.lu
        k_el = self.line.EA / self.lu
        c = 2.0 * (c_el[:-1] + c_el[1:])
        k = 2.0 * (k_el[:-1] + k_el[1:])
        m = self.node_mass[1:-1]
        disc = c * c - 4.0 * m * k
        lam = np.where(disc > 0.0, (c + np.sqrt(np.maximum(disc, 0.0))) / (2.0 * m),
                       np.sqrt(k / m))
        return float(RK4_REAL_AXIS_LIMIT / np.max(lam))
