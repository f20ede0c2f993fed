# Chapter 6 reference case (sections 6.2-6.4, Tables 6.1, 6.2, 6.4, 6.5): the tether-only
# model of eq. 6.1 at the zenith, driven by a leash-force record applied at the platform.
# The thesis used the leash force measured on May 27, 2005 (Figure 6.5, "high wind speed
# ~4 m/s"); that record is not available, so the series file is a SYNTHETIC record with
# the Gauss-Markov statistics of Table 6.3 (data/README.md, scripts/make_chapter6_data.py).
#
# R_B = 364 m: the 2005 winch circle on which the May 2005 records were taken and the
# field PID was tuned (section 5.1); section 6.5.1 keeps 364 m "to maintain consistency
# with all the previous closed-loop results". (The design radius of the DRAO rig is 400 m;
# use --set geometry.base_radius_m=400 for it.)
# Wind 4 m/s (May 27, section 6.2), steady: the turbulence reaches the platform through the
# leash force only, as in the thesis' linear simulation. The steady leash force is BOB's
# net lift (Table 3.3) and its zero-angle drag in that wind (what the loader derives for
# BOB at the platform height); the record fluctuates about it.
# Measurement noise on: GPS 5 mm, payout 1 mm (section 6.3.5, eq. 6.16).
# Controller: the chapter-6 PID (K_P = 0.4 1/s, K_I = 0.05 1/s^2, K_D = 0.05, section
# 6.3.4) at 10 Hz. lqg / ff_lqg / ff_pid get gains designed automatically and cached
# (docs/chapter6.md); ff_pid adds the feedforward to this PID.
# Every key is documented in config/README.md.
name: chapter6_may27
description: >-
  Chapter 6 reference: zenith 0, R_B = 364 m, R = 175 m, 5-mm Plasma, tether-only model with
  the SYNTHETIC May 27 (Table 6.3) leash force at the platform, 4 m/s steady wind, GPS and
  payout noise on, PID 0.4/0.05/0.05 at 10 Hz.

tether: plasma_5mm
leash: {name: leash_12mm, length_m: 160.0}
aerostat: {name: bob, model: prescribed, net_lift_N: 2178.2}   # Table 3.3; replaced by w(t)

geometry:
  n_tethers: 3
  base_radius_m: 364.0                           # section 5.1 / 6.5.1
  zenith_deg: 0.0
  azimuth_deg: 0.0
  focal_length_m: 175.0                          # section 4.1
  first_winch_bearing_deg: 20.0                  # DRAO layout (config/README.md)

discretization: {tether_elements: 10, leash_elements: 2}   # 168 states (eq. 6.2)

wind:
  speed_mps: 4.0                                 # May 27, 2005 (section 6.2)
  reference_height_m: 175.0
  direction_deg: 180.0
  gamma: 0.30
  boundary_layer_height_m: 500.0
  turbulence_intensity: 0.0                      # the disturbance is the leash force
  vertical_ratio: null
  trend: []

leash_force:
  mode: platform                                 # eq. 6.2: w applied at the platform node
  steady_N: [-130.3, 0.0, 2178.2]                # mean of the record (net lift, drag at 4 m/s)
  series_file: ../../data/chapter6_may27_synthetic.csv

simulation: {duration_s: 600.0, seed: 0, dt_s: 0.001, gps_sigma_m: 0.005, payout_sigma_m: 0.001}

controller: {name: pid, kp: 0.4, ki: 0.05, kd: 0.05, rate_hz: 10.0}   # section 6.3.4
