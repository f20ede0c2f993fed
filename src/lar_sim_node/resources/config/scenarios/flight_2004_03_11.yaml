# Passive flight #1 of March 11, 2004 (Tables 4.1 and 4.2): 6-mm Plasma tethers, fixed tether
# lengths, no control. Measured mean tensions for comparison (Table 4.2): T_L 2473, T1 1309, T2 975, T3 805 N.
# Every key is documented in config/README.md.
name: flight_2004_03_11
description: >-
  Flight #1, March 11, 2004 (Tables 4.1/4.2): R_B = 250 m, zenith 2 deg, azimuth -101 deg, platform
  height 175.4 m, net lift 1913 N, wind 4.94 m/s toward 185 deg, turbulence intensity 0.14.

tether: plasma_6mm                               # 6-mm tethers in 2004 (section 2.4)
leash: {name: leash_12mm, length_m: 160.0}       # section 2.8.2
aerostat: {name: bob, net_lift_N: 1913.0}        # Table 4.1

geometry:
  n_tethers: 3
  base_radius_m: 250.0                           # Table 4.1
  zenith_deg: 2.0                                # Table 4.1
  azimuth_deg: -101.0                            # Table 4.1
  focal_length_m: 175.5                          # platform height 175.4 m (Table 4.1) / cos(2 deg)
  first_winch_bearing_deg: 20.0                  # DRAO layout inferred from Table 4.2 (README)

discretization: {tether_elements: 10, leash_elements: 2}

wind:
  speed_mps: 4.94                                # Table 4.2 (platform anemometer)
  reference_height_m: 175.4                      # platform height, Table 4.1
  direction_deg: 185.0                           # Table 4.2, theta_w: the direction blown toward
  gamma: 0.30                                    # eq. 3.26
  boundary_layer_height_m: 500.0                 # eq. 3.26
  turbulence_intensity: 0.14                     # Table 4.2
  # sigma_v/sigma_u and sigma_w/sigma_u: eq. 3.27 as printed (0.8 + h/100, 0.5 + h/250) gives
  # 4.2 and 1.9 at the aerostat and 3-4x too much aerostat motion against Tables 4.2/4.4;
  # 1.0 and 0.5 reproduce the passive flights about as well as the thesis' own runs
  # (docs/validation.md). Set both to null for eq. 3.27 as printed.
  vertical_ratio: 0.5
  lateral_ratio: 1.0
  trend: []

leash_force: {mode: top, steady_N: null, series_file: null}

simulation: {duration_s: 60.0, seed: 0, dt_s: 0.001, gps_sigma_m: 0.005, payout_sigma_m: 0.001}

controller: {name: none, rate_hz: 10.0}          # passive flight: tether lengths fixed
