"""Compiled (numba) ROS2 Rosenbrock-W step loop: the fast integrator for batch work.

The lumped-mass tethers are stiff only through their axial elements: the damper
``b·l ε̇`` (eq. 3.4) on nodes of ≈ 0.7 kg puts real eigenvalues near −2500 s⁻¹ and holds
explicit RK4 to ≈ 1.1 ms (``docs/integrator.md``), while the motion that matters is below
~10 Hz. This loop takes macro steps of ``H = m·dt`` (5–10 ms, aligned to a global grid of
``m`` output steps) with the two-stage, second-order Rosenbrock-W method ROS2 (Verwer,
Spee, Blom and Hundsdorfer 1999) in its non-autonomous form::

    W k1 = H f(t_n, y_n) + γH² f_t
    W k2 = H f(t_n + H, y_n + k1) − 2 k1 − γH² f_t          W = I − γ H J
    y_{n+1} = y_n + 3/2 k1 + 1/2 k2

ROS2 is second order for *any* matrix ``J`` (a W-method), and L-stable for the exact
Jacobian with either root γ = 1 ± 1/√2 of its stability condition. This loop takes
γ = 1 − 1/√2: its error constant is far smaller — a 2 Hz mode at H = 10 ms is damped by a
numerical damping ratio of 7·10⁻⁶ instead of 8·10⁻³, which took 1.4 % off the platform's
σ_z with γ = 1 + 1/√2. ``J`` is the Jacobian of the axial element forces only (spring
``EA/l_u`` and damper ``b·l/l_u`` along the element, plus the geometric stiffness
``T/l`` across it) with the element directions, tensions and lumped masses frozen at
``y_n``; drag, weight, the platform, the leash force on the aerostat and the aerostat
body stay explicit (they are slow). ``f`` is the unchanged right-hand side of
:mod:`lar_sim_node.kernels.tethers` (``_rhs``), so the model is the one RK4 integrates.
``f_t = ∂f/∂t`` is the payout's: the winch elements lengthen at ``u̇`` (eq. 3.25), a stiff
forcing (``EA/l_u`` ≈ 17 kN/m) without which the method drops to first order in the stiff
components (the bottom tension lagged a steady payout by ≈ 1 N).

The linear solves. With ``J = [[D_v, D_p], [I, 0]]`` on each node's ``(v, p)``, the
position part of ``W k = r`` eliminates (``k_p = r_p + γH k_v``) and leaves the
symmetric positive definite block system on the nodal velocities::

    (M + Σ_e L_e(γH C_e + γ²H² K_e)) k_v = M r_v − γH Σ_e L_e(K_e) r_p

(``M`` the lumped masses, ``C_e = (b l/l_u) q qᵀ``, ``K_e = (EA/l_u) q qᵀ + (T/l)(I − q qᵀ)``
the element's 3×3 damping and stiffness, ``L_e`` its graph-Laplacian placement; anchors
and the aerostat attachment point are kinematic and only add to the diagonal). The free
nodes and the elements between them form a tree (three chains and the leash meeting at
the platform), so block elimination from the leaves to the root (:func:`tree_order`)
has no fill-in: one 3×3 inverse per node, O(n) per solve.

Output rows. The loop still returns one row per 1 ms output step: rows inside a macro
step are interpolated — node positions by the cubic Hermite interpolant of the positions
and velocities at both ends, node velocities as its derivative (never from the nodes'
stiff accelerations: ROS2 is not stiffly accurate, so the fast axial components end a
step slightly off their slow manifold, where the acceleration is large and a Hermite
cubic in it swung the bottom tension by newtons), the aerostat's state by the
Hermite cubic of ``(y_n, f_n, y_{n+1}, f_{n+1})`` — and their tensions come from the
interpolated state with the row's own payout and payout speed (eq. 3.25), so the 100 Hz
truth, the 10 Hz GPS and control instants and the 2 ms drive ticks all land on exact
rows. ``f_{n+1}`` is the next step's first stage, so a step costs two right-hand
sides. The wind is sampled once per macro step (at the positions
of ``y_n`` and the time of the grid cell's midpoint) and held over it.

A step whose embedded first-order error ``‖(k1 + k2)/2‖`` (per component, scaled by
:data:`ERR_POS` and :data:`ERR_VEL`) exceeds 1 is redone as 2, 4, … ``2^MAX_SPLIT``
sub-steps (a violent start: a 5 cm platform kick splits the first 10 ms step 32-fold,
the next one 2-fold); a step that still fails returns its row and the plant raises a
clear error — never silent garbage. Normal runs of every scenario in
``config/scenarios`` never split (docs/integrator.md).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from lar_sim_node.kernels import tethers as kn
from lar_sim_node.kernels.jitcache import pop_cache_dir, push_cache_dir
from lar_sim_node.model.layout import (
    C_NANCH,
    C_NFREE,
    E_BL,
    E_EA,
    E_LU0,
    I_A,
    I_B,
    I_WINCH,
)

KERNEL_SOURCES = (__file__, *kn.KERNEL_SOURCES)
push_cache_dir(KERNEL_SOURCES)

__all__ = ["GAMMA", "advance", "tree_order"]

#: γ = 1 − 1/√2: with it the method is L-stable (exact Jacobian) and damps a 2 Hz mode
#: at a 10 ms step by a damping ratio of 7·10⁻⁶ (γ = 1 + 1/√2: 8·10⁻³, which took 1.4 %
#: off the platform's σ_z)
GAMMA = 1.0 - 1.0 / math.sqrt(2.0)
#: error scales of the step check: position [m], velocity [m/s] per node component;
#: the aerostat's angles [rad] and rates [rad/s] use the same numbers
ERR_POS = 2e-3
ERR_VEL = 2e-2

#: smallest element strain at both ends of a macro step above which no row inside it is
#: checked for slack elements: 10⁻³ is ≥ 4 cm on a tether element, far more than the
#: cubic interpolant can move two nodes apart in 10 ms (≈ a H²/8 ≈ 0.1 mm at 10 m/s²)
EPS_TAUT = 1e-3

#: at most this many halvings of a macro step before the step is declared failed
MAX_SPLIT = 6


def tree_order(EI: np.ndarray, n_free: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Leaf-to-root elimination order of the free nodes (NumPy, once per plant).

    Returns ``order`` (every free node, each after all its children), ``parent`` (the
    node it is eliminated into, −1 for a root) and ``pel`` (the element joining them).

    Raises
    ------
    ValueError
        If the elements between free nodes contain a cycle (the block solve assumes a tree).
    """
    adj: list[list[tuple[int, int]]] = [[] for _ in range(n_free)]
    n_edges = 0
    for e, (a, b) in enumerate(EI[:, :2]):
        if a < n_free and b < n_free:
            adj[a].append((b, e))
            adj[b].append((a, e))
            n_edges += 1
    parent = np.full(n_free, -1, dtype=np.int64)
    pel = np.full(n_free, -1, dtype=np.int64)
    seen = np.zeros(n_free, dtype=bool)
    bfs: list[int] = []
    n_roots = 0
    for root in range(n_free - 1, -1, -1):  # the platform and leash come last: roots there
        if seen[root]:
            continue
        n_roots += 1
        seen[root] = True
        queue = [root]
        while queue:
            i = queue.pop(0)
            bfs.append(i)
            for j, e in adj[i]:
                if not seen[j]:
                    seen[j] = True
                    parent[j] = i
                    pel[j] = e
                    queue.append(j)
    if n_edges != n_free - n_roots:
        raise ValueError("the ros2 integrator needs tree-shaped tethers (no closed loops of "
                         "elements between free nodes)")
    return np.array(bfs[::-1], dtype=np.int64), parent, pel


@njit(cache=True, fastmath=kn._FM, error_model="numpy")
def _element_blocks(u, EI, E, C, pos, tension, gh, g2h2, S, K):
    """Per element the 3×3 blocks ``S = γH C_e + γ²H² K_e`` and ``K = K_e`` (row-major,
    9 entries) from the node positions and tensions of the last right-hand side."""
    for e in range(EI.shape[0]):
        a = EI[e, I_A]
        b = EI[e, I_B]
        T = tension[e]
        if T <= 0.0:
            for r in range(9):
                S[e, r] = 0.0
                K[e, r] = 0.0
            continue
        lu = E[e, E_LU0]
        w = EI[e, I_WINCH]
        if w >= 0:
            lu += u[w]
        dx = pos[b, 0] - pos[a, 0]
        dy = pos[b, 1] - pos[a, 1]
        dz = pos[b, 2] - pos[a, 2]
        l = math.sqrt(dx * dx + dy * dy + dz * dz)
        q0 = dx / l
        q1 = dy / l
        q2 = dz / l
        ca = E[e, E_BL] / lu
        ka = E[e, E_EA] / lu
        kg = T / l
        # K = (ka − kg) q qᵀ + kg I and S = gh ca q qᵀ + g2h2 K, symmetric
        kq = ka - kg
        sq = gh * ca + g2h2 * kq
        sd = g2h2 * kg
        q00, q01, q02 = q0 * q0, q0 * q1, q0 * q2
        q11, q12, q22 = q1 * q1, q1 * q2, q2 * q2
        K[e, 0] = kq * q00 + kg
        K[e, 1] = K[e, 3] = kq * q01
        K[e, 2] = K[e, 6] = kq * q02
        K[e, 4] = kq * q11 + kg
        K[e, 5] = K[e, 7] = kq * q12
        K[e, 8] = kq * q22 + kg
        S[e, 0] = sq * q00 + sd
        S[e, 1] = S[e, 3] = sq * q01
        S[e, 2] = S[e, 6] = sq * q02
        S[e, 4] = sq * q11 + sd
        S[e, 5] = S[e, 7] = sq * q12
        S[e, 8] = sq * q22 + sd


@njit(cache=True, fastmath=kn._FM, error_model="numpy")
def _time_derivative(u, ud, EI, E, C, pos, vel, tension, mass, ft):
    """``ft = ∂F/∂t`` at fixed state: the payout ``u(t)`` lengthens the winch elements
    at ``u̇`` (eq. 3.25), which moves their tension by ``(∂T/∂l_u) u̇`` — a stiff term
    (``EA/l_u`` ≈ 17 kN/m) that a Rosenbrock step must carry explicitly, or the
    bottom tension lags a steady payout by ≈ 1 N at 10 ms. Zero elsewhere."""
    nfree = int(C[C_NFREE])
    for i in range(ft.shape[0]):
        ft[i] = 0.0
    for e in range(EI.shape[0]):
        w = EI[e, I_WINCH]
        if w < 0 or tension[e] <= 0.0 or ud[w] == 0.0:
            continue
        a = EI[e, I_A]
        b = EI[e, I_B]
        lu = E[e, E_LU0] + u[w]
        dx = pos[b, 0] - pos[a, 0]
        dy = pos[b, 1] - pos[a, 1]
        dz = pos[b, 2] - pos[a, 2]
        l = math.sqrt(dx * dx + dy * dy + dz * dz)
        ldot = ((vel[b, 0] - vel[a, 0]) * dx + (vel[b, 1] - vel[a, 1]) * dy
                + (vel[b, 2] - vel[a, 2]) * dz) / l
        bl = E[e, E_BL]
        dT = (-E[e, E_EA] * l / (lu * lu) - bl * ldot / (lu * lu)
              + 2.0 * bl * l * ud[w] / (lu * lu * lu)) * ud[w]
        for k in range(3):
            qk = (dx if k == 0 else (dy if k == 1 else dz)) / l
            if a < nfree:
                ft[6 * a + 2 * k] += dT * qk / mass[a]
            if b < nfree:
                ft[6 * b + 2 * k] -= dT * qk / mass[b]


@njit(cache=True, inline="always")
def _inv3(A, Ai):
    """Inverse of the 3×3 matrix ``A`` (9 entries, row-major) into ``Ai``."""
    a, b, c, d, e, f, g, h, i = A[0], A[1], A[2], A[3], A[4], A[5], A[6], A[7], A[8]
    c0 = e * i - f * h
    c1 = f * g - d * i
    c2 = d * h - e * g
    inv = 1.0 / (a * c0 + b * c1 + c * c2)
    Ai[0] = c0 * inv
    Ai[1] = (c * h - b * i) * inv
    Ai[2] = (b * f - c * e) * inv
    Ai[3] = c1 * inv
    Ai[4] = (a * i - c * g) * inv
    Ai[5] = (c * d - a * f) * inv
    Ai[6] = c2 * inv
    Ai[7] = (b * g - a * h) * inv
    Ai[8] = (a * e - b * d) * inv


@njit(cache=True, fastmath=kn._FM, error_model="numpy")
def _factor(nfree, EI, mass, S, order, parent, pel, D, Dinv, tmp):
    """Block elimination of ``M + Σ L_e(S_e)`` along the tree: ``Dinv[i]`` is the inverse
    of node ``i``'s pivot block after its children were eliminated into it."""
    D[:, :] = 0.0
    for i in range(nfree):
        D[i, 0] = mass[i]
        D[i, 4] = mass[i]
        D[i, 8] = mass[i]
    for e in range(EI.shape[0]):
        a = EI[e, I_A]
        b = EI[e, I_B]
        for r in range(9):
            if a < nfree:
                D[a, r] += S[e, r]
            if b < nfree:
                D[b, r] += S[e, r]
    for oi in range(nfree):
        i = order[oi]
        _inv3(D[i], Dinv[i])
        p = parent[i]
        if p >= 0:
            e = pel[i]
            # D_p -= S_e D_i^{-1} S_e
            for r in range(3):
                for s in range(3):
                    acc = 0.0
                    for k in range(3):
                        acc += Dinv[i, 3 * r + k] * S[e, 3 * k + s]
                    tmp[3 * r + s] = acc
            for r in range(3):
                for s in range(3):
                    acc = 0.0
                    for k in range(3):
                        acc += S[e, 3 * r + k] * tmp[3 * k + s]
                    D[p, 3 * r + s] -= acc


@njit(cache=True, fastmath=kn._FM, error_model="numpy")
def _solve(nfree, EI, mass, S, K, gh, order, parent, pel, Dinv, r, k, bv):
    """``k = W⁻¹ r`` for the node part of the state (the aerostat block, if any, has
    ``W = I``: ``k = r`` there)."""
    n = r.shape[0]
    for i in range(6 * nfree, n):
        k[i] = r[i]
    # right-hand side of the velocity system: M r_v − γH Σ L_e(K_e) r_p
    for i in range(nfree):
        for c in range(3):
            bv[i, c] = mass[i] * r[6 * i + 2 * c]
    for e in range(EI.shape[0]):
        a = EI[e, I_A]
        b = EI[e, I_B]
        if K[e, 0] == 0.0 and K[e, 4] == 0.0 and K[e, 8] == 0.0:
            continue
        for c in range(3):
            # (L_e K r_p) at a is K (r_a − r_b), at b K (r_b − r_a)
            acc = 0.0
            for s in range(3):
                ra = r[6 * a + 2 * s + 1] if a < nfree else 0.0
                rb = r[6 * b + 2 * s + 1] if b < nfree else 0.0
                acc += K[e, 3 * c + s] * (ra - rb)
            if a < nfree:
                bv[a, c] -= gh * acc
            if b < nfree:
                bv[b, c] += gh * acc
    # forward: eliminate children into parents (b_p += S_e D_i^{-1} b_i)
    y = np.empty(3)
    for oi in range(nfree):
        i = order[oi]
        p = parent[i]
        if p >= 0:
            e = pel[i]
            for c in range(3):
                y[c] = (Dinv[i, 3 * c] * bv[i, 0] + Dinv[i, 3 * c + 1] * bv[i, 1]
                        + Dinv[i, 3 * c + 2] * bv[i, 2])
            for c in range(3):
                bv[p, c] += S[e, 3 * c] * y[0] + S[e, 3 * c + 1] * y[1] + S[e, 3 * c + 2] * y[2]
    # backward: x_i = D_i^{-1} (b_i + S_e x_p), roots first
    for oi in range(nfree - 1, -1, -1):
        i = order[oi]
        p = parent[i]
        if p >= 0:
            e = pel[i]
            for c in range(3):
                bv[i, c] += (S[e, 3 * c] * k[6 * p + 2 * 0] + S[e, 3 * c + 1] * k[6 * p + 2]
                             + S[e, 3 * c + 2] * k[6 * p + 4])
        for c in range(3):
            kv = (Dinv[i, 3 * c] * bv[i, 0] + Dinv[i, 3 * c + 1] * bv[i, 1]
                  + Dinv[i, 3 * c + 2] * bv[i, 2])
            k[6 * i + 2 * c] = kv
            k[6 * i + 2 * c + 1] = r[6 * i + 2 * c + 1] + gh * kv


@njit(cache=True, error_model="numpy")
def _payout_at(payout, prate, j0, rows, dt, tau, uu, ud):
    """Payout [m] and speed [m/s] at ``tau`` [s] after the start of row ``j0`` (rows
    ``j0 … j0 + rows − 1``, each ``u_j + u̇_j (τ − t_j)``, eq. 3.25)."""
    i = math.floor(tau / dt + 1e-9)
    if i > rows - 1:
        i = rows - 1
    if i < 0:
        i = 0
    j = j0 + i
    for w in range(payout.shape[1]):
        uu[w] = payout[j, w] + prate[j, w] * (tau - i * dt)
        ud[w] = prate[j, w]


@njit(cache=True, error_model="numpy")
def _err_norm(nfree, k1, k2):
    """Scaled max-norm of the step minus the embedded linearly implicit Euler step
    ``y_n + k1``: ``(k1 + k2)/2`` (first order)."""
    err = 0.0
    n = k1.shape[0]
    for i in range(n):
        sc = ERR_VEL if (i % 2 == 0) else ERR_POS
        v = abs(0.5 * (k1[i] + k2[i])) / sc
        if not (v <= err):  # also catches NaN
            err = v if math.isfinite(v) else math.inf
    return err


@njit(cache=True, error_model="numpy")
def _cell_start(W, m, dt, cell, t, x, u, ud, EI, E, C, wt, wv, P_aero, pos, vel, force, mass,
                tension, w_force, pts, wind_pts, f):
    """Sample grid cell ``cell``'s wind at the positions of ``x`` (at the cell's midpoint
    time) into ``wind_pts`` and evaluate ``f = F(t, x)`` with it (scratch: its results)."""
    ne = EI.shape[0]
    kn._sample_wind(W, (cell + 0.5) * m * dt, x, EI, C, P_aero, pos, vel, pts, wind_pts)
    kn._rhs(t, x, u, ud, EI, E, C, wind_pts[:ne], wind_pts[ne], wind_pts[ne + 1], wt, wv,
            P_aero, f, pos, vel, force, mass, tension, w_force)


@njit(cache=True, fastmath=kn._FM, error_model="numpy")
def _advance(x, t0, dt, m, payout, prate, anchors, EI, E, C, W, wt, wv, P_aero, order,
             parent, pel, out_t, out_pp, out_pv, out_ap, out_av, out_eul, out_ttop, out_tbot,
             out_tleash, out_fleash, out_wind, out_slack, out_nsub, top_el, bot_el,
             leash_top_el, leash_bot_el):
    """Advance ``x`` (in place) by ``payout.shape[0]`` output steps of ``dt`` [s] with ROS2
    macro steps on the global grid of ``m`` output steps (see the module docstring).

    ``out_nsub[j]`` counts the ROS2 steps that ended in row ``j`` (0 inside a macro step).
    Returns ``-1`` on success or the index of the first row whose step failed.

    ``F(y_{n+1})`` is evaluated once, with the next cell's wind, and serves both as the
    Hermite end slope of step ``n`` and the first stage of step ``n + 1``; at the end of a
    window the same evaluation is simply repeated by the next call (same state, same
    cell: the same numbers), so the result does not depend on how rows are grouped into
    calls as long as the calls start on the grid.
    """
    n_steps = payout.shape[0]
    nt = payout.shape[1]
    n = x.shape[0]
    ne = EI.shape[0]
    nfree = int(C[C_NFREE])
    nanch = int(C[C_NANCH])
    nn = nfree + nanch + 1
    pos = np.zeros((nn, 3))
    vel = np.zeros((nn, 3))
    rpos = np.zeros((nn, 3))
    rvel = np.zeros((nn, 3))
    for i in range(nanch):
        for k in range(3):
            pos[nfree + i, k] = anchors[i, k]
            rpos[nfree + i, k] = anchors[i, k]
    force = np.zeros((nn, 3))
    mass = np.zeros(nn)
    m0 = np.zeros(nn)
    tension = np.zeros(ne)
    rtension = np.zeros(ne)
    w_force = np.zeros(3)
    pts = np.zeros((ne + 2, 3))
    wind_a = np.zeros((ne + 2, 3))
    wind_b = np.zeros((ne + 2, 3))
    f0 = np.empty(n)
    f1 = np.empty(n)
    ft = np.zeros(n)
    fn = np.empty(n)
    r = np.empty(n)
    k1 = np.empty(n)
    k2 = np.empty(n)
    xs = np.empty(n)
    xn = np.empty(n)
    xi = np.empty(n)
    uu = np.empty(nt)
    ud = np.empty(nt)
    S = np.zeros((ne, 9))
    K = np.zeros((ne, 9))
    D = np.zeros((nfree, 9))
    Dinv = np.zeros((nfree, 9))
    tmp = np.zeros(9)
    bv = np.zeros((nfree, 3))
    kin6 = np.zeros(6)
    n_rep = 2 * top_el.shape[0] + (2 if leash_top_el >= 0 else 0)
    els = np.empty(n_rep, dtype=np.int64)
    for i in range(top_el.shape[0]):
        els[2 * i] = top_el[i]
        els[2 * i + 1] = bot_el[i]
    if leash_top_el >= 0:
        els[n_rep - 2] = leash_top_el
        els[n_rep - 1] = leash_bot_el
    # the free end nodes of the reported elements (the rows' kinematics)
    is_end = np.zeros(nfree, dtype=np.bool_)
    for i in range(n_rep):
        for c in range(2):
            if EI[els[i], c] < nfree:
                is_end[EI[els[i], c]] = True
    nodes = np.flatnonzero(is_end)
    kg0 = round(t0 / dt)
    eps_lo = 0.0
    if n_steps > 0:
        for w in range(nt):
            uu[w] = payout[0, w]
            ud[w] = prate[0, w]
        _cell_start(W, m, dt, kg0 // m, t0, x, uu, ud, EI, E, C, wt, wv, P_aero, pos, vel,
                    force, mass, tension, w_force, pts, wind_a, fn)
        eps_lo, _ = kn._strain_min(uu, EI, E, pos)
    j = 0
    while j < n_steps:
        wind = wind_a  # this cell's wind; fn = F(y_n) with it, scratch from that call
        kg = kg0 + j
        cell = kg // m
        rows = min(m * (cell + 1) - kg, n_steps - j)
        tk = t0 + j * dt
        wind_el = wind[:ne]
        wind_p = wind[ne]
        wind_cm = wind[ne + 1]
        # sub-steps of this macro step: 1, 2, 4, … until the error check passes
        n_split = 1
        ok = False
        for attempt in range(MAX_SPLIT + 1):
            for i in range(n):
                xs[i] = x[i]
            ok = True
            h = rows * dt / n_split
            for s in range(n_split):
                ts = s * h
                _payout_at(payout, prate, j, rows, dt, ts, uu, ud)
                if s == 0 and attempt == 0:
                    for i in range(n):
                        f0[i] = fn[i]
                else:
                    kn._rhs(tk + ts, xs, uu, ud, EI, E, C, wind_el, wind_p, wind_cm, wt, wv,
                            P_aero, f0, pos, vel, force, mass, tension, w_force)
                for i in range(nn):
                    m0[i] = mass[i]
                _time_derivative(uu, ud, EI, E, C, pos, vel, tension, m0, ft)
                gh = GAMMA * h
                _element_blocks(uu, EI, E, C, pos, tension, gh, gh * gh, S, K)
                _factor(nfree, EI, m0, S, order, parent, pel, D, Dinv, tmp)
                for i in range(n):
                    r[i] = h * f0[i] + gh * h * ft[i]
                _solve(nfree, EI, m0, S, K, gh, order, parent, pel, Dinv, r, k1, bv)
                for i in range(n):
                    xn[i] = xs[i] + k1[i]
                _payout_at(payout, prate, j, rows, dt, ts + h, uu, ud)
                kn._rhs(tk + ts + h, xn, uu, ud, EI, E, C, wind_el, wind_p, wind_cm, wt, wv,
                        P_aero, f1, pos, vel, force, mass, tension, w_force)
                for i in range(n):
                    r[i] = h * f1[i] - 2.0 * k1[i] - gh * h * ft[i]
                _solve(nfree, EI, m0, S, K, gh, order, parent, pel, Dinv, r, k2, bv)
                if _err_norm(nfree, k1, k2) > 1.0:
                    ok = False
                    break
                for i in range(n):
                    xs[i] = xs[i] + 1.5 * k1[i] + 0.5 * k2[i]
            if ok:
                break
            n_split *= 2
        if not ok:
            return j
        for i in range(n):
            xn[i] = xs[i]
            if not math.isfinite(xn[i]):
                return j + rows - 1
        # F(y_{n+1}) with the next cell's wind: this step's Hermite end slope, the next
        # step's first stage (fn keeps F(y_n) until the rows below are written)
        for i in range(n):
            f0[i] = fn[i]
        # (with the next row's payout speed, as the next step starts: F(y_{n+1}) is its
        # first stage; a window's last step uses its own last row, and the next call
        # evaluates F again with its first row)
        if j + rows < n_steps:
            for w in range(nt):
                uu[w] = payout[j + rows, w]
                ud[w] = prate[j + rows, w]
        else:
            _payout_at(payout, prate, j, rows, dt, rows * dt, uu, ud)
        _cell_start(W, m, dt, cell + 1, tk + rows * dt, xn, uu, ud, EI, E, C, wt, wv, P_aero,
                    pos, vel, force, mass, tension, w_force, pts, wind_b, fn)
        eps_end, slack_end = kn._strain_min(uu, EI, E, pos)
        # no element near slack at either end: none goes slack on a row in between
        taut = min(eps_lo, eps_end) > EPS_TAUT
        eps_lo = eps_end
        H = rows * dt
        for ir in range(1, rows + 1):
            if ir < rows:
                th = ir / rows
                h00 = (1.0 + 2.0 * th) * (1.0 - th) * (1.0 - th)
                h10 = th * (1.0 - th) * (1.0 - th) * H
                h01 = th * th * (3.0 - 2.0 * th)
                h11 = th * th * (th - 1.0) * H
                # nodes: the position cubic from the positions and velocities, and the
                # velocity as its derivative (the stiff accelerations are not used: a
                # state a hair off the fast axial manifold has a large one)
                d00 = (6.0 * th * th - 6.0 * th) / H
                d10 = 3.0 * th * th - 4.0 * th + 1.0
                d01 = -d00
                d11 = 3.0 * th * th - 2.0 * th
                for i in range(0, 6 * nfree, 2):
                    pa, va, pb, vb = x[i + 1], x[i], xn[i + 1], xn[i]
                    xi[i + 1] = h00 * pa + h10 * va + h01 * pb + h11 * vb
                    xi[i] = d00 * pa + d10 * va + d01 * pb + d11 * vb
                # the aerostat (not stiff): the Hermite cubic of its state and F
                for i in range(6 * nfree, n):
                    xi[i] = h00 * x[i] + h10 * f0[i] + h01 * xn[i] + h11 * fn[i]
            else:
                for i in range(n):
                    xi[i] = xn[i]
            # row j + ir − 1 ends here: its payout at the end, its speed (as RK4 reports)
            jr = j + ir - 1
            for w in range(nt):
                ud[w] = prate[jr, w]
                uu[w] = payout[jr, w] + ud[w] * dt
            kn._reported_tensions(xi, uu, ud, EI, E, C, P_aero, els, nodes, rpos, rvel,
                                  rtension, kin6)
            if ir == rows:
                n_slack = slack_end
            elif taut:
                n_slack = 0
            else:
                kn._kinematics(xi, EI, C, P_aero, rpos, rvel)
                _, n_slack = kn._strain_min(uu, EI, E, rpos)
            kn._outputs(j + ir - 1, xi, tk + ir * dt, EI, C, P_aero, rpos, rvel, rtension,
                        wind, n_slack, out_t, out_pp, out_pv, out_ap, out_av, out_eul,
                        out_ttop, out_tbot, out_tleash, out_fleash, out_wind, out_slack,
                        top_el, bot_el, leash_top_el, leash_bot_el)
            out_nsub[j + ir - 1] = n_split if ir == rows else 0
        for i in range(n):
            x[i] = xn[i]
        wind_a, wind_b = wind_b, wind_a
        j += rows
    return -1


@njit(cache=True, error_model="numpy")
def advance(x, win, st, fo, out, m, tree):
    """Advance ``x`` (in place) by the output steps of the window ``win`` with ROS2 macro
    steps of ``m`` output steps (``win.n_sub_min`` and ``win.h_lambda`` are not used).

    ``tree`` is ``(order, parent, pel)`` of :func:`tree_order`; the other records are
    those of :func:`lar_sim_node.kernels.tethers.advance`. Returns ``-1`` on success or the
    index of the first output step whose macro step failed.
    """
    order, parent, pel = tree
    return _advance(x, win.t0, win.dt, m, win.payout, win.prate, st.anchors, st.EI, st.E,
                    st.C, fo.W, fo.wt, fo.wv, st.P_aero, order, parent, pel, out.t,
                    out.platform_position, out.platform_velocity, out.aerostat_position,
                    out.aerostat_velocity, out.aerostat_euler, out.tether_tension_top,
                    out.tether_tension_bottom, out.leash_tension, out.leash_force_platform,
                    out.wind_platform, out.slack, out.substeps, st.top_el, st.bot_el,
                    st.leash_top_el, st.leash_bot_el)


pop_cache_dir()
