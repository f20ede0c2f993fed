# Closed-loop flight of May 6, 2005, trial A (section 5.2, Tables 5.1 and 5.2): symmetric
# configuration at the 2005 winch radius R_B = 364 m (section 5.1), 5-mm Plasma tethers,
# field PID K_P = 0.3 1/s, K_I = 0.05 1/s^2, K_D = 0.05 at 10 Hz.
# Measured (Table 5.2, trial A): sigma_x/y/z = 0.002/0.003/0.022 m, T1 1495 N, T3 1312 N.
# Not reported by the thesis, assumed: focal length 175 m (section 4.1's "approximately
# R = 175 m"), net lift 2178.2 N (Table 3.3, from the May 27, 2005 flight), wind direction
# 180 deg. Every key is documented in config/README.md.
name: flight_2005_05_06
description: >-
  May 6, 2005, trial A (Tables 5.1/5.2): R_B = 364 m, zenith 0 deg, R = 175 m, 5-mm Plasma,
  wind 1.2 m/s, turbulence intensity 0.21, PID 0.3/0.05/0.05 at 10 Hz.

tether: plasma_5mm                               # 5-mm tethers in 2005 (section 2.4)
leash: {name: leash_12mm, length_m: 160.0}
aerostat: {name: bob, net_lift_N: 2178.2}        # Table 3.3 (a 2005 flight); not given for May 6

geometry:
  n_tethers: 3
  base_radius_m: 364.0                           # section 5.1
  zenith_deg: 0.0                                # Table 5.2
  azimuth_deg: 0.0                               # irrelevant at zenith 0
  focal_length_m: 175.0                          # assumed (section 4.1)
  first_winch_bearing_deg: 20.0                  # DRAO layout (README)

discretization: {tether_elements: 10, leash_elements: 2}

wind:
  speed_mps: 1.2                                 # Table 5.2, trial A
  reference_height_m: 175.0                      # platform height
  direction_deg: 180.0                           # not reported; assumed
  gamma: 0.30
  boundary_layer_height_m: 500.0
  turbulence_intensity: 0.21                     # Table 5.1, zenith 0 deg, with control
  # sigma_v/sigma_u and sigma_w/sigma_u: eq. 3.27 as printed (0.8 + h/100, 0.5 + h/250) gives
  # 4.2 and 1.9 at the aerostat and 3-4x too much aerostat motion against Tables 4.2/4.4;
  # 1.0 and 0.5 reproduce the passive flights about as well as the thesis' own runs
  # (docs/validation.md). Set both to null for eq. 3.27 as printed.
  vertical_ratio: 0.5
  lateral_ratio: 1.0
  trend: []

leash_force: {mode: top, steady_N: null, series_file: null}

simulation: {duration_s: 60.0, seed: 0, dt_s: 0.001, gps_sigma_m: 0.005, payout_sigma_m: 0.001}

controller: {name: pid, kp: 0.3, ki: 0.05, kd: 0.05, rate_hz: 10.0}   # Table 5.2
