"""Compiled (numba) rigid-body kernels of the aerostat, called inside the plant's RK4 loop.

Everything here is ``@njit(cache=True)`` over plain float64 arrays. The NumPy reference
implementation of the same physics, the parameter packing and the trim live in
:mod:`lar_sim_node.model.aerostat`; the two agree to round-off (tests).

State block ``s12`` (12 floats, eq. 6.2 order for the translational part)
------------------------------------------------------------------------
``[ẋ, x, ẏ, y, ż, z]`` of the centre of mass in the world frame (X north, Y west, Z up)
[m/s, m], then ``[p, φ, q, θ, r, ψ]``: body rates about body X (forward), Y (port),
Z (up) [rad/s] interleaved with the Z-Y-X Euler angles roll, pitch, yaw [rad] (eq. 3.12).
Body → world rotation ``R = Rz(ψ) Ry(θ) Rx(φ)``, so that gravity in body axes is
``W (sin θ, −sin φ cos θ, −cos φ cos θ)`` as in eq. 3.10.

Parameter vector ``P`` (built by :func:`lar_sim_node.model.aerostat.pack_params`)
--------------------------------------------------------------------------
Positions are body-frame vectors from the centre of mass [m]. The index constants live in
:mod:`lar_sim_node.model.layout`; ``P[P_MODEL]`` is 1 (streamlined BOB, section 3.3) or 2
(sphere, section 4.3.2).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from lar_sim_node.kernels.jitcache import pop_cache_dir, push_cache_dir
from lar_sim_node.model import layout
from lar_sim_node.model.layout import (
    F_AREA,
    F_ASTALL,
    F_CD0,
    F_CLA,
    F_KIND,
    F_NRM,
    F_POS,
    FIN_STRIDE,
    MODEL_SPHERE,
    P_ACC_CDA,
    P_CD0,
    P_CDC,
    P_ETA,
    P_FB,
    P_FIN0,
    P_G,
    P_I,
    P_I1,
    P_I3,
    P_IINV,
    P_J1,
    P_J2,
    P_K1,
    P_K3,
    P_MASS,
    P_MODEL,
    P_MU_AIR,
    P_MX,
    P_MY,
    P_MZ,
    P_NFIN,
    P_RA,
    P_RB,
    P_RE_SUB,
    P_RE_SUP,
    P_RHO,
    P_RNOSE,
    P_SH,
    P_SPH_AREA,
    P_SPH_CD_SUB,
    P_SPH_CD_SUP,
    P_SPH_D,
    P_VS_CY,
    P_VS_FREQ,
    P_VS_PHASE,
)

__all__ = ["attachment_kinematics", "body_forces", "body_rhs"]

#: every file whose compiled code this module depends on: numba freezes the layout's indices
#: into the code (see lar_sim_node.kernels.jitcache)
KERNEL_SOURCES = (__file__, layout.__file__)
push_cache_dir(KERNEL_SOURCES)


@njit(cache=True, inline="always")
def _rot(phi, theta, psi):
    """Body → world rotation Rz(ψ) Ry(θ) Rx(φ) as 9 scalars, row-major."""
    cf, sf = math.cos(phi), math.sin(phi)
    ct, st = math.cos(theta), math.sin(theta)
    cp, sp = math.cos(psi), math.sin(psi)
    return (cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf,
            sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf,
            -st, ct * sf, ct * cf)


@njit(cache=True)
def rotation(phi: float, theta: float, psi: float, R: np.ndarray) -> None:
    """Fill ``R`` (3, 3) with the body → world rotation Rz(ψ) Ry(θ) Rx(φ)."""
    r = _rot(phi, theta, psi)
    for i in range(3):
        for j in range(3):
            R[i, j] = r[3 * i + j]


@njit(cache=True, inline="always")
def _cross(a0, a1, a2, b0, b1, b2):
    return a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0


@njit(cache=True)
def _hull(P, u, v, w):
    """Hull lift, drag and nose moment, eqs. 3.13–3.14: (F, M about the cm), body frame.

    ``(u, v, w)`` is the body's velocity relative to the air at the cm (body axes). Drag
    acts at the nose against the velocity; the lift, normal to the velocity in the plane
    of the hull axis and the velocity, acts on the axis at ``x_L = M_nose / L_h`` ahead of
    the nose (section 3.3.2), written as lift at the nose plus the couple that placement
    adds (identical for L_h ≠ 0, continuous where L_h changes sign beyond α = 90°).
    """
    V2 = u * u + v * v + w * w
    if V2 <= 0.0:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    V = math.sqrt(V2)
    vc = math.sqrt(v * v + w * w)
    # total angle of attack α ∈ [0, π] via its sine and cosine (no trig calls)
    sa, ca = vc / V, u / V
    q0 = 0.5 * P[P_RHO] * V2
    kk = (P[P_K3] - P[P_K1]) * P[P_ETA]
    s2a = 2.0 * sa * ca
    ch, sh = math.sqrt(max(0.5 * (1.0 + ca), 0.0)), math.sqrt(max(0.5 * (1.0 - ca), 0.0))
    L = q0 * (kk * P[P_I1] * s2a * ch + P[P_CDC] * P[P_J1] * sa * abs(sa))
    D = q0 * (P[P_CD0] * P[P_SH] * ca * ca - kk * P[P_I1] * s2a * sh)
    Mn = -q0 * (kk * P[P_I3] * s2a * ch + P[P_CDC] * P[P_J2] * sa * abs(sa))
    nx, ny, nz = P[P_RNOSE], P[P_RNOSE + 1], P[P_RNOSE + 2]
    # drag at the nose, along −V̂
    dx, dy, dz = -D * u / V, -D * v / V, -D * w / V
    mx, my, mz = _cross(nx, ny, nz, dx, dy, dz)
    if vc <= 1e-12 * V:
        return dx, dy, dz, mx, my, mz
    cy, cz = v / vc, w / vc  # crossflow unit vector (0, cy, cz)
    # lift direction l̂ = sin α e_x − cos α ĉ (normal to V, against the crossflow)
    lx, ly, lz = L * sa, -L * ca * cy, -L * ca * cz
    # lift on the axis x_L = M_nose/L_h ahead of the nose == lift at the nose plus the
    # couple (x_L e_x) × L l̂ = −M_nose cos α (e_x × ĉ); this form has no 1/L_h
    m2x, m2y, m2z = _cross(nx, ny, nz, lx, ly, lz)
    return (dx + lx, dy + ly, dz + lz, mx + m2x, my + m2y + Mn * ca * cz,
            mz + m2z - Mn * ca * cy)


@njit(cache=True, inline="always")
def _fin_alpha_eff(vn, va, a_s):
    """Effective angle C_L/C_Lα [rad] of a fin: α = atan(v_n/v_a) (reversed flow is seen
    from the trailing edge), linear up to the stall angle ``a_s``, then falling linearly to
    zero at 90° (a flat plate carries no lift broadside), so C_L is continuous."""
    if va != 0.0:
        a = math.atan(vn / va)
    else:
        a = 0.5 * math.pi if vn > 0.0 else -0.5 * math.pi
    aa = abs(a)
    if aa <= a_s:
        return a
    e = a_s * (0.5 * math.pi - aa) / (0.5 * math.pi - a_s)
    return e if a > 0.0 else -e


@njit(cache=True)
def _fins(P, u, v, w, p, q, r):
    """Tail-fin forces, eqs. 3.15–3.17, each fin at its own local velocity V + ω × r_f:
    (F, M about the cm), body frame."""
    Fx = Fy = Fz = Mx = My = Mz = 0.0
    nf = int(P[P_NFIN])
    for i in range(nf):
        b = P_FIN0 + i * FIN_STRIDE
        rx, ry, rz = P[b + F_POS], P[b + F_POS + 1], P[b + F_POS + 2]
        vx = u + (q * rz - r * ry)
        vy = v + (r * rx - p * rz)
        vz = w + (p * ry - q * rx)
        nx, ny, nz = P[b + F_NRM], P[b + F_NRM + 1], P[b + F_NRM + 2]
        vn = vx * nx + vy * ny + vz * nz
        va = vx  # chordwise component (fins are parallel to the hull axis)
        V2 = va * va + vn * vn
        if V2 <= 0.0:
            continue
        Vi = math.sqrt(V2)
        CL = P[b + F_CLA] * _fin_alpha_eff(vn, va, P[b + F_ASTALL])
        CD = P[b + F_CD0] + P[b + F_KIND] * CL * CL
        qA = 0.5 * P[P_RHO] * V2 * P[b + F_AREA]
        # in-plane unit vectors: ê = (va e_x + vn n)/Vi, l̂ = (vn e_x − va n)/Vi
        Lm = qA * CL / Vi
        Dm = qA * CD / Vi
        fn = -Lm * va - Dm * vn
        fx, fy, fz = Lm * vn - Dm * va + fn * nx, fn * ny, fn * nz
        mx, my, mz = _cross(rx, ry, rz, fx, fy, fz)
        Fx += fx
        Fy += fy
        Fz += fz
        Mx += mx
        My += my
        Mz += mz
    return Fx, Fy, Fz, Mx, My, Mz


@njit(cache=True)
def _sphere(t, P, vx, vy, vz):
    """Sphere drag with the tethered-sphere C_D(Re) and the vortex-shedding force
    (section 4.3.2), world frame."""
    V2 = vx * vx + vy * vy + vz * vz
    if V2 <= 0.0:
        return 0.0, 0.0, 0.0
    V = math.sqrt(V2)
    Re = P[P_RHO] * V * P[P_SPH_D] / P[P_MU_AIR]
    if Re <= P[P_RE_SUB]:
        CD = P[P_SPH_CD_SUB]
    elif Re >= P[P_RE_SUP]:
        CD = P[P_SPH_CD_SUP]
    else:
        s = (Re - P[P_RE_SUB]) / (P[P_RE_SUP] - P[P_RE_SUB])
        CD = P[P_SPH_CD_SUB] + s * (P[P_SPH_CD_SUP] - P[P_SPH_CD_SUB])
    qA = 0.5 * P[P_RHO] * V2 * P[P_SPH_AREA]
    c = qA * CD / V
    Fx, Fy, Fz = -c * vx, -c * vy, -c * vz
    vh = math.sqrt(vx * vx + vy * vy)
    if P[P_VS_CY] != 0.0 and vh > 1e-9:
        # horizontal unit vector transverse to the relative wind: ẑ × (−v_h)/|v_h|
        f = P[P_VS_CY] * qA * math.sin(2.0 * math.pi * P[P_VS_FREQ] * t + P[P_VS_PHASE])
        Fx += f * vy / vh
        Fy -= f * vx / vh
    return Fx, Fy, Fz


@njit(cache=True)
def _forces(t, s12, F_leash, wind_cm, P):
    """(R as 9 scalars, F_body 3, M_body about the cm 3): the sum of gravity, buoyancy,
    leash and aerodynamics."""
    R = _rot(s12[7], s12[9], s12[11])
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = R
    wx, wy, wz = s12[0] - wind_cm[0], s12[2] - wind_cm[1], s12[4] - wind_cm[2]
    # gravity at the cm, buoyancy at the cb: world (0, 0, −mg) and (0, 0, F_B)
    W, B = P[P_MASS] * P[P_G], P[P_FB]
    Fx, Fy, Fz = (B - W) * r20, (B - W) * r21, (B - W) * r22
    Mx, My, Mz = _cross(P[P_RB], P[P_RB + 1], P[P_RB + 2], B * r20, B * r21, B * r22)
    # leash at the attachment point
    l0 = r00 * F_leash[0] + r10 * F_leash[1] + r20 * F_leash[2]
    l1 = r01 * F_leash[0] + r11 * F_leash[1] + r21 * F_leash[2]
    l2 = r02 * F_leash[0] + r12 * F_leash[1] + r22 * F_leash[2]
    ax, ay, az = _cross(P[P_RA], P[P_RA + 1], P[P_RA + 2], l0, l1, l2)
    Fx, Fy, Fz = Fx + l0, Fy + l1, Fz + l2
    Mx, My, Mz = Mx + ax, My + ay, Mz + az
    if int(P[P_MODEL]) == MODEL_SPHERE:
        g0, g1, g2 = _sphere(t, P, wx, wy, wz)
        Fx += r00 * g0 + r10 * g1 + r20 * g2
        Fy += r01 * g0 + r11 * g1 + r21 * g2
        Fz += r02 * g0 + r12 * g1 + r22 * g2
        return R, Fx, Fy, Fz, Mx, My, Mz
    u = r00 * wx + r10 * wy + r20 * wz
    v = r01 * wx + r11 * wy + r21 * wz
    w = r02 * wx + r12 * wy + r22 * wz
    h = _hull(P, u, v, w)
    f = _fins(P, u, v, w, s12[6], s12[8], s12[10])
    V = math.sqrt(u * u + v * v + w * w)
    c = 0.5 * P[P_RHO] * P[P_ACC_CDA] * V  # accessory drag at the cm, eq. 3.19
    Fx += h[0] + f[0] - c * u
    Fy += h[1] + f[1] - c * v
    Fz += h[2] + f[2] - c * w
    return R, Fx, Fy, Fz, Mx + h[3] + f[3], My + h[4] + f[4], Mz + h[5] + f[5]


@njit(cache=True)
def body_forces(t, s12, F_leash, wind_cm, P, R, Fb, Mb):
    """Net external force ``Fb`` and moment ``Mb`` about the cm, body frame [N, N m].

    Sums gravity, buoyancy (at its centre), the leash force at the attachment point and
    the aerodynamics (eqs. 3.10–3.11, 3.13–3.19; or section 4.3.2 for the sphere). ``R``
    (3, 3) receives the body → world rotation.
    """
    r, Fx, Fy, Fz, Mx, My, Mz = _forces(t, s12, F_leash, wind_cm, P)
    for i in range(3):
        for j in range(3):
            R[i, j] = r[3 * i + j]
    Fb[0], Fb[1], Fb[2] = Fx, Fy, Fz
    Mb[0], Mb[1], Mb[2] = Mx, My, Mz


@njit(cache=True)
def attachment_kinematics(s12, P, out6):
    """World position ``out6[0:3]`` [m] and velocity ``out6[3:6]`` [m/s] of the leash
    attachment point (harness confluence point) for the body state ``s12``."""
    R = _rot(s12[7], s12[9], s12[11])
    ax, ay, az = P[P_RA], P[P_RA + 1], P[P_RA + 2]
    wx, wy, wz = _cross(s12[6], s12[8], s12[10], ax, ay, az)  # ω × r_a (body)
    for k in range(3):
        out6[k] = s12[2 * k + 1] + R[3 * k] * ax + R[3 * k + 1] * ay + R[3 * k + 2] * az
        out6[3 + k] = s12[2 * k] + R[3 * k] * wx + R[3 * k + 1] * wy + R[3 * k + 2] * wz


@njit(cache=True)
def body_rhs(t, s12, F_leash, wind_cm, P, out12):
    """Time derivative of ``s12`` (eqs. 3.9–3.12).

    Parameters
    ----------
    t : float  Time [s] (vortex-shedding phase of the sphere).
    s12 : (12,)  Body state (module docstring).
    F_leash : (3,)  World-frame force of the leash ON the aerostat at the attachment [N].
    wind_cm : (3,)  Wind velocity at the centre of mass, world frame [m/s].
    P : (P_SIZE,)  Packed parameters.
    out12 : (12,)  Receives ``[ẍ, ẋ, ÿ, ẏ, z̈, ż, ṗ, φ̇, q̇, θ̇, ṙ, ψ̇]``.

    Notes
    -----
    Translation: the inertial acceleration in body axes is ``F_A / m_i`` per axis (eq.
    3.10, diagonal mass matrix with added mass, eq. 3.20), rotated to the world frame.
    Rotation: ``I ω̇ = M − ω × I ω`` with the full tensor including I_xz (eq. 3.11),
    Euler-angle rates from eq. 3.12. The sphere has no rotational dynamics: its six
    rotational derivatives are zero.
    """
    R, Fx, Fy, Fz, M0, M1, M2 = _forces(t, s12, F_leash, wind_cm, P)
    a0 = Fx / P[P_MX]
    a1 = Fy / P[P_MY]
    a2 = Fz / P[P_MZ]
    for k in range(3):
        out12[2 * k] = R[3 * k] * a0 + R[3 * k + 1] * a1 + R[3 * k + 2] * a2
        out12[2 * k + 1] = s12[2 * k]
    if int(P[P_MODEL]) == MODEL_SPHERE:
        for k in range(6, 12):
            out12[k] = 0.0
        return
    p, q, r = s12[6], s12[8], s12[10]
    Iw0 = P[P_I] * p + P[P_I + 1] * q + P[P_I + 2] * r
    Iw1 = P[P_I + 3] * p + P[P_I + 4] * q + P[P_I + 5] * r
    Iw2 = P[P_I + 6] * p + P[P_I + 7] * q + P[P_I + 8] * r
    m0 = M0 - (q * Iw2 - r * Iw1)
    m1 = M1 - (r * Iw0 - p * Iw2)
    m2 = M2 - (p * Iw1 - q * Iw0)
    out12[6] = P[P_IINV] * m0 + P[P_IINV + 1] * m1 + P[P_IINV + 2] * m2
    out12[8] = P[P_IINV + 3] * m0 + P[P_IINV + 4] * m1 + P[P_IINV + 5] * m2
    out12[10] = P[P_IINV + 6] * m0 + P[P_IINV + 7] * m1 + P[P_IINV + 8] * m2
    # eq. 3.12 with sin/cos recovered from R: R[2,1] = cθ sφ, R[2,2] = cθ cφ, R[2,0] = −sθ
    ct = math.sqrt(R[7] * R[7] + R[8] * R[8])
    sf, cf = R[7] / ct, R[8] / ct
    tt = -R[6] / ct
    out12[7] = p + sf * tt * q + cf * tt * r
    out12[9] = cf * q - sf * r
    out12[11] = (sf * q + cf * r) / ct


pop_cache_dir()
