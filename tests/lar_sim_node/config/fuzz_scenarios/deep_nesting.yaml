# 40 nested lists (the YAML composer recurses)
# expect: nested deeper than 16 levels
name: deep_nesting
tether: plasma_5mm
leash: {name: leash_12mm, length_m: 160.0}
aerostat: {name: bob, model: prescribed}
geometry:
  n_tethers: 3
  base_radius_m: 400.0
  zenith_deg: 0.0
  focal_length_m: 175.0
  first_winch_bearing_deg: 20.0
discretization: {tether_elements: 10, leash_elements: 2}
wind: [[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]
leash_force: {mode: top, steady_N: [0.0, 0.0, 2178.2]}
simulation: {duration_s: 60.0, seed: 0}
controller: {name: none, rate_hz: 10.0}
