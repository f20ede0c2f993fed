# Tether materials and cable (line) types of the LAR rig.
#
# Units are SI throughout. Every key, its unit and its source:
#
# materials.<name>                 braided-tether properties (Table 2.2, refs [6] [59] of the thesis)
#   density_kg_m3        [kg/m^3]  rho_t, density of the braided tether            Table 2.2
#   ultimate_stress_Pa   [Pa]      S_b, ultimate (breaking) stress                  Table 2.2
#   youngs_modulus_Pa    [Pa]      E, Young's modulus of the braided tether         Table 2.2
#   description          [-]       free text
#
# line_types.<name>                one cable as the model uses it (eqs. 3.1-3.7)
#   material             [-]       name of a materials entry (informational; fallback source of
#                                  youngs_modulus_Pa and linear_density_kg_m when they are omitted)
#   diameter_m           [m]       d_t, outer diameter seen by the wind (eq. 3.1)
#   core_diameter_m      [m]       d_c, diameter of the strength member (eqs. 3.3, 3.4: A = pi d_c^2/4)
#   youngs_modulus_Pa    [Pa]      E of the strength member (eq. 3.4)
#   linear_density_kg_m  [kg/m]    mass per unstretched length; rho_t pi d_c^2 / 4 for a bare tether (eq. 3.3)
#   drag_coefficient     [-]       C_d, normal drag coefficient of the cable (eq. 3.1)
#   damping_bl_Ns        [N s]     b*l, damping coefficient times element length (eq. 3.4, section 3.2.1)
#   break_strength_N     [N]       breaking load, informational (not used by the model); may be null
#   description          [-]       free text
#
# Values the thesis does not give, and how they were chosen:
#   * drag_coefficient = 1.2 for every cable. The thesis names C_d (eq. 3.1) but gives no value.
#     1.2 is the drag coefficient of a smooth circular cylinder in cross-flow at subcritical
#     Reynolds number (Hoerner, "Fluid-Dynamic Drag", 1965, ch. 3): a 5-12 mm line in a 1-10 m/s
#     wind has Re = U d / nu of roughly 300-8000, well below the drag crisis (Re ~ 2e5).
#   * leash_12mm linear_density_kg_m = 0.114: not given by the thesis. Section 2.8.2 gives the mass
#     of the central tether (same construction and conductors as the leash) as about 20 kg; it
#     runs from the trailer winch to the confluence point, about 175 m (the platform height,
#     Table 4.1): 20 kg / 175 m = 0.114 kg/m.
#   * plasma_5mm break_strength_N = 24.7 kN: S_b * pi d^2/4 with Table 2.2's S_b = 1.26 GPa
#     (the same formula gives 35.6 kN for 6 mm, the value quoted in section 2.4).

materials:
  kevlar_49:
    density_kg_m3: 1000.0
    ultimate_stress_Pa: 0.86e9
    youngs_modulus_Pa: 11.0e9
  spectra:
    density_kg_m3: 840.0
    ultimate_stress_Pa: 0.98e9
    youngs_modulus_Pa: 17.0e9
  plasma:
    density_kg_m3: 840.0
    ultimate_stress_Pa: 1.26e9
    youngs_modulus_Pa: 38.0e9
    description: recrystallized, braided Spectra (Cortland Cable); the support tethers (section 2.4)
  vectran:
    density_kg_m3: 1050.0
    ultimate_stress_Pa: 1.09e9
    youngs_modulus_Pa: 28.0e9
  steel:
    density_kg_m3: 4400.0
    ultimate_stress_Pa: 0.71e9
    youngs_modulus_Pa: 80.0e9

line_types:
  plasma_6mm:
    description: 6-mm Plasma support tether of the 2004 passive flights (section 2.4, chapter 4)
    material: plasma
    diameter_m: 0.006
    core_diameter_m: 0.006
    youngs_modulus_Pa: 38.0e9          # Table 2.2, confirmed by vibration tests (section 3.2)
    linear_density_kg_m: 0.02375       # 840 * pi * 0.006^2 / 4 (eq. 3.3)
    drag_coefficient: 1.2              # Hoerner 1965, circular cylinder, subcritical (see header)
    damping_bl_Ns: 20000.0             # section 3.2.1
    break_strength_N: 35600.0          # section 2.4
  plasma_5mm:
    description: 5-mm Plasma support tether of the 2005 closed-loop flights (sections 2.4, 5.1)
    material: plasma
    diameter_m: 0.005
    core_diameter_m: 0.005
    youngs_modulus_Pa: 38.0e9          # Table 2.2
    linear_density_kg_m: 0.01649       # 840 * pi * 0.005^2 / 4 (eq. 3.3)
    drag_coefficient: 1.2              # Hoerner 1965 (see header)
    damping_bl_Ns: 20000.0             # section 3.2.1
    break_strength_N: 24700.0          # 1.26 GPa * pi * 0.005^2 / 4 (derived, see header)
  leash_12mm:
    description: aerostat leash, 12-mm line with conductors and sheath on a 6-mm Spectra core (sections 2.4, 5.3)
    material: spectra
    diameter_m: 0.012                  # section 2.4
    core_diameter_m: 0.006             # section 2.4
    youngs_modulus_Pa: 23.8e9          # section 5.3 (the braided core; Table 2.2 lists 17 GPa for Spectra)
    linear_density_kg_m: 0.114         # ~20 kg central tether over ~175 m (section 2.8.2; see header)
    drag_coefficient: 1.2              # Hoerner 1965 (see header)
    damping_bl_Ns: 20000.0             # section 3.2.1 (value of the support tethers, assumed)
    break_strength_N: null             # not given
