# Aerostats: BOB (Tables 2.1, 3.1, 3.3) and the two fictitious aerostats of the comparison of
# section 4.3 (Table 4.5). Units SI; angles in degrees only for *_deg keys (radians once loaded,
# the key then ends in _rad).
#
# Key                      Unit      Meaning                                               Source
# model                    [-]       streamlined | sphere (default model of this aerostat)
# base                     [-]       name of another aerostat whose keys this one inherits
# description              [-]       free text
# -- mass and buoyancy (Table 3.3 lists one flight, May 27, 2005; net lift varies per flight,
#    scenarios override net_lift_N, Table 4.1)
# net_lift_N               [N]       buoyancy minus weight                                  Table 3.3 (2178.2)
# total_mass_kg            [kg]      envelope + helium + ballonet air                       Table 3.3 (434.7)
# buoyancy_N               [N]       total buoyant force                                    Table 3.3 (6442.6)
# helium_mass_kg           [kg]      mass of the helium                                     Table 3.3 (78.8)
# air_mass_kg              [kg]      mass of the air (ballonet)                             Table 3.3 (88.9)
# envelope_mass_kg         [kg]      structural mass                                        Table 3.3 (267.0); Table 4.5
# helium_volume_m3         [m^3]     volume of helium                                       Table 3.3 (467.6)
# ballonet_volume_m3       [m^3]     volume of the ballonet                                 Table 3.3 (43.2)
# max_net_lift_N           [N]       maximum net lift                                       Table 2.1 (2500)
# -- inertia about the centre of mass, body axes X forward, Y port, Z up (eq. 3.20)
# Ixx_kg_m2, Iyy_kg_m2, Izz_kg_m2, Ixz_kg_m2  [kg m^2]                                     Table 3.3
# -- hull geometry
# length_m                 [m]       hull length                                            Table 2.1 (18); Table 4.5
# diameter_m               [m]       maximum hull (or sphere) diameter                      Table 2.1 (7.7); Table 4.5
# volume_m3                [m^3]     envelope volume                                        Table 2.1 (530); Table 4.5
# surface_area_m2          [m^2]     envelope surface area                                  Table 4.5
# fineness_ratio           [-]       length / diameter                                      Table 2.1 (2.4)
# -- hull aerodynamics (eqs. 3.13-3.14, Jones and DeLaurier) and added mass (eq. 3.21)
# k1, k3                   [-]       axial and lateral added-mass coefficients              Table 3.3 (0.16, 0.76)
# eta_k                    [-]       hull efficiency factor                                 Table 3.3 (1.27)
# Cdc_h                    [-]       hull cross-flow drag coefficient (Cd_c)_h              Table 3.3 (0.28)
# Cd_h0                    [-]       hull zero-angle axial drag coefficient (Cd_h)_0        Table 3.3 (0.05)
# S_h_m2                   [m^2]     hull reference area, volume^(2/3)                      Table 3.3 (59.4)
# I1_m2, I3_m3, J1_m2, J2_m3         hull geometric integrals of eq. 3.14                   Table 3.3
# -- tail fins, inverted Y (eqs. 3.15-3.18)
# fin_area_m2              [m^2]     planform area A_f of one fin                           Table 3.3 (30)
# fin_aspect_ratio         [-]       aspect ratio A                                         Table 3.3 (2.18)
# fin_CL_alpha             [1/rad]   3-D lift-curve slope                                   Table 3.3 (2.0)
# fin_CD0                  [-]       parasitic drag coefficient (incl. the tail lines)      Table 3.3 (0.098)
# fin_oswald_e             [-]       Oswald efficiency factor e                             section 3.3.2 (0.86)
# fin_chord_m              [m]       fin chord c                                            section 3.3.2 (3.9)
# fin_thickness_m          [m]       fin thickness t                                        section 3.3.2 (1.0)
# fin_Cf_turb              [-]       turbulent skin-friction coefficient of eq. 3.18        section 3.3.2 (0.005)
# -- accessory cables (eq. 3.19, Table 3.1)
# accessory_area_m2        [m^2]     A_fh, frontal area of both harnesses                   section 3.3.2 (2.7)
# accessory_efficiency     [-]       mu_fh of eq. 3.19                                      section 3.3.2 (0.55)
# <line>_length_m, <line>_diameter_m, <line>_area_m2 for line in flying_harness, tail_lines,
#                          handling_harness, other_lines                                  Table 3.1
# -- sphere (section 4.3.2)
# drag_coefficient         [-]       C_Dsph used by the model                               section 4.3.2 (0.55)
# cd_supercritical         [-]       tethered sphere, Re > 3.5e5 (Coulombe-Pontbriand)      section 4.3.2 (0.55)
# cd_subcritical           [-]       tethered sphere, Re < 2e5 (Govardhan and Williamson)    section 4.3.2 (0.65)
# re_supercritical, re_subcritical  [-]  the Reynolds-number bounds of those two values     section 4.3.2
#
# ENGINEERING ESTIMATES, NOT IN THE THESIS (to be refined by the aerostat model's owner).
# Positions in the hull frame: origin at the nose on the hull axis, X forward (so points aft
# of the nose have x < 0), Y port (y = 0 for all: symmetry), Z up.
# cm_x_m, cm_z_m           [m]       centre of mass
# cb_x_m, cb_z_m           [m]       centre of buoyancy
# confluence_x_m, confluence_z_m [m] confluence point of the flying harness (leash attachment)
# fin_ac_x_m               [m]       aerodynamic centre of the fins (all three), along the axis
# fin_ac_radius_m          [m]       distance of each fin's aerodynamic centre from the hull axis
# fin_roll_deg             [deg]     roll angle of fin 1 from +Z about +X; fins 2 and 3 follow at
#                                    +120 and -120 deg. "Inverted Y" (Table 2.1) read as one fin up.
# How the estimates were made (BOB):
#   cb: the hull is close to an ellipsoid (530 m^3 vs 559 m^3 for an 18 x 7.7 m ellipsoid), its
#       centre of volume a little forward of mid-length, ~8.0 m from the nose; the three fins
#       (~18 m^3 each at ~14.5 m) move it aft to ~8.6 m.
#   cm: envelope mass spread like its surface (hull ~495 m^2 centred near 8.6 m, fin fabric
#       ~180 m^2 near 14.5 m) gives ~10.2 m; with helium at the cb and ballonet air at ~8.5 m the
#       centre of mass is ~9.3 m aft of the nose; the ballonet air (88.9 kg, ~2.5 m below the
#       axis) puts it ~0.5 m below the axis.
#   confluence x: the point where weight and buoyancy balance in still air at zero pitch,
#       (B x_cb - W x_cm) / (B - W) = (6442.6*(-8.6) - 4264.4*(-9.3)) / 2178.2 = -7.2 m.
#   confluence z: about one hull diameter below the axis, usual for a flying harness.
#   fins: quarter-chord point ~14.5 m aft of the nose; hull radius there ~3.0 m plus 0.45 of the
#       span A_f / c = 7.7 m gives ~6.5 m.

bob:
  model: streamlined
  description: BOB, the 18-m streamlined aerostat of the one-third-scale rig (World Wide Aeros)
  # Table 3.3 (flight of May 27, 2005)
  Ixx_kg_m2: 3184.0
  Iyy_kg_m2: 10011.0
  Izz_kg_m2: 9808.0
  Ixz_kg_m2: 641.0
  k1: 0.16
  k3: 0.76
  eta_k: 1.27
  Cdc_h: 0.28
  Cd_h0: 0.05
  S_h_m2: 59.4
  I1_m2: 20.4
  I3_m3: -170.5
  J1_m2: 75.8
  J2_m3: 434.4
  helium_volume_m3: 467.6
  ballonet_volume_m3: 43.2
  buoyancy_N: 6442.6
  helium_mass_kg: 78.8
  air_mass_kg: 88.9
  envelope_mass_kg: 267.0
  total_mass_kg: 434.7
  net_lift_N: 2178.2
  fin_area_m2: 30.0
  fin_aspect_ratio: 2.18
  fin_CL_alpha: 2.0
  fin_CD0: 0.098
  # section 3.3.2
  fin_oswald_e: 0.86
  fin_chord_m: 3.9
  fin_thickness_m: 1.0
  fin_Cf_turb: 0.005
  accessory_area_m2: 2.7
  accessory_efficiency: 0.55
  # Table 2.1
  length_m: 18.0
  diameter_m: 7.7
  volume_m3: 530.0
  fineness_ratio: 2.4
  max_net_lift_N: 2500.0
  # Table 4.5 ("the same dimensions as BOB")
  surface_area_m2: 495.0
  # Table 3.1 (accessory cables)
  flying_harness_length_m: 120.0
  flying_harness_diameter_m: 0.00635
  flying_harness_area_m2: 0.76
  tail_lines_length_m: 243.0
  tail_lines_diameter_m: 0.003
  tail_lines_area_m2: 0.729
  handling_harness_length_m: 128.0
  handling_harness_diameter_m: 0.008
  handling_harness_area_m2: 1.01
  other_lines_length_m: 117.0
  other_lines_diameter_m: 0.008
  other_lines_area_m2: 0.93
  # ENGINEERING ESTIMATES (see header): hull frame, origin at the nose, X forward, Z up
  cm_x_m: -9.3
  cm_z_m: -0.5
  cb_x_m: -8.6
  cb_z_m: 0.0
  confluence_x_m: -7.2
  confluence_z_m: -7.7
  fin_ac_x_m: -14.5
  fin_ac_radius_m: 6.5
  fin_roll_deg: 0.0

streamlined_light:
  base: bob
  model: streamlined
  description: >-
    fictitious streamlined aerostat of section 4.3 (Aerostar estimate): BOB's shape and
    aerodynamics with a lighter envelope (Table 4.5)
  length_m: 18.4                       # Table 4.5
  envelope_mass_kg: 181.0              # Table 4.5 "Mass"
  net_lift_N: 2933.2                   # Table 4.5: 299 kg * 9.81
  total_mass_kg: 348.7                 # 181 + BOB's helium 78.8 + air 88.9 (same volume)
  buoyancy_N: 6353.9                   # derived: total_mass * g + net lift (consistent set)

sphere:
  model: sphere
  description: fictitious spherical aerostat of section 4.3 (Aerostar estimate, Table 4.5)
  diameter_m: 10.15                    # Table 4.5
  length_m: 10.15                      # Table 4.5
  surface_area_m2: 324.0               # Table 4.5
  volume_m3: 548.0                     # Table 4.5
  envelope_mass_kg: 120.0              # Table 4.5 "Mass"
  net_lift_N: 3678.8                   # Table 4.5: 375 kg * 9.81
  buoyancy_N: 6661.4                   # derived: BOB's 6442.6 N scaled by volume, 548 / 530
  total_mass_kg: 304.0                 # derived: (buoyancy - net lift) / 9.81
  drag_coefficient: 0.55               # section 4.3.2: Re ~ 1e6 at moderate wind, supercritical
  cd_supercritical: 0.55               # section 4.3.2 (Coulombe-Pontbriand)
  cd_subcritical: 0.65                 # section 4.3.2 (Govardhan and Williamson)
  re_supercritical: 3.5e5
  re_subcritical: 2.0e5
  k1: 0.5                              # added-mass coefficient of a sphere (potential flow,
  k3: 0.5                              # Lamb 1932; the thesis gives none for the sphere)
