"""Layouts of the packed arrays the model builds and the compiled kernels read.

The element table ``E``, the topology ``EI`` and the constants vector ``C`` of a tethered
structure are filled by :class:`lar_sim_node.model.assembly.TetherSystem`; the aerostat
parameter vector ``P`` by :func:`lar_sim_node.model.aerostat.pack_params`. The kernels
(:mod:`lar_sim_node.kernels.tethers`, :mod:`lar_sim_node.kernels.aerostat`) import the
indices from here, numba freezes them into the compiled code, and the kernels list this
file in their cache key (:mod:`lar_sim_node.kernels.jitcache`), so an edit recompiles.

Tethered structure
------------------
``E[e, :]`` (float, one row per element): unstretched length ``l_u0`` [m], axial
stiffness ``EA`` [N], damping ``b·l`` [N·s] (eq. 3.4), diameter ``d`` [m], drag
coefficient ``C_d`` [-] (eq. 3.1), linear density ``μ`` [kg/m] (eq. 3.3).
``EI[e, :]`` (int): lower end node ``a``, upper end node ``b``, winch index (−1 for an
element without a winch; eq. 3.25). ``C`` (float): gravitational acceleration ``g``
[m/s²], air density ``ρ`` [kg/m³], number of free nodes, platform node, free top leash
node (−1), platform mass [kg], platform drag area ``A C_d`` [m²] (eq. 3.22), node of the
prescribed force (−1: none), 1 with an aerostat body, its attachment node (−1), number
of anchors.

Aerostat parameter vector ``P``
-------------------------------
Positions are body-frame vectors from the centre of mass [m]. ``P[P_MODEL]`` is
``MODEL_STREAMLINED`` (BOB, section 3.3) or ``MODEL_SPHERE`` (section 4.3.2).
"""

from __future__ import annotations

__all__ = [
    "C_ATTACH", "C_FNODE", "C_G", "C_HASBODY", "C_MPLAT", "C_NANCH", "C_NFREE", "C_PDRAG",
    "C_PLAT", "C_RHO", "C_TOP", "E_BL", "E_CD", "E_D", "E_EA", "E_LU0", "E_MU", "FIN_STRIDE",
    "I_A", "I_B", "I_WINCH", "MAX_FINS", "MODEL_SPHERE", "MODEL_STREAMLINED", "N_CONSTS",
    "N_ECOLS", "P_SIZE",
]

# === tethered structure ===================================================================
# --- element table columns (float array E[ne, :]) --------------------------------------
E_LU0, E_EA, E_BL, E_D, E_CD, E_MU = 0, 1, 2, 3, 4, 5
N_ECOLS = 6
# --- element topology columns (int array EI[ne, :]) ------------------------------------
I_A, I_B, I_WINCH = 0, 1, 2
# --- constants vector C ------------------------------------------------------------------
C_G, C_RHO, C_NFREE, C_PLAT, C_TOP, C_MPLAT, C_PDRAG = 0, 1, 2, 3, 4, 5, 6
C_FNODE, C_HASBODY, C_ATTACH, C_NANCH = 7, 8, 9, 10
N_CONSTS = 11

# === aerostat parameter vector P ==========================================================
MODEL_STREAMLINED = 1
MODEL_SPHERE = 2

# --- general ----------------------------------------------------------------------------
P_MODEL = 0  # 1 streamlined, 2 sphere
P_G = 1  # gravitational acceleration [m/s²]
P_RHO = 2  # air density [kg/m³]
P_MASS = 3  # total mass m (envelope + gases) [kg]
P_FB = 4  # total buoyant force F_B [N]
P_MX, P_MY, P_MZ = 5, 6, 7  # diagonal of the mass matrix incl. added mass (eq. 3.20) [kg]
P_I = 8  # 9 entries, row-major inertia tensor incl. added inertia (eq. 3.20) [kg m²]
P_IINV = 17  # 9 entries, its inverse [1/(kg m²)]
P_RB = 26  # 3: centre of buoyancy [m]
P_RA = 29  # 3: leash attachment (harness confluence point) [m]
P_RNOSE = 32  # 3: hull nose [m]
# --- hull (eqs. 3.13–3.14, Table 3.3) -----------------------------------------------------
P_K1, P_K3, P_ETA, P_CDC, P_CD0, P_SH = 35, 36, 37, 38, 39, 40
P_I1, P_I3, P_J1, P_J2 = 41, 42, 43, 44
# --- accessories (eq. 3.19): μ_fh A_fh C_d [m²] ------------------------------------------
P_ACC_CDA = 45
# --- tail fins (eqs. 3.15–3.18), P_NFIN fins of FIN_STRIDE entries from P_FIN0 ------------
P_NFIN = 46
P_FIN0 = 47
FIN_STRIDE = 11
F_POS = 0  # 3: aerodynamic centre [m]
F_NRM = 3  # 3: unit normal of the fin plane [-]
F_AREA = 6  # planform area A_f [m²]
F_CLA = 7  # lift-curve slope C_Lα [1/rad]
F_CD0 = 8  # parasitic drag C_D0 incl. the tail lines [-]
F_KIND = 9  # induced-drag factor 1/(π A e) [-]
F_ASTALL = 10  # stall angle: C_L linear up to it, then down to 0 at 90° [rad]
MAX_FINS = 3
# --- sphere (section 4.3.2) -----------------------------------------------------------------
P_SPH_D = 80  # diameter [m]
P_SPH_AREA = 81  # frontal area [m²]
P_SPH_CD_SUB = 82  # C_D for Re ≤ Re_sub (0.65)
P_SPH_CD_SUP = 83  # C_D for Re ≥ Re_sup (0.55)
P_RE_SUB, P_RE_SUP = 84, 85  # Reynolds-number bounds (2e5, 3.5e5)
P_MU_AIR = 86  # dynamic viscosity of air [Pa s]
P_VS_CY = 87  # vortex-shedding transverse force coefficient C_Y [-]
P_VS_FREQ = 88  # vortex-shedding frequency [Hz]
P_VS_PHASE = 89  # phase at t = 0 [rad]
P_SIZE = 90
