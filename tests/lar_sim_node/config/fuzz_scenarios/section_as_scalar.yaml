# a number where a section belongs
# expect: geometry: expected a mapping of keys, got 5
name: section_as_scalar
tether: plasma_5mm
leash: {name: leash_12mm, length_m: 160.0}
aerostat: {name: bob, model: prescribed}
geometry: 5
discretization: {tether_elements: 10, leash_elements: 2}
wind:
  speed_mps: 0.0
  turbulence_intensity: 0.0
leash_force: {mode: top, steady_N: [0.0, 0.0, 2178.2]}
simulation: {duration_s: 60.0, seed: 0}
controller: {name: none, rate_hz: 10.0}
