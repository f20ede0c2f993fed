# a leash force at the platform with a flown aerostat
# expect: leash_force.mode: 'platform' needs aerostat.model 'prescribed'
name: platform_mode_with_streamlined
tether: plasma_5mm
leash: {name: leash_12mm, length_m: 160.0}
aerostat: {name: bob, model: streamlined}
geometry:
  n_tethers: 3
  base_radius_m: 400.0
  zenith_deg: 0.0
  focal_length_m: 175.0
  first_winch_bearing_deg: 20.0
discretization: {tether_elements: 10, leash_elements: 2}
wind:
  speed_mps: 0.0
  turbulence_intensity: 0.0
leash_force: {mode: platform, steady_N: [0.0, 0.0, 2178.2]}
simulation: {duration_s: 60.0, seed: 0}
controller: {name: none, rate_hz: 10.0}
