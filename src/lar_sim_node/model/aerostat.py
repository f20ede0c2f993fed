"""The aerostat: parameter packing, added mass, NumPy reference physics and static trim.

Two models (section 3.3 and section 4.3.2):

* **streamlined** (BOB): a rigid body, eqs. 3.8–3.12, with component-breakdown
  aerodynamics — hull lift/drag/nose moment (eqs. 3.13–3.14, Jones and DeLaurier), the
  three fins of the inverted-Y tail (eqs. 3.15–3.18) at their own local velocities,
  accessory-cable drag (eq. 3.19) — and the added mass and inertia of eqs. 3.20–3.21
  computed from the air ellipsoid matching the hull.
* **sphere**: translation only, drag with the tethered-sphere C_D(Re) and a transverse
  vortex-shedding force; its rotational states stay constant.

The plant's compiled loop calls :mod:`lar_sim_node.kernels.aerostat` with the vector built
by :func:`pack_params`; this module repeats the same physics in plain NumPy
(:func:`body_rhs_reference`) as the readable reference the kernels are tested against, and
solves the static trim (:func:`aerostat_trim`) used by the static solver.

Frames: world X north, Y west, Z up; body X forward, Y port, Z up, origin at the centre of
mass. ``config/aerostats.yaml`` gives positions in a *hull frame* (origin at the nose on
the axis, same axes); :func:`pack_params` moves them to the cm.

Notes on the thesis' equations
------------------------------
* Eq. 3.11's yaw buoyancy term reads ``−x_b F_b sin φ cos θ``; the cross product
  ``r_b × F_B`` (which the roll and pitch terms follow) gives ``+x_b F_b sin φ cos θ``.
  We use the cross product for every component.
* Eq. 3.10 is used as written, ``F_A = m (V̇ + ω × V)`` with the diagonal mass matrix
  (eq. 3.20): the inertial acceleration in body axes is ``F_i / m_i``. The Munk moment is
  part of the hull aerodynamics (eq. 3.13) and is not added again.
* Table 3.2's added masses are reproduced by ρ = 0.9977 kg/m³; its added inertia needs
  k_I = 0.437, not Lamb's 0.327 for the hull's fineness (see :func:`added_mass` and
  ``docs/validation.md``).
* Fin C_D0 = 0.098 (Table 3.3, eq. 3.18) is applied to the planform area as eq. 3.15
  says, although Hoerner's formula refers to the frontal area (a factor c/t = 3.9).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from scipy.optimize import least_squares

from lar_sim_node.errors import LarConfigError, StaticSolveError
from lar_sim_node.model import layout
from lar_sim_node.model.scenario import AerostatModel

if TYPE_CHECKING:
    from collections.abc import Callable, Mapping

    from lar_sim_node.model.environment import Environment
    from lar_sim_node.model.scenario import AerostatParams

__all__ = [
    "AddedMass",
    "Trim",
    "accessory_drag",
    "added_mass",
    "aerostat_trim",
    "body_forces_reference",
    "body_rhs_reference",
    "fin_forces",
    "hull_forces",
    "lamb_coefficients",
    "pack_params",
    "rotation_matrix",
    "set_vortex_shedding",
    "sphere_forces",
]

#: dynamic viscosity of air [Pa s] (20 °C); used only for the sphere's Reynolds number
MU_AIR_DEFAULT = 1.81e-5
#: fin stall angle [rad]: C_L = C_Lα α up to it, then down to 0 at 90° (estimate, not thesis)
FIN_ALPHA_STALL_DEFAULT = math.radians(25.0)
#: inverted-Y tail: fin roll angles relative to fin 1 (fin 1 up, fins 2/3 at ±120°)
FIN_ROLLS = (0.0, 2.0 * math.pi / 3.0, -2.0 * math.pi / 3.0)
#: vortex-shedding law (section 4.3.2, see :func:`set_vortex_shedding`)
VS_AMPLITUDE_RATIO = 0.5  # A/D at and below VS_KNEE_SPEED (Govardhan and Williamson) [-]
VS_KNEE_SPEED = 5.0  # above it the amplitude grows ∝ U (Coulombe-Pontbriand) [m/s]
VS_FREQ_SLOPE = 0.015  # f/f_n = 1 + slope·(U* − 5), U* = U/(f_n D) (G. & W.) [-]
VS_REFERENCE_LEASH = 160.0  # pendulum length for f_n: the leash (section 2.8.2) [m]
#: below this horizontal wind [m/s] the trim holds the weather-vane yaw instead of solving it
YAW_FREE_WIND = 0.05


# ----------------------------------------------------------------------------------------
# added mass (eqs. 3.20–3.21)
# ----------------------------------------------------------------------------------------
def lamb_coefficients(fineness: float) -> tuple[float, float, float]:
    """Lamb's added-mass coefficients of a prolate spheroid.

    Parameters
    ----------
    fineness : float  Length / diameter a/b ≥ 1 [-].

    Returns
    -------
    k1, k2, k_prime : float
        Axial, lateral and rotational (about a transverse axis) coefficients [-].

    Notes
    -----
    Closed forms with the eccentricity e and Lamb's α0, β0; a sphere gives (½, ½, 0).
    """
    if fineness < 1.0:
        raise LarConfigError(f"aerostat: fineness ratio must be >= 1, got {fineness}")
    if fineness - 1.0 < 1e-9:
        return 0.5, 0.5, 0.0
    e = math.sqrt(1.0 - 1.0 / fineness**2)
    lg = math.log((1.0 + e) / (1.0 - e))
    a0 = 2.0 * (1.0 - e**2) / e**3 * (0.5 * lg - e)
    b0 = 1.0 / e**2 - (1.0 - e**2) / (2.0 * e**3) * lg
    k1 = a0 / (2.0 - a0)
    k2 = b0 / (2.0 - b0)
    kp = e**4 * (b0 - a0) / ((2.0 - e**2) * (2.0 * e**2 - (2.0 - e**2) * (b0 - a0)))
    return k1, k2, kp


@dataclass(frozen=True)
class AddedMass:
    """Added mass and added moments of inertia (Table 3.2).

    Attributes
    ----------
    m_ax, m_ay, m_az : float  Added masses [kg].
    I_axx, I_ayy, I_azz : float  Added moments of inertia [kg m²].
    m_air : float  Mass of the air ellipsoid m* [kg].
    I_air : float  Its moment of inertia about a transverse axis I* [kg m²].
    k_I : float  Rotational coefficient used [-].
    """

    m_ax: float
    m_ay: float
    m_az: float
    I_axx: float
    I_ayy: float
    I_azz: float
    m_air: float
    I_air: float
    k_I: float


def added_mass(length: float, diameter: float, rho: float, k1: float, k3: float,
               k_I: float | None = None) -> AddedMass:
    """Added mass and inertia of an aerostat from its air ellipsoid (eqs. 3.20–3.21).

    .. math:: m_a = k_m m^*, \\quad I_a = k_I I^*, \\quad
              m^* = \\rho \\tfrac{\\pi}{6} L D^2, \\quad I^* = m^* (L^2/4 + D^2/4)/5

    Parameters
    ----------
    length, diameter : float  Hull length and maximum diameter [m].
    rho : float  Air density [kg/m³].
    k1, k3 : float  Axial and lateral added-mass coefficients [-] (Table 3.3).
    k_I : float or None  Rotational coefficient [-]; None = Lamb's k' for the spheroid
        with the same fineness ratio L/D (the thesis gives no value).

    Returns
    -------
    AddedMass

    Notes
    -----
    x uses k_m = k1 and y, z use k_m = k3 (section 3.3.3); the roll added inertia of a
    body of revolution is zero (Table 3.2).
    """
    if length <= 0.0 or diameter <= 0.0:
        raise LarConfigError(f"aerostat: length and diameter must be > 0 m, got {length}, "
                             f"{diameter}")
    a, b = 0.5 * length, 0.5 * diameter
    m_air = rho * 4.0 / 3.0 * math.pi * a * b * b
    I_air = m_air * (a * a + b * b) / 5.0
    kI = lamb_coefficients(max(a / b, 1.0))[2] if k_I is None else k_I
    return AddedMass(k1 * m_air, k3 * m_air, k3 * m_air, 0.0, kI * I_air, kI * I_air,
                     m_air, I_air, kI)


# ----------------------------------------------------------------------------------------
# parameter packing
# ----------------------------------------------------------------------------------------
def _getter(aero: AerostatParams) -> Callable[..., float]:
    """``get(key, default=None)``: a float of ``aero.extra`` (``*_rad`` also from ``*_deg``);
    a missing key without default raises :class:`LarConfigError`."""
    ex: Mapping[str, object] = aero.extra

    def get(key: str, default: float | None = None) -> float:
        val = ex.get(key)
        if val is None and key.endswith("_rad"):
            deg = ex.get(key[:-4] + "_deg")
            if deg is not None:
                return math.radians(float(deg))  # type: ignore[arg-type]
        if val is None:
            if default is None:
                raise LarConfigError(f"aerostat {aero.name}: missing key '{key}' "
                                     f"(config/aerostats.yaml)")
            return default
        return float(val)  # type: ignore[arg-type]

    return get


def pack_params(aero: AerostatParams, env: Environment, cable_cd: float) -> np.ndarray:
    """Pack an aerostat's parameters into the float64 vector the kernels read.

    Parameters
    ----------
    aero : AerostatParams  Streamlined or sphere aerostat (``extra`` holds every key of
        ``config/aerostats.yaml``, SI).
    env : Environment  g [m/s²] and ρ_air [kg/m³].
    cable_cd : float  Normal drag coefficient C_d of the cables (eq. 3.1) [-], used by the
        accessory drag (eq. 3.19) and the tail-line increment of the fin drag.

    Returns
    -------
    P : np.ndarray  Shape (``layout.P_SIZE``,); layout in :mod:`lar_sim_node.model.layout`.

    Raises
    ------
    LarConfigError  Prescribed model, or a required key is missing.

    Notes
    -----
    Buoyancy is ``F_B = net_lift + m g`` so a scenario's net lift (Table 4.1) sets it.
    The tail lines (Table 3.1) add ``μ_fh A_tl C_d / (3 A_f)`` to each fin's C_D0
    (section 3.3.2 says only "an appropriate increase"); the other accessory lines give
    the drag area ``μ_fh A_fh C_d`` applied at the cm (eq. 3.19).
    """
    if aero.model is AerostatModel.PRESCRIBED:
        raise LarConfigError(f"aerostat {aero.name}: the prescribed model has no body "
                             f"parameters")
    get = _getter(aero)
    P = np.zeros(layout.P_SIZE)
    P[layout.P_G], P[layout.P_RHO] = env.g, env.rho_air
    m = aero.total_mass
    P[layout.P_MASS], P[layout.P_FB] = m, aero.net_lift + m * env.g
    if aero.model is AerostatModel.SPHERE:
        _pack_sphere(P, aero, env, get)
        return P
    P[layout.P_MODEL] = layout.MODEL_STREAMLINED
    L, D = get("length_m"), get("diameter_m")
    k1, k3 = get("k1"), get("k3")
    am = added_mass(L, D, env.rho_air, k1, k3, aero.extra.get("kI"))  # type: ignore[arg-type]
    P[layout.P_MX], P[layout.P_MY], P[layout.P_MZ] = m + am.m_ax, m + am.m_ay, m + am.m_az
    Ixz = get("Ixz_kg_m2")
    Icm = np.array([[get("Ixx_kg_m2") + am.I_axx, 0.0, -Ixz],
                    [0.0, get("Iyy_kg_m2") + am.I_ayy, 0.0],
                    [-Ixz, 0.0, get("Izz_kg_m2") + am.I_azz]])
    P[layout.P_I:layout.P_I + 9] = Icm.ravel()
    P[layout.P_IINV:layout.P_IINV + 9] = np.linalg.inv(Icm).ravel()
    cm = np.array([get("cm_x_m"), 0.0, get("cm_z_m")])
    P[layout.P_RB:layout.P_RB + 3] = np.array([get("cb_x_m"), 0.0, get("cb_z_m")]) - cm
    P[layout.P_RA:layout.P_RA + 3] = np.array([get("confluence_x_m"), 0.0,
                                       get("confluence_z_m")]) - cm
    P[layout.P_RNOSE:layout.P_RNOSE + 3] = -cm
    for idx, key in ((layout.P_K1, "k1"), (layout.P_K3, "k3"), (layout.P_ETA, "eta_k"),
                     (layout.P_CDC, "Cdc_h"), (layout.P_CD0, "Cd_h0"), (layout.P_SH, "S_h_m2"),
                     (layout.P_I1, "I1_m2"), (layout.P_I3, "I3_m3"), (layout.P_J1, "J1_m2"),
                     (layout.P_J2, "J2_m3")):
        P[idx] = get(key)
    mu = get("accessory_efficiency")
    P[layout.P_ACC_CDA] = mu * get("accessory_area_m2") * cable_cd
    _pack_fins(P, cm, get, mu, cable_cd)
    return P


def _pack_fins(P: np.ndarray, cm: np.ndarray, get: Callable[..., float], mu: float,
               cable_cd: float) -> None:
    """Three fins of the inverted-Y tail: aerodynamic centres and plane normals."""
    A_f = get("fin_area_m2")
    dCD0 = mu * get("tail_lines_area_m2", 0.0) * cable_cd / (len(FIN_ROLLS) * A_f)
    roll0, x_ac, rad = get("fin_roll_rad", 0.0), get("fin_ac_x_m"), get("fin_ac_radius_m")
    P[layout.P_NFIN] = len(FIN_ROLLS)
    for i, dr in enumerate(FIN_ROLLS):
        phi = roll0 + dr
        span = np.array([0.0, -math.sin(phi), math.cos(phi)])  # fin 1 (φ = 0) points up
        b = layout.P_FIN0 + i * layout.FIN_STRIDE
        P[b + layout.F_POS:b + layout.F_POS + 3] = np.array([x_ac, 0.0, 0.0]) + rad * span - cm
        P[b + layout.F_NRM:b + layout.F_NRM + 3] = np.array([0.0, -span[2], span[1]])  # e_x × span
        P[b + layout.F_AREA] = A_f
        P[b + layout.F_CLA] = get("fin_CL_alpha")
        P[b + layout.F_CD0] = get("fin_CD0") + dCD0
        P[b + layout.F_KIND] = 1.0 / (math.pi * get("fin_aspect_ratio") * get("fin_oswald_e"))
        P[b + layout.F_ASTALL] = get("fin_alpha_stall_rad", FIN_ALPHA_STALL_DEFAULT)


def _pack_sphere(P: np.ndarray, aero: AerostatParams, env: Environment,
                 get: Callable[..., float]) -> None:
    """Sphere: isotropic added mass ½ ρ V, drag table, attachment at the bottom."""
    P[layout.P_MODEL] = layout.MODEL_SPHERE
    D = get("diameter_m")
    m_a = get("k1", 0.5) * env.rho_air * math.pi / 6.0 * D**3
    P[layout.P_MX] = P[layout.P_MY] = P[layout.P_MZ] = aero.total_mass + m_a
    P[layout.P_I:layout.P_I + 9] = np.eye(3).ravel()  # unused: no rotational dynamics
    P[layout.P_IINV:layout.P_IINV + 9] = np.eye(3).ravel()
    P[layout.P_RA:layout.P_RA + 3] = [0.0, 0.0, -0.5 * D]
    P[layout.P_RNOSE] = 0.5 * D
    P[layout.P_SPH_D], P[layout.P_SPH_AREA] = D, math.pi * D * D / 4.0
    cd = get("drag_coefficient", 0.55)
    P[layout.P_SPH_CD_SUB] = get("cd_subcritical", cd)
    P[layout.P_SPH_CD_SUP] = get("cd_supercritical", cd)
    P[layout.P_RE_SUB] = get("re_subcritical", 2.0e5)
    P[layout.P_RE_SUP] = get("re_supercritical", 3.5e5)
    P[layout.P_MU_AIR] = float(getattr(env, "mu_air", MU_AIR_DEFAULT))
    set_vortex_shedding(P, VS_KNEE_SPEED)


def set_vortex_shedding(P: np.ndarray, mean_speed: float,
                        leash_length: float = VS_REFERENCE_LEASH) -> dict[str, float]:
    """Set the sphere's vortex-shedding force for a run's mean wind at the aerostat.

    The transverse force is ``F = C_Y q A sin(2π f t)`` (q from the instantaneous relative
    wind), horizontal and normal to the relative wind (section 4.3.2). The thesis tuned
    its amplitude by trial and error to reach a target oscillation; here the target is
    reached in closed form on the linear pendulum of the sphere on its leash.

    Parameters
    ----------
    P : np.ndarray  Packed sphere parameters (modified in place; no-op for BOB).
    mean_speed : float  Mean wind speed at the aerostat U [m/s].
    leash_length : float  Pendulum length for the natural frequency [m].

    Returns
    -------
    dict  ``amplitude_m``, ``frequency_hz``, ``natural_hz``, ``force_N``, ``C_Y``.

    Notes
    -----
    Target amplitude ``A = 0.5 D`` up to 5 m/s (Govardhan and Williamson's tethered
    sphere) and ``A ∝ U`` beyond (Coulombe-Pontbriand). Frequency
    ``f = f_n (1 + 0.015 (U* − 5))`` with ``U* = U/(f_n D)``, ``f ≥ f_n``: rising
    slightly with wind (Govardhan and Williamson). Pendulum: stiffness ``T/L_leash``
    with ``T = |(net lift, drag)|``, mass ``m + m_a``, damping ``½ ρ C_D A U``; the force
    amplitude is ``A |k − m ω² + i c ω|``.
    """
    if int(P[layout.P_MODEL]) != layout.MODEL_SPHERE:
        return {}
    U = max(float(mean_speed), 0.1)
    rho, D, A = P[layout.P_RHO], P[layout.P_SPH_D], P[layout.P_SPH_AREA]
    cd = P[layout.P_SPH_CD_SUP] if rho * U * D / P[layout.P_MU_AIR] >= P[layout.P_RE_SUP] else \
        P[layout.P_SPH_CD_SUB]
    q = 0.5 * rho * U * U
    T = math.hypot(P[layout.P_FB] - P[layout.P_MASS] * P[layout.P_G], cd * q * A)
    k, m, c = T / leash_length, P[layout.P_MX], 0.5 * rho * cd * A * U
    wn = math.sqrt(k / m)
    fn = wn / (2.0 * math.pi)
    Ustar = U / (fn * D)
    f = fn * max(1.0, 1.0 + VS_FREQ_SLOPE * (Ustar - 5.0))
    amp = VS_AMPLITUDE_RATIO * D * max(1.0, U / VS_KNEE_SPEED)
    w = 2.0 * math.pi * f
    F0 = amp * math.hypot(k - m * w * w, c * w)
    P[layout.P_VS_FREQ], P[layout.P_VS_CY] = f, F0 / (q * A)
    return {"amplitude_m": amp, "frequency_hz": f, "natural_hz": fn, "force_N": F0,
            "C_Y": F0 / (q * A)}


# ----------------------------------------------------------------------------------------
# NumPy reference physics (same equations as lar_sim_node.kernels.aerostat)
# ----------------------------------------------------------------------------------------
def rotation_matrix(phi: float, theta: float, psi: float) -> np.ndarray:
    """Body → world rotation ``Rz(ψ) Ry(θ) Rx(φ)`` (Z-Y-X Euler angles [rad])."""
    cf, sf, ct, st = math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta)
    cp, sp = math.cos(psi), math.sin(psi)
    Rz = np.array([[cp, -sp, 0.0], [sp, cp, 0.0], [0.0, 0.0, 1.0]])
    Ry = np.array([[ct, 0.0, st], [0.0, 1.0, 0.0], [-st, 0.0, ct]])
    Rx = np.array([[1.0, 0.0, 0.0], [0.0, cf, -sf], [0.0, sf, cf]])
    return Rz @ Ry @ Rx


def hull_forces(P: np.ndarray, v_body: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Hull force and moment about the cm (body frame) [N, N m], eqs. 3.13–3.14.

    Parameters
    ----------
    P : np.ndarray  Packed parameters.
    v_body : (3,)  Velocity of the cm relative to the air, body axes [m/s].

    Notes
    -----
    α is the total angle between the hull axis and the relative velocity. Drag acts at
    the nose against the velocity; lift (normal to the velocity, in the plane of the axis
    and the velocity, against the crossflow) acts on the axis ``x_L = M_nose/L_h`` ahead
    of the nose, which reproduces M_nose about the nose up to a factor cos α (section
    3.3.2). It is computed as the lift at the nose plus the couple of that placement,
    ``−M_nose cos α (e_x × ĉ)``: the same for L_h ≠ 0, and continuous where L_h changes
    sign (beyond α = 90°), where x_L itself is singular. With I3 < 0 the potential (Munk)
    part puts x_L ≈ −I3/I1 ≈ 8.4 m ahead of the nose: the hull alone is unstable, the
    fins stabilise it.
    """
    F, M = np.zeros(3), np.zeros(3)
    V = float(np.linalg.norm(v_body))
    if V == 0.0:
        return F, M
    u, v, w = v_body
    vc = math.hypot(v, w)
    alpha = math.atan2(vc, u)
    q0 = 0.5 * P[layout.P_RHO] * V * V
    kk = (P[layout.P_K3] - P[layout.P_K1]) * P[layout.P_ETA]
    sa, s2a = math.sin(alpha), math.sin(2.0 * alpha)
    L = q0 * (kk * P[layout.P_I1] * s2a * math.cos(alpha / 2)
              + P[layout.P_CDC] * P[layout.P_J1] * sa * abs(sa))
    D = q0 * (P[layout.P_CD0] * P[layout.P_SH] * math.cos(alpha) ** 2
              - kk * P[layout.P_I1] * s2a * math.sin(alpha / 2))
    Mn = -q0 * (kk * P[layout.P_I3] * s2a * math.cos(alpha / 2)
                + P[layout.P_CDC] * P[layout.P_J2] * sa * abs(sa))
    nose = P[layout.P_RNOSE:layout.P_RNOSE + 3]
    fD = -D * np.asarray(v_body) / V
    F += fD
    M += np.cross(nose, fD)
    if vc <= 1e-12 * V:
        return F, M
    ex = np.array([1.0, 0.0, 0.0])
    c = np.array([0.0, v / vc, w / vc])
    fL = L * (sa * ex - math.cos(alpha) * c)
    F += fL
    # at x_L = M_nose/L_h ahead of the nose: r × F = (x_L e_x) × fL = −M_nose cos α e_x × ĉ
    M += np.cross(nose, fL) - Mn * math.cos(alpha) * np.cross(ex, c)
    return F, M


def fin_forces(P: np.ndarray, v_body: np.ndarray,
               omega: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Sum of the tail-fin forces and moments about the cm (body) [N, N m], eqs. 3.15–3.17.

    Each fin sees ``V_i = V + ω × r_i``; only the chordwise (hull-axis) and normal
    components matter. ``α_i = atan(V·n_i / V·e_x)``, ``C_L = C_Lα α_i`` up to the stall
    angle (25° unless ``fin_alpha_stall_deg``), then falling linearly to 0 at 90° (not in
    the thesis, which is linear: this keeps cross and reversed flows continuous),
    ``C_D = C_D0 + C_L²/(π A e)``; lift is normal to V_i in the fin's chord-normal plane,
    drag along −V_i.
    """
    F, M = np.zeros(3), np.zeros(3)
    ex = np.array([1.0, 0.0, 0.0])
    for i in range(int(P[layout.P_NFIN])):
        b = layout.P_FIN0 + i * layout.FIN_STRIDE
        r = P[b + layout.F_POS:b + layout.F_POS + 3]
        n = P[b + layout.F_NRM:b + layout.F_NRM + 3]
        vf = np.asarray(v_body) + np.cross(omega, r)
        va, vn = float(vf[0]), float(vf @ n)
        V2 = va * va + vn * vn
        if V2 == 0.0:
            continue
        Vi = math.sqrt(V2)
        alpha = math.atan(vn / va) if va != 0.0 else math.copysign(0.5 * math.pi, vn)
        a_s = P[b + layout.F_ASTALL]
        a_eff = alpha if abs(alpha) <= a_s else math.copysign(
            a_s * (0.5 * math.pi - abs(alpha)) / (0.5 * math.pi - a_s), alpha)
        CL = P[b + layout.F_CLA] * a_eff
        CD = P[b + layout.F_CD0] + P[b + layout.F_KIND] * CL * CL
        qA = 0.5 * P[layout.P_RHO] * V2 * P[b + layout.F_AREA]
        f = qA * CL * (vn * ex - va * n) / Vi - qA * CD * (va * ex + vn * n) / Vi
        F += f
        M += np.cross(r, f)
    return F, M


def accessory_drag(P: np.ndarray, v_body: np.ndarray) -> np.ndarray:
    """Accessory-cable drag at the cm (body) [N], eq. 3.19: ``−½ ρ μ_fh A_fh C_d |V| V``."""
    return -0.5 * P[layout.P_RHO] * P[layout.P_ACC_CDA] * float(np.linalg.norm(v_body)) \
        * np.asarray(v_body)


def sphere_forces(t: float, P: np.ndarray, v_rel: np.ndarray) -> np.ndarray:
    """Sphere drag and vortex-shedding force (world) [N], section 4.3.2.

    ``C_D`` is 0.65 below Re_sub, 0.55 above Re_sup, linear in between; the transverse
    force ``C_Y q A sin(2π f t + φ0)`` is horizontal and normal to the relative wind.
    """
    v_rel = np.asarray(v_rel, dtype=float)
    V = float(np.linalg.norm(v_rel))
    F = np.zeros(3)
    if V == 0.0:
        return F
    Re = P[layout.P_RHO] * V * P[layout.P_SPH_D] / P[layout.P_MU_AIR]
    Re_sub, Re_sup = P[layout.P_RE_SUB], P[layout.P_RE_SUP]
    s = float(np.clip((Re - Re_sub) / (Re_sup - Re_sub), 0.0, 1.0))
    CD = P[layout.P_SPH_CD_SUB] + s * (P[layout.P_SPH_CD_SUP] - P[layout.P_SPH_CD_SUB])
    qA = 0.5 * P[layout.P_RHO] * V * V * P[layout.P_SPH_AREA]
    F -= qA * CD * v_rel / V
    vh = math.hypot(v_rel[0], v_rel[1])
    if P[layout.P_VS_CY] != 0.0 and vh > 1e-9:
        tdir = np.array([v_rel[1] / vh, -v_rel[0] / vh, 0.0])
        F += P[layout.P_VS_CY] * qA * math.sin(2 * math.pi * P[layout.P_VS_FREQ] * t
                                           + P[layout.P_VS_PHASE]) * tdir
    return F


def body_forces_reference(t: float, s12: np.ndarray, F_leash: np.ndarray,
                          wind_cm: np.ndarray, P: np.ndarray,
                          ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Net force and moment about the cm in body axes [N, N m] and the rotation R.

    Gravity (cm), buoyancy (cb), leash (attachment point) and aerodynamics; NumPy
    counterpart of :func:`lar_sim_node.kernels.aerostat.body_forces`.
    """
    s12 = np.asarray(s12, dtype=float)
    R = rotation_matrix(s12[7], s12[9], s12[11])
    ez_b = R[2, :]  # world ẑ in body axes
    F = -P[layout.P_MASS] * P[layout.P_G] * ez_b
    fB = P[layout.P_FB] * ez_b
    F = F + fB
    M = np.cross(P[layout.P_RB:layout.P_RB + 3], fB)
    fL = R.T @ np.asarray(F_leash, dtype=float)
    F = F + fL
    M = M + np.cross(P[layout.P_RA:layout.P_RA + 3], fL)
    v_rel = s12[0:6:2] - np.asarray(wind_cm, dtype=float)
    if int(P[layout.P_MODEL]) == layout.MODEL_SPHERE:
        return F + R.T @ sphere_forces(t, P, v_rel), M, R
    vb = R.T @ v_rel
    Fh, Mh = hull_forces(P, vb)
    Ff, Mf = fin_forces(P, vb, s12[6:12:2])
    return F + Fh + Ff + accessory_drag(P, vb), M + Mh + Mf, R


def body_rhs_reference(t: float, s12: np.ndarray, F_leash: np.ndarray,
                       wind_cm: np.ndarray, P: np.ndarray) -> np.ndarray:
    """Time derivative of the 12 body states (eqs. 3.9–3.12), NumPy reference of
    :func:`lar_sim_node.kernels.aerostat.body_rhs` (same arguments, returns ``out12``)."""
    s12 = np.asarray(s12, dtype=float)
    Fb, Mb, R = body_forces_reference(t, s12, F_leash, wind_cm, P)
    out = np.zeros(12)
    a_body = Fb / P[layout.P_MX:layout.P_MZ + 1]
    out[0:6:2] = R @ a_body
    out[1:6:2] = s12[0:6:2]
    if int(P[layout.P_MODEL]) == layout.MODEL_SPHERE:
        return out
    w = s12[6:12:2]
    Icm = P[layout.P_I:layout.P_I + 9].reshape(3, 3)
    out[6:12:2] = np.linalg.solve(Icm, Mb - np.cross(w, Icm @ w))
    p, q, r = w
    phi, theta = s12[7], s12[9]
    out[7] = p + math.sin(phi) * math.tan(theta) * q + math.cos(phi) * math.tan(theta) * r
    out[9] = math.cos(phi) * q - math.sin(phi) * r
    out[11] = (math.sin(phi) * q + math.cos(phi) * r) / math.cos(theta)
    return out


# ----------------------------------------------------------------------------------------
# static trim
# ----------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Trim:
    """Static equilibrium of the aerostat pinned at its attachment point.

    Attributes
    ----------
    euler : (3,) [rad]  Roll, pitch, yaw.
    force : (3,) [N]  Force the aerostat exerts ON THE LEASH at the attachment (world).
    cm_offset : (3,) [m]  World vector from the attachment point to the cm.
    residual : float  Largest moment residual about the attachment [N m].
    """

    euler: np.ndarray
    force: np.ndarray
    cm_offset: np.ndarray
    residual: float

    @property
    def leash_angle(self) -> float:
        """Angle of the force from the vertical (blow-down) [rad]."""
        return math.atan2(math.hypot(self.force[0], self.force[1]), self.force[2])

    def state(self, attachment: np.ndarray) -> np.ndarray:
        """The 12 body states at rest with the attachment point at ``attachment`` [m]."""
        s = np.zeros(12)
        s[1:6:2] = np.asarray(attachment, dtype=float) + self.cm_offset
        s[7:12:2] = self.euler
        return s


def _pinned_loads(euler: np.ndarray, wind: np.ndarray, P: np.ndarray
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """World force of everything but the leash, its moment about the attachment, and R."""
    s = np.zeros(12)
    s[7:12:2] = euler
    Fb, Mb, R = body_forces_reference(0.0, s, np.zeros(3), wind, P)
    Ma = Mb - np.cross(P[layout.P_RA:layout.P_RA + 3], Fb)
    return R @ Fb, R @ Ma, R


def aerostat_trim(wind_world: np.ndarray, P: np.ndarray, *, tol: float = 1e-6) -> Trim:
    """Static trim of the pinned aerostat in a steady wind.

    Finds roll, pitch and yaw for which the moment of gravity, buoyancy and aerodynamics
    about the attachment point vanishes (the leash, a pin there, takes the force). Yaw
    starts from the weather-vane heading (nose into the wind); below
    ``YAW_FREE_WIND`` of horizontal wind the yaw moment is too weak to fix it and the
    heading is held (0 in still air).

    Parameters
    ----------
    wind_world : (3,)  Wind velocity at the aerostat (world) [m/s].
    P : np.ndarray  Packed parameters.
    tol : float  Moment residual accepted, relative to the buoyancy [m] (1e-6: 6 mN m for
        BOB, a pitch error of ~1e-7 rad).

    Returns
    -------
    Trim

    Raises
    ------
    StaticSolveError  No attitude with a vanishing moment was found.

    Notes
    -----
    The sphere has no rotational dynamics: its attitude is level and its attachment
    point is directly below the cm. The force on the leash is buoyancy − weight +
    aerodynamic force, which in still air is the net lift straight up.
    """
    wind = np.asarray(wind_world, dtype=float)
    if int(P[layout.P_MODEL]) == layout.MODEL_SPHERE:
        e = np.zeros(3)
        F, _, R = _pinned_loads(e, wind, P)
        return Trim(e, F, -R @ P[layout.P_RA:layout.P_RA + 3], 0.0)
    Wh = math.hypot(wind[0], wind[1])
    scale = max(P[layout.P_FB], 1.0)
    psi0 = math.atan2(-wind[1], -wind[0]) if Wh > 1e-9 else 0.0
    if Wh < YAW_FREE_WIND:
        # yaw is (nearly) indeterminate: hold the weather-vane heading, solve roll/pitch
        def res2(x: np.ndarray) -> np.ndarray:
            return _pinned_loads(np.array([x[0], x[1], psi0]), wind, P)[1][:2] / scale

        sol = least_squares(res2, np.zeros(2), xtol=1e-14, ftol=1e-14, gtol=1e-14)
        e = np.array([sol.x[0], sol.x[1], psi0])
    else:
        def res3(x: np.ndarray) -> np.ndarray:
            return _pinned_loads(x, wind, P)[1] / scale

        # multi-start in pitch: with the wind exactly along an axis the level start can be
        # a stationary point of the residual norm, where the solver does not move
        best = None
        for theta0 in (0.0, -0.05, 0.05, -0.15, 0.15):
            sol = least_squares(res3, np.array([0.0, theta0, psi0]), xtol=1e-14,
                                ftol=1e-14, gtol=1e-14)
            if best is None or sol.cost < best.cost:
                best = sol
            if np.max(np.abs(res3(sol.x))) < tol:
                break
        sol = best
        e = sol.x.copy()
        e[2] = (e[2] + math.pi) % (2 * math.pi) - math.pi
    F, Ma, R = _pinned_loads(e, wind, P)
    if F[2] <= 0.0:
        raise StaticSolveError(f"aerostat trim: the aerostat does not lift its leash in wind "
                               f"{np.round(wind, 2).tolist()} m/s (vertical force "
                               f"{F[2]:.1f} N)")
    resid = float(np.max(np.abs(Ma)))
    if resid > tol * scale or max(abs(e[0]), abs(e[1])) > math.radians(60):
        raise StaticSolveError(f"aerostat trim: no equilibrium attitude in wind "
                               f"{np.round(wind, 2).tolist()} m/s (moment residual "
                               f"{resid:.3g} N m, pitch {math.degrees(e[1]):.1f} deg)")
    return Trim(e, F, -R @ P[layout.P_RA:layout.P_RA + 3], resid)
