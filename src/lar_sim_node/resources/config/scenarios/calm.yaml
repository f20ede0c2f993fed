# The symmetric geometry in still air with the aerostat replaced by a vertical leash force
# equal to BOB's net lift (Table 3.3), applied at the top leash node (section 4.2.1): a
# tether-only case for checks against the elastic catenary. No controller.
name: calm
description: >-
  Symmetric geometry (zenith 0 deg, R_B = 400 m, R = 175 m, 5-mm Plasma) in still air; the
  aerostat is replaced by a steady vertical leash force of 2178.2 N at the top leash node.

tether: plasma_5mm
leash: {name: leash_12mm, length_m: 160.0}
aerostat: {name: bob, model: prescribed}

geometry:
  n_tethers: 3
  base_radius_m: 400.0
  zenith_deg: 0.0
  azimuth_deg: 0.0
  focal_length_m: 175.0
  first_winch_bearing_deg: 20.0

discretization: {tether_elements: 10, leash_elements: 2}

wind:
  speed_mps: 0.0
  reference_height_m: 175.0
  direction_deg: 180.0
  turbulence_intensity: 0.0

leash_force: {mode: top, steady_N: [0.0, 0.0, 2178.2], series_file: null}

simulation: {duration_s: 60.0, seed: 0, dt_s: 0.001, gps_sigma_m: 0.005, payout_sigma_m: 0.001}

controller: {name: none, rate_hz: 10.0}
