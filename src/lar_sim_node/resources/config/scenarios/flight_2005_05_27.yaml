# Closed-loop flight of May 27, 2005, trial C (section 5.2, Tables 5.1 and 5.3): zenith 50 deg,
# the edge of the workspace at R_B = 364 m (section 5.1), 5-mm Plasma tethers, proportional
# control K_P = 0.4 1/s (K_I = K_D = 0) at 10 Hz. Table 3.3 (net lift 2178.2 N) is this flight.
# Measured (Table 5.3, trial C): sigma_x/y/z = 0.056/0.046/0.092 m, T1 2160 N, T3 492 N.
# Not reported, assumed: azimuth -40 deg (the 2004 high-zenith azimuth: with winches at
# 20/-100/140 deg it unloads tether 3, as Table 5.3 shows), focal length 175 m, wind
# direction 180 deg. Every key is documented in config/README.md.
name: flight_2005_05_27
description: >-
  May 27, 2005, trial C (Tables 5.1/5.3): R_B = 364 m, zenith 50 deg, azimuth -40 deg
  (assumed), R = 175 m, 5-mm Plasma, BOB 2178.2 N, wind 4.0 m/s, turbulence intensity 0.23,
  proportional control 0.4 1/s at 10 Hz.

tether: plasma_5mm
leash: {name: leash_12mm, length_m: 160.0}
aerostat: {name: bob, net_lift_N: 2178.2}        # Table 3.3 (this flight)

geometry:
  n_tethers: 3
  base_radius_m: 364.0                           # section 5.1
  zenith_deg: 50.0                               # Table 5.3
  azimuth_deg: -40.0                             # assumed (see header)
  focal_length_m: 175.0                          # assumed (section 4.1)
  first_winch_bearing_deg: 20.0                  # DRAO layout (README)

discretization: {tether_elements: 10, leash_elements: 2}

wind:
  speed_mps: 4.0                                 # Table 5.3, trial C
  reference_height_m: 112.5                      # platform height 175 cos(50 deg)
  direction_deg: 180.0                           # not reported; assumed
  gamma: 0.30
  boundary_layer_height_m: 500.0
  turbulence_intensity: 0.23                     # Table 5.1, zenith 50 deg, with control
  # sigma_v/sigma_u and sigma_w/sigma_u: eq. 3.27 as printed (0.8 + h/100, 0.5 + h/250) gives
  # 4.2 and 1.9 at the aerostat and 3-4x too much aerostat motion against Tables 4.2/4.4;
  # 1.0 and 0.5 reproduce the passive flights about as well as the thesis' own runs
  # (docs/validation.md). Set both to null for eq. 3.27 as printed.
  vertical_ratio: 0.5
  lateral_ratio: 1.0
  trend: []

leash_force: {mode: top, steady_N: null, series_file: null}

simulation: {duration_s: 60.0, seed: 0, dt_s: 0.001, gps_sigma_m: 0.005, payout_sigma_m: 0.001}

controller: {name: pid, kp: 0.4, ki: 0.0, kd: 0.0, rate_hz: 10.0}     # Table 5.3
