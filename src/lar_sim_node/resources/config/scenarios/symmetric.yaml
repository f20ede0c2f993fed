# Chapter 6 reference case: the symmetric configuration (zenith 0), R_B = 400 m, the 5-mm
# tethers and BOB with its Table 3.3 net lift, a 5 m/s wind along -X (section 4.3.3), and the
# field PID of Table 5.2. Every key is documented in config/README.md.
name: symmetric
description: >-
  Chapter 6 reference case: zenith 0 deg, R_B = 400 m, focal length 175 m, 5-mm Plasma
  tethers, BOB (net lift 2178.2 N, Table 3.3), 5 m/s wind toward 180 deg, PID of Table 5.2.

tether: plasma_5mm
leash: {name: leash_12mm, length_m: 160.0}       # section 2.8.2
aerostat: {name: bob, net_lift_N: 2178.2}        # Table 3.3

geometry:
  n_tethers: 3
  base_radius_m: 400.0
  zenith_deg: 0.0
  azimuth_deg: 0.0
  focal_length_m: 175.0                          # section 4.1 ("approximately R = 175 m")
  first_winch_bearing_deg: 20.0                  # DRAO layout, see config/README.md

discretization:
  tether_elements: 10                            # section 3.7
  leash_elements: 2

wind:
  speed_mps: 5.0                                 # "typical" operating wind, section 4.3.3
  reference_height_m: 175.0                      # platform height
  direction_deg: 180.0                           # blows toward -X (section 4.3.3)
  gamma: 0.30                                    # eq. 3.26
  boundary_layer_height_m: 500.0                 # eq. 3.26
  turbulence_intensity: 0.14                     # Table 4.2, flight 1 (same geometry class)
  # sigma_v/sigma_u and sigma_w/sigma_u: eq. 3.27 as printed (0.8 + h/100, 0.5 + h/250) gives
  # 4.2 and 1.9 at the aerostat and 3-4x too much aerostat motion against Tables 4.2/4.4;
  # 1.0 and 0.5 reproduce the passive flights about as well as the thesis' own runs
  # (docs/validation.md). Set both to null for eq. 3.27 as printed.
  vertical_ratio: 0.5
  lateral_ratio: 1.0
  trend: []

leash_force: {mode: top, steady_N: null, series_file: null}

simulation:
  duration_s: 60.0
  seed: 0
  dt_s: 0.001
  gps_sigma_m: 0.005                             # section 6.3.5
  payout_sigma_m: 0.001                          # section 6.3.5

controller: {name: pid, kp: 0.3, ki: 0.05, kd: 0.05, rate_hz: 10.0}   # Table 5.2
