"""Compiled (numba) right-hand side and RK4 step loop of the tethered structure.

This is the 1 kHz hot path; everything here is ``@njit(cache=True)`` over plain arrays
so that the first call compiles once per machine and later runs load the cache.

State layout (written once here, checked by :mod:`lar_sim_node.model.assembly`)
-------------------------------------------------------------------
``x`` holds the free nodes in the order of eq. 6.2, six entries per node
``(ẋ, x, ẏ, y, ż, z)``: first the internal nodes of tether 1 from the winch upward,
then tethers 2…n, then the platform, then the leash's internal nodes from the platform
upward, then (prescribed-force-at-top mode only) the free top leash node. With an
aerostat, 12 more entries follow: the centre of mass ``(ẋ, x, ẏ, y, ż, z)`` and
``(p, φ, q, θ, r, ψ)`` (see :mod:`lar_sim_node.kernels.aerostat`). 3 tethers × 10
elements and a 2-element leash give 174 + 12 = 186 states (section 3.7).

Nodes beyond the free ones are kinematic: the winch anchors (fixed) and, with an
aerostat, the leash attachment point on the hull.

Element physics (eqs. 3.1–3.7, 3.25)
------------------------------------
Per element ``e`` from node ``a`` (lower) to ``b`` (upper): strain
``ε = (l − l_u)/l_u`` (3.5), tension ``T = EA ε + (b l) ε̇`` (3.4) with
``ε̇ = (l̇ − (1+ε) u̇)/l_u`` (the payout speed ``u̇`` only for a bottom element, whose
unstretched length is ``l_u0 + u``, eq. 3.25), tension only (``T ≥ 0``; a slack element,
``ε ≤ 0``, carries nothing). Drag (3.1) with the loading functions (3.2) from the
element's velocity relative to the air at its midpoint, weight (3.3); half of each
goes to each end node, as does half of the element mass.

Wind is sampled once per 1 ms output step at the element midpoints, the platform and
the aerostat centre of mass, and held over the RK4 sub-steps of that step (the gusts'
time scales are ≳ 0.1 s).

Stability
---------
Explicit RK4 is stable for ``h |λ| ≲ 2.78`` on the negative real axis. The fastest
eigenvalues are the overdamped axial modes, ``λ ≈ −(b l)/(l_u m)`` per node, about
−2500 s⁻¹ for 40 m Plasma elements (see ``docs/integrator.md``); the sub-step count is
chosen per window by :func:`substeps_for` from a cheap Gershgorin bound.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

import lar_wind.kernel as _wk
from lar_sim_node.kernels import aerostat as ak
from lar_sim_node.kernels import records
from lar_sim_node.kernels.jitcache import pop_cache_dir, push_cache_dir
from lar_sim_node.model.layout import (
    C_ATTACH,
    C_FNODE,
    C_G,
    C_HASBODY,
    C_MPLAT,
    C_NANCH,
    C_NFREE,
    C_PDRAG,
    C_PLAT,
    C_RHO,
    C_TOP,
    E_BL,
    E_CD,
    E_D,
    E_EA,
    E_LU0,
    E_MU,
    I_A,
    I_B,
    I_WINCH,
)
from lar_wind.kernel import sample_points

#: every file whose compiled code this module inlines (see lar_sim_node.kernels.jitcache;
#: the aerostat kernel's sources include the array layouts of lar_sim_node.model.layout)
KERNEL_SOURCES = (__file__, records.__file__, *ak.KERNEL_SOURCES, _wk.__file__)
push_cache_dir(KERNEL_SOURCES)

__all__ = [
    "advance",
    "element_tensions",
    "loading",
    "node_forces",
    "rhs",
    "stability_bound",
]


#: LLVM fast-math flags for the force loop: reassociation, contraction, reciprocal and
#: approximate functions, but NOT no-NaN/no-Inf, so the finiteness check stays exact.
_FM = {"nsz", "arcp", "contract", "afn", "reassoc"}


@njit(cache=True, inline="always", fastmath=_FM, error_model="numpy")
def _angle(sn: float, c: float) -> float:
    """atan2(sn, c) for sn, c ≥ 0 by a 9th-order minimax arctangent (|error| < 1.1e-5
    rad, far below what the f_q polynomial of eq. 3.2 resolves); no libm call."""
    if c >= sn:
        if c == 0.0:
            return 0.0
        z = sn / c
        z2 = z * z
        return z * (0.9998660 + z2 * (-0.3302995 + z2 * (0.1801410 + z2 * (-0.0851330
                                                                       + z2 * 0.0208351))))
    z = c / sn
    z2 = z * z
    return 0.5 * math.pi - z * (0.9998660 + z2 * (-0.3302995 + z2 * (
        0.1801410 + z2 * (-0.0851330 + z2 * 0.0208351))))


@njit(cache=True, inline="always", fastmath=_FM, error_model="numpy")
def loading(c: float, sn: float) -> tuple[float, float]:
    """Loading functions f_p, f_q of eq. 3.2 from c = cos η and sn = sin η (0 ≤ η ≤ π/2).

    Public: the replay's leash-drag estimate (:mod:`lar_sim_node.studies.replay.run`)
    uses the same functions as the force loop.

    cos 2η and sin 2η are expanded (2c² − 1, 2 sn c) so only one inverse trig call
    (η for the polynomial f_q) remains on the hot path.
    """
    fp = 0.5 - 0.1 * c + 0.1 * sn - 0.4 * (2.0 * c * c - 1.0) - 0.022 * sn * c
    eta = _angle(sn, c)
    e2 = eta * eta
    fq = 0.01 * (2.008 - 0.3858 * eta + 1.9159 * e2 - 4.1615 * e2 * eta + 3.5064 * e2 * e2
                 - 1.1873 * e2 * e2 * eta)
    return fp, fq


@njit(cache=True, error_model="numpy")
def _kinematics(x, EI, C, P_aero, pos, vel):
    """Fill node positions/velocities (free, anchors stay as set, attachment point)."""
    nfree = int(C[C_NFREE])
    for i in range(nfree):
        vel[i, 0] = x[6 * i]
        pos[i, 0] = x[6 * i + 1]
        vel[i, 1] = x[6 * i + 2]
        pos[i, 1] = x[6 * i + 3]
        vel[i, 2] = x[6 * i + 4]
        pos[i, 2] = x[6 * i + 5]
    if C[C_HASBODY] > 0.5:
        att = int(C[C_ATTACH])
        out6 = np.empty(6)
        ak.attachment_kinematics(x[6 * nfree:6 * nfree + 12], P_aero, out6)
        for k in range(3):
            pos[att, k] = out6[k]
            vel[att, k] = out6[3 + k]


@njit(cache=True, fastmath=_FM, error_model="numpy")
def _node_forces(t, x, u, udot, EI, E, C, wind_el, wind_p, w_force, P_aero, pos, vel,
                 force, mass, tension):
    """Net force [N] and lumped mass [kg] of every node; element tensions [N].

    ``force``/``mass`` cover all nodes (free, anchors, attachment point); ``tension``
    has one entry per element. ``w_force`` is the prescribed leash force, applied at
    node ``C[C_FNODE]`` (or not at all when that is −1). Returns the count of slack
    elements.
    """
    g = C[C_G]
    rho = C[C_RHO]
    _kinematics(x, EI, C, P_aero, pos, vel)
    force[:, :] = 0.0
    mass[:] = 0.0
    n_slack = 0
    ne = EI.shape[0]
    for e in range(ne):
        a = EI[e, I_A]
        b = EI[e, I_B]
        w = EI[e, I_WINCH]
        lu = E[e, E_LU0]
        du = 0.0
        if w >= 0:
            lu += u[w]
            du = udot[w]
        dx = pos[b, 0] - pos[a, 0]
        dy = pos[b, 1] - pos[a, 1]
        dz = pos[b, 2] - pos[a, 2]
        l = math.sqrt(dx * dx + dy * dy + dz * dz)
        inv_l = 1.0 / l
        qx = dx * inv_l
        qy = dy * inv_l
        qz = dz * inv_l
        dvx = vel[b, 0] - vel[a, 0]
        dvy = vel[b, 1] - vel[a, 1]
        dvz = vel[b, 2] - vel[a, 2]
        ldot = dvx * qx + dvy * qy + dvz * qz
        inv_lu = 1.0 / lu
        eps = (l - lu) * inv_lu
        T = 0.0
        if eps > 0.0:
            epsdot = (ldot - (1.0 + eps) * du) * inv_lu
            T = E[e, E_EA] * eps + E[e, E_BL] * epsdot
            if T < 0.0:
                T = 0.0
        else:
            n_slack += 1
        tension[e] = T
        # element mass and weight (eq. 3.3), half to each end node
        me = E[e, E_MU] * lu
        mass[a] += 0.5 * me
        mass[b] += 0.5 * me
        # drag (eq. 3.1) from the element's velocity relative to the air at its midpoint
        vx = 0.5 * (vel[a, 0] + vel[b, 0]) - wind_el[e, 0]
        vy = 0.5 * (vel[a, 1] + vel[b, 1]) - wind_el[e, 1]
        vz = 0.5 * (vel[a, 2] + vel[b, 2]) - wind_el[e, 2]
        v2 = vx * vx + vy * vy + vz * vz
        fx = T * qx
        fy = T * qy
        fz = T * qz - 0.5 * me * g
        gx = -T * qx
        gy = -T * qy
        gz = -T * qz - 0.5 * me * g
        if v2 > 1e-24:
            inv_v = 1.0 / math.sqrt(v2)
            vq = vx * qx + vy * qy + vz * qz
            nx = vx - vq * qx
            ny = vy - vq * qy
            nz = vz - vq * qz
            vn = math.sqrt(nx * nx + ny * ny + nz * nz)
            fp, fq = loading(abs(vq) * inv_v, vn * inv_v)
            K = 0.5 * rho * E[e, E_CD] * E[e, E_D] * lu * v2
            dxn = 0.0
            dyn = 0.0
            dzn = 0.0
            if vn > 1e-12:
                s = -K * fp / vn
                dxn = s * nx
                dyn = s * ny
                dzn = s * nz
            sq = -K * fq * (1.0 if vq >= 0.0 else -1.0)
            ddx = 0.5 * (dxn + sq * qx)
            ddy = 0.5 * (dyn + sq * qy)
            ddz = 0.5 * (dzn + sq * qz)
            fx += ddx
            fy += ddy
            fz += ddz
            gx += ddx
            gy += ddy
            gz += ddz
        force[a, 0] += fx
        force[a, 1] += fy
        force[a, 2] += fz
        force[b, 0] += gx
        force[b, 1] += gy
        force[b, 2] += gz
    # platform: point mass, weight, sphere drag (eq. 3.22)
    p = int(C[C_PLAT])
    mp = C[C_MPLAT]
    mass[p] += mp
    force[p, 2] -= mp * g
    rvx = vel[p, 0] - wind_p[0]
    rvy = vel[p, 1] - wind_p[1]
    rvz = vel[p, 2] - wind_p[2]
    rv = math.sqrt(rvx * rvx + rvy * rvy + rvz * rvz)
    kd = 0.5 * rho * C[C_PDRAG] * rv
    force[p, 0] -= kd * rvx
    force[p, 1] -= kd * rvy
    force[p, 2] -= kd * rvz
    fnode = int(C[C_FNODE])
    if fnode >= 0:
        force[fnode, 0] += w_force[0]
        force[fnode, 1] += w_force[1]
        force[fnode, 2] += w_force[2]
    return n_slack


@njit(cache=True, fastmath=_FM, error_model="numpy")
def _element_tensions(x, u, udot, EI, E, C, P_aero, pos, vel, tension):
    """Tension [N] of every element (eq. 3.4, tension only) without the nodal forces;
    returns the count of slack elements. Used for the step outputs.

    The axial lines repeat those of :func:`node_forces` on purpose: factoring them into an
    inlined helper returning a tuple made the step loop 1.6× slower (measured)."""
    _kinematics(x, EI, C, P_aero, pos, vel)
    n_slack = 0
    for e in range(EI.shape[0]):
        a = EI[e, I_A]
        b = EI[e, I_B]
        w = EI[e, I_WINCH]
        lu = E[e, E_LU0]
        du = 0.0
        if w >= 0:
            lu += u[w]
            du = udot[w]
        dx = pos[b, 0] - pos[a, 0]
        dy = pos[b, 1] - pos[a, 1]
        dz = pos[b, 2] - pos[a, 2]
        l = math.sqrt(dx * dx + dy * dy + dz * dz)
        ldot = ((vel[b, 0] - vel[a, 0]) * dx + (vel[b, 1] - vel[a, 1]) * dy
                + (vel[b, 2] - vel[a, 2]) * dz) / l
        eps = (l - lu) / lu
        T = 0.0
        if eps > 0.0:
            T = E[e, E_EA] * eps + E[e, E_BL] * (ldot - (1.0 + eps) * du) / lu
            if T < 0.0:
                T = 0.0
        else:
            n_slack += 1
        tension[e] = T
    return n_slack


@njit(cache=True, fastmath=_FM, error_model="numpy")
def _reported_tensions(x, u, udot, EI, E, C, P_aero, els, nodes, pos, vel, tension, kin6):
    """Tension [N] (eq. 3.4) of the elements ``els`` only — the ones the step outputs
    report (top, bottom and leash elements) — with the kinematics of the free nodes
    ``nodes`` (their end nodes) and of the attachment point. The interpolated 1 ms rows of
    the ROS2 loop (:mod:`lar_sim_node.kernels.ros2`) use it: the element law of
    :func:`_element_tensions` at a fraction of its cost. ``kin6`` (6,) is work space for
    the attachment point (the kinematics are those of :func:`_kinematics`)."""
    nfree = int(C[C_NFREE])
    for ii in range(nodes.shape[0]):
        i = nodes[ii]
        vel[i, 0] = x[6 * i]
        pos[i, 0] = x[6 * i + 1]
        vel[i, 1] = x[6 * i + 2]
        pos[i, 1] = x[6 * i + 3]
        vel[i, 2] = x[6 * i + 4]
        pos[i, 2] = x[6 * i + 5]
    if C[C_HASBODY] > 0.5:
        att = int(C[C_ATTACH])
        ak.attachment_kinematics(x[6 * nfree:6 * nfree + 12], P_aero, kin6)
        for k in range(3):
            pos[att, k] = kin6[k]
            vel[att, k] = kin6[3 + k]
    for i in range(els.shape[0]):
        e = els[i]
        a = EI[e, I_A]
        b = EI[e, I_B]
        w = EI[e, I_WINCH]
        lu = E[e, E_LU0]
        du = 0.0
        if w >= 0:
            lu += u[w]
            du = udot[w]
        dx = pos[b, 0] - pos[a, 0]
        dy = pos[b, 1] - pos[a, 1]
        dz = pos[b, 2] - pos[a, 2]
        l = math.sqrt(dx * dx + dy * dy + dz * dz)
        ldot = ((vel[b, 0] - vel[a, 0]) * dx + (vel[b, 1] - vel[a, 1]) * dy
                + (vel[b, 2] - vel[a, 2]) * dz) / l
        eps = (l - lu) / lu
        T = 0.0
        if eps > 0.0:
            T = E[e, E_EA] * eps + E[e, E_BL] * (ldot - (1.0 + eps) * du) / lu
            if T < 0.0:
                T = 0.0
        tension[e] = T


@njit(cache=True, error_model="numpy")
def _strain_min(u, EI, E, pos):
    """Smallest element strain ε = (l − l_u)/l_u (eq. 3.5) at the positions ``pos``, and
    the count of slack elements (ε ≤ 0)."""
    lo = math.inf
    n_slack = 0
    for e in range(EI.shape[0]):
        a = EI[e, I_A]
        b = EI[e, I_B]
        w = EI[e, I_WINCH]
        lu = E[e, E_LU0] + (u[w] if w >= 0 else 0.0)
        dx = pos[b, 0] - pos[a, 0]
        dy = pos[b, 1] - pos[a, 1]
        dz = pos[b, 2] - pos[a, 2]
        eps = (math.sqrt(dx * dx + dy * dy + dz * dz) - lu) / lu
        lo = min(lo, eps)
        if eps <= 0.0:
            n_slack += 1
    return lo, n_slack


@njit(cache=True, error_model="numpy")
def _force_at(t, wt, wv, out):
    """Prescribed leash force w(t) [N]: linear interpolation in a (t, w) series, held
    constant outside it."""
    n = wt.shape[0]
    if n == 1 or t <= wt[0]:
        out[:] = wv[0]
        return
    if t >= wt[n - 1]:
        out[:] = wv[n - 1]
        return
    lo = 0
    hi = n - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if wt[mid] <= t:
            lo = mid
        else:
            hi = mid
    f = (t - wt[lo]) / (wt[hi] - wt[lo])
    for k in range(3):
        out[k] = wv[lo, k] + f * (wv[hi, k] - wv[lo, k])


@njit(cache=True, error_model="numpy")
def _rhs(t, x, u, udot, EI, E, C, wind_el, wind_p, wind_cm, wt, wv, P_aero, xdot, pos, vel,
         force, mass, tension, w_force):
    """Time derivative ``xdot`` of the state ``x`` (layout in the module docstring).

    ``u``/``udot`` are the winch payouts [m] and payout speeds [m/s] at time ``t`` [s].
    Returns the number of slack elements.
    """
    _force_at(t, wt, wv, w_force)
    n_slack = _node_forces(t, x, u, udot, EI, E, C, wind_el, wind_p, w_force, P_aero, pos,
                           vel, force, mass, tension)
    nfree = int(C[C_NFREE])
    for i in range(nfree):
        inv_m = 1.0 / mass[i]
        xdot[6 * i] = force[i, 0] * inv_m
        xdot[6 * i + 1] = x[6 * i]
        xdot[6 * i + 2] = force[i, 1] * inv_m
        xdot[6 * i + 3] = x[6 * i + 2]
        xdot[6 * i + 4] = force[i, 2] * inv_m
        xdot[6 * i + 5] = x[6 * i + 4]
    if C[C_HASBODY] > 0.5:
        att = int(C[C_ATTACH])
        F = np.empty(3)
        for k in range(3):
            F[k] = force[att, k]
        ak.body_rhs(t, x[6 * nfree:6 * nfree + 12], F, wind_cm, P_aero,
                    xdot[6 * nfree:6 * nfree + 12])
    return n_slack


@njit(cache=True, error_model="numpy")
def _sample_wind(W, t, x, EI, C, P_aero, pos, vel, pts, wind_pts):
    """Wind at element midpoints (rows 0..ne-1), the platform (ne) and the cm (ne+1)."""
    _kinematics(x, EI, C, P_aero, pos, vel)
    ne = EI.shape[0]
    for e in range(ne):
        a = EI[e, I_A]
        b = EI[e, I_B]
        for k in range(3):
            pts[e, k] = 0.5 * (pos[a, k] + pos[b, k])
    p = int(C[C_PLAT])
    for k in range(3):
        pts[ne, k] = pos[p, k]
    if C[C_HASBODY] > 0.5:
        nfree = int(C[C_NFREE])
        pts[ne + 1, 0] = x[6 * nfree + 1]
        pts[ne + 1, 1] = x[6 * nfree + 3]
        pts[ne + 1, 2] = x[6 * nfree + 5]
    else:
        pts[ne + 1, :] = pts[ne, :]
    sample_points(W, t, pts, wind_pts)


@njit(cache=True, error_model="numpy")
def _stage(x, k, c, xs):
    """RK4 stage state ``xs = x + c·k`` (c = h/2 or h [s], k a state derivative)."""
    for i in range(x.shape[0]):
        xs[i] = x[i] + c * k[i]


@njit(cache=True, error_model="numpy")
def _outputs(j, x, t, EI, C, P_aero, pos, vel, tension, wind_pts, n_slack, out_t, out_pp,
             out_pv, out_ap, out_av, out_eul, out_ttop, out_tbot, out_tleash, out_fleash,
             out_wind, out_slack, top_el, bot_el, leash_top_el, leash_bot_el):
    """Write row ``j`` of the step outputs (SI, world frame; see PlantOutputs) from the
    node kinematics and element tensions just computed at the end of the step."""
    ne = EI.shape[0]
    p = int(C[C_PLAT])
    out_t[j] = t
    for k in range(3):
        out_pp[j, k] = pos[p, k]
        out_pv[j, k] = vel[p, k]
        out_wind[j, k] = wind_pts[ne, k]
    nfree = int(C[C_NFREE])
    if C[C_HASBODY] > 0.5:
        b0 = 6 * nfree
        for k in range(3):
            out_av[j, k] = x[b0 + 2 * k]
            out_ap[j, k] = x[b0 + 2 * k + 1]
        out_eul[j, 0] = x[b0 + 7]
        out_eul[j, 1] = x[b0 + 9]
        out_eul[j, 2] = x[b0 + 11]
    elif C[C_TOP] >= 0:
        top = int(C[C_TOP])
        for k in range(3):
            out_ap[j, k] = pos[top, k]
            out_av[j, k] = vel[top, k]
            out_eul[j, k] = np.nan
    else:
        for k in range(3):
            out_ap[j, k] = np.nan
            out_av[j, k] = np.nan
            out_eul[j, k] = np.nan
    for i in range(top_el.shape[0]):
        out_ttop[j, i] = tension[top_el[i]]
        out_tbot[j, i] = tension[bot_el[i]]
    if leash_top_el >= 0:
        out_tleash[j] = tension[leash_top_el]
        e = leash_bot_el
        a = EI[e, I_A]
        b = EI[e, I_B]
        dx = pos[b, 0] - pos[a, 0]
        dy = pos[b, 1] - pos[a, 1]
        dz = pos[b, 2] - pos[a, 2]
        l = math.sqrt(dx * dx + dy * dy + dz * dz)
        T = tension[e]
        out_fleash[j, 0] = T * dx / l
        out_fleash[j, 1] = T * dy / l
        out_fleash[j, 2] = T * dz / l
    else:
        out_tleash[j] = np.nan
        for k in range(3):
            out_fleash[j, k] = np.nan
    out_slack[j] = n_slack


@njit(cache=True, error_model="numpy")
def _advance(x, t0, dt, n_sub_min, h_lambda, payout, prate, anchors, EI, E, C, W, wt, wv,
             P_aero, out_t, out_pp, out_pv, out_ap, out_av, out_eul, out_ttop, out_tbot,
             out_tleash, out_fleash, out_wind, out_slack, out_nsub, top_el, bot_el,
             leash_top_el, leash_bot_el):
    """Advance ``x`` (in place) by ``payout.shape[0]`` output steps of ``dt`` [s].

    Each output step takes ``n_sub`` classical RK4 sub-steps, at least ``n_sub_min`` and
    enough that ``h·|λ|max ≤ h_lambda`` for the Gershgorin bound of
    :func:`stability_bound` at that step's payout (so the result does not depend on how
    the steps are grouped into calls); the payout inside step
    ``k`` is ``payout[k] + prate[k]·(τ − t_k)`` (eq. 3.25). Wind is sampled at the start
    of each step and held. Outputs are sampled at the end of each step into the
    ``out_*`` arrays (see :class:`lar_sim_node.plant.PlantOutputs`); with a prescribed
    force at the top leash node, the "aerostat" outputs report that node.
    Returns ``-1`` on success or the index of the first step whose state is not finite
    (``x`` then holds that non-finite state).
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
    for i in range(nanch):
        for k in range(3):
            pos[nfree + i, k] = anchors[i, k]
    force = np.zeros((nn, 3))
    mass = np.zeros(nn)
    tension = np.zeros(ne)
    w_force = np.zeros(3)
    pts = np.zeros((ne + 2, 3))
    wind_pts = np.zeros((ne + 2, 3))
    wind_el = wind_pts[:ne]
    k1 = np.empty(n)
    k2 = np.empty(n)
    k3 = np.empty(n)
    k4 = np.empty(n)
    xs = np.empty(n)
    uu = np.empty(nt)
    base = np.zeros((3, nn))
    work = np.zeros((3, nn))
    lam_fixed = _bound_base(EI, E, C, 1e-6, base)
    for j in range(n_steps):
        tk = t0 + j * dt
        for i in range(nt):
            uu[i] = min(payout[j, i], payout[j, i] + prate[j, i] * dt)
        lam = _bound_update(EI, E, C, uu, 1e-6, base, work, lam_fixed)
        n_sub = max(n_sub_min, math.ceil(dt * lam / h_lambda))
        out_nsub[j] = n_sub
        h = dt / n_sub
        _sample_wind(W, tk, x, EI, C, P_aero, pos, vel, pts, wind_pts)
        wind_p = wind_pts[ne]
        wind_cm = wind_pts[ne + 1]
        rd = prate[j]
        for s in range(n_sub):
            ts = tk + s * h
            for i in range(nt):
                uu[i] = payout[j, i] + rd[i] * (s * h)
            _rhs(ts, x, uu, rd, EI, E, C, wind_el, wind_p, wind_cm, wt, wv, P_aero, k1,
                 pos, vel, force, mass, tension, w_force)
            _stage(x, k1, 0.5 * h, xs)
            for i in range(nt):
                uu[i] = payout[j, i] + rd[i] * (s * h + 0.5 * h)
            _rhs(ts + 0.5 * h, xs, uu, rd, EI, E, C, wind_el, wind_p, wind_cm, wt, wv,
                 P_aero, k2, pos, vel, force, mass, tension, w_force)
            _stage(x, k2, 0.5 * h, xs)
            _rhs(ts + 0.5 * h, xs, uu, rd, EI, E, C, wind_el, wind_p, wind_cm, wt, wv,
                 P_aero, k3, pos, vel, force, mass, tension, w_force)
            _stage(x, k3, h, xs)
            for i in range(nt):
                uu[i] = payout[j, i] + rd[i] * (s * h + h)
            _rhs(ts + h, xs, uu, rd, EI, E, C, wind_el, wind_p, wind_cm, wt, wv, P_aero, k4,
                 pos, vel, force, mass, tension, w_force)
            for i in range(n):
                x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
        # outputs at the end of the step (forces evaluated at the new state)
        for i in range(nt):
            uu[i] = payout[j, i] + rd[i] * dt
        n_slack = _element_tensions(x, uu, rd, EI, E, C, P_aero, pos, vel, tension)
        finite = True
        for i in range(n):
            if not math.isfinite(x[i]):
                finite = False
                break
        if not finite:
            return j
        _outputs(j, x, tk + dt, EI, C, P_aero, pos, vel, tension, wind_pts, n_slack, out_t,
                 out_pp, out_pv, out_ap, out_av, out_eul, out_ttop, out_tbot, out_tleash,
                 out_fleash, out_wind, out_slack, top_el, bot_el, leash_top_el, leash_bot_el)
    return -1


# --- entry points over the named records (lar_sim_node.kernels.records) ------------------
# Callers pass a few records; the compiled loop works on the arrays unpacked here once per
# call. Reading record fields inside the hot functions instead (one NamedTuple argument
# per record all the way down) made the right-hand side 16 % and the step loop 11 %
# slower (reference counting on every field read), so the positional implementations
# above stay as they were and these wrappers are the only code that reads records.


@njit(cache=True, error_model="numpy")
def node_forces(t, x, u, udot, st, held, sc):
    """Net force [N] and lumped mass [kg] of every node into ``sc.force``/``sc.mass``,
    element tensions [N] into ``sc.tension``; returns the count of slack elements.

    ``st`` is the :class:`~lar_sim_node.kernels.records.Structure`, ``held`` the
    :class:`~lar_sim_node.kernels.records.Held` inputs (its winds; the leash force
    applied is ``sc.w_force`` as set), ``sc`` the
    :class:`~lar_sim_node.kernels.records.Scratch` (see :func:`_node_forces`).
    """
    return _node_forces(t, x, u, udot, st.EI, st.E, st.C, held.wind_el, held.wind_p,
                        sc.w_force, st.P_aero, sc.pos, sc.vel, sc.force, sc.mass,
                        sc.tension)


@njit(cache=True, error_model="numpy")
def element_tensions(x, u, udot, st, sc):
    """Tension [N] of every element into ``sc.tension`` (eq. 3.4) without the nodal
    forces; returns the count of slack elements (see :func:`_element_tensions`)."""
    return _element_tensions(x, u, udot, st.EI, st.E, st.C, st.P_aero, sc.pos, sc.vel,
                             sc.tension)


@njit(cache=True, error_model="numpy")
def rhs(t, x, u, udot, st, held, sc, xdot):
    """Time derivative ``xdot`` of the state ``x`` (layout in the module docstring).

    Parameters
    ----------
    t : float [s]  Time (for the prescribed leash-force series).
    x : (n_state,)  State.
    u, udot : (n_tethers,) [m], [m/s]  Winch payouts and payout speeds at ``t``.
    st : Structure  The tethered structure.
    held : Held  Winds held at the samples, leash-force series.
    sc : Scratch  Work arrays (hold the node forces, masses and tensions on return).
    xdot : (n_state,)  Output.

    Returns
    -------
    int  The number of slack elements.
    """
    return _rhs(t, x, u, udot, st.EI, st.E, st.C, held.wind_el, held.wind_p, held.wind_cm,
                held.wt, held.wv, st.P_aero, xdot, sc.pos, sc.vel, sc.force, sc.mass,
                sc.tension, sc.w_force)


@njit(cache=True, error_model="numpy")
def advance(x, win, st, fo, out):
    """Advance ``x`` (in place) by the output steps of the window ``win``.

    Parameters
    ----------
    x : (n_state,)  State (layout in the module docstring), advanced in place.
    win : Window  ``t0`` [s], ``dt`` [s], ``n_sub_min``, ``h_lambda``, and ``payout`` [m]
        and ``prate`` [m/s] with one row per output step.
    st : Structure  The tethered structure.
    fo : Forcing  Wind field ``W``, prescribed leash-force series ``wt``, ``wv``.
    out : Outputs  Arrays the step outputs are written into, one row per step.

    Returns
    -------
    int  ``-1`` on success or the index of the first step whose state is not finite
        (``x`` then holds that non-finite state).

    Notes
    -----
    The step rule, the payout inside a step (eq. 3.25) and the held wind are those of
    :func:`_advance`.
    """
    return _advance(x, win.t0, win.dt, win.n_sub_min, win.h_lambda, win.payout, win.prate,
                    st.anchors, st.EI, st.E, st.C, fo.W, fo.wt, fo.wv, st.P_aero, out.t,
                    out.platform_position, out.platform_velocity, out.aerostat_position,
                    out.aerostat_velocity, out.aerostat_euler, out.tether_tension_top,
                    out.tether_tension_bottom, out.leash_tension, out.leash_force_platform,
                    out.wind_platform, out.slack, out.substeps, st.top_el, st.bot_el,
                    st.leash_top_el, st.leash_bot_el)


@njit(cache=True, error_model="numpy")
def stability_bound(EI, E, C, u, mass_floor):
    """Gershgorin bound on the fastest eigenvalue magnitude |λ| [1/s] of the tether
    nodes: per node, the 1-DOF damped oscillator with ``c = 2 Σ (b l)/l_u`` and
    ``k = 2 Σ EA/l_u`` over its elements and the node's lumped mass (within 3 % of the
    numerical Jacobian's spectral radius for the reference system, docs/integrator.md)."""
    nn = int(C[C_NFREE]) + int(C[C_NANCH]) + 1
    work = np.zeros((3, nn))
    return _stability_bound(EI, E, C, u, mass_floor, work)


@njit(cache=True, error_model="numpy")
def _node_lambda(c, k, m):
    """|λ|max of the 1-DOF oscillator m ẍ + c ẋ + k x = 0 [1/s]."""
    disc = c * c - 4.0 * m * k
    if disc > 0.0:
        return (c + math.sqrt(disc)) / (2.0 * m)
    return math.sqrt(k / m)


@njit(cache=True, error_model="numpy")
def _bound_base(EI, E, C, mass_floor, base):
    """Per-node sums (Σc, Σk, m) of every element but the winch (bottom) ones, and the
    bound over the free nodes they do not touch (it never changes with the payout)."""
    nfree = int(C[C_NFREE])
    base[:, :] = 0.0
    for e in range(EI.shape[0]):
        if EI[e, I_WINCH] >= 0:
            continue
        lu = E[e, E_LU0]
        for j in (EI[e, I_A], EI[e, I_B]):
            base[0, j] += E[e, E_BL] / lu
            base[1, j] += E[e, E_EA] / lu
            base[2, j] += 0.5 * E[e, E_MU] * lu
    base[2, int(C[C_PLAT])] += C[C_MPLAT]
    lam = 0.0
    for i in range(nfree):
        touched = False
        for e in range(EI.shape[0]):
            if EI[e, I_WINCH] >= 0 and (EI[e, I_A] == i or EI[e, I_B] == i):
                touched = True
        if not touched:
            lam = max(lam, _node_lambda(2.0 * base[0, i], 2.0 * base[1, i],
                                        max(base[2, i], mass_floor)))
    return lam


@njit(cache=True, error_model="numpy")
def _bound_update(EI, E, C, u, mass_floor, base, work, lam_fixed):
    """The Gershgorin bound of :func:`stability_bound` with only the winch elements
    recomputed (the per-step cost is three elements, not the whole table)."""
    nfree = int(C[C_NFREE])
    for e in range(EI.shape[0]):
        if EI[e, I_WINCH] >= 0:
            for j in (EI[e, I_A], EI[e, I_B]):
                work[0, j] = base[0, j]
                work[1, j] = base[1, j]
                work[2, j] = base[2, j]
    for e in range(EI.shape[0]):
        w = EI[e, I_WINCH]
        if w >= 0:
            lu = E[e, E_LU0] + u[w]
            for j in (EI[e, I_A], EI[e, I_B]):
                work[0, j] += E[e, E_BL] / lu
                work[1, j] += E[e, E_EA] / lu
                work[2, j] += 0.5 * E[e, E_MU] * lu
    lam = lam_fixed
    for e in range(EI.shape[0]):
        if EI[e, I_WINCH] >= 0:
            for j in (EI[e, I_A], EI[e, I_B]):
                if j < nfree:
                    lam = max(lam, _node_lambda(2.0 * work[0, j], 2.0 * work[1, j],
                                                max(work[2, j], mass_floor)))
    return lam


@njit(cache=True, error_model="numpy")
def _stability_bound(EI, E, C, u, mass_floor, work):
    nfree = int(C[C_NFREE])
    work[:, :] = 0.0
    csum = work[0]
    ksum = work[1]
    mass = work[2]
    for e in range(EI.shape[0]):
        a = EI[e, I_A]
        b = EI[e, I_B]
        lu = E[e, E_LU0]
        if EI[e, I_WINCH] >= 0:
            lu += u[EI[e, I_WINCH]]
        c = E[e, E_BL] / lu
        k = E[e, E_EA] / lu
        me = E[e, E_MU] * lu
        for j in (a, b):
            csum[j] += c
            ksum[j] += k
            mass[j] += 0.5 * me
    mass[int(C[C_PLAT])] += C[C_MPLAT]
    lam = 0.0
    for i in range(nfree):
        m = max(mass[i], mass_floor)
        c = 2.0 * csum[i]
        k = 2.0 * ksum[i]
        disc = c * c - 4.0 * m * k
        if disc > 0.0:
            li = (c + math.sqrt(disc)) / (2.0 * m)
        else:
            li = math.sqrt(k / m)
        lam = max(lam, li)
    return lam


pop_cache_dir()
