# a 2.5 kB alias bomb (9 levels of 9 aliases: 9^9 values if expanded)
# expect: anchors and aliases \(&name, \*name, <<\) are not allowed
name: alias_bomb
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
wind:
  lol0: &level_0_of_nine_aliases ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]
  lol1: &level_1_of_nine_aliases [*level_0_of_nine_aliases,*level_0_of_nine_aliases,*level_0_of_nine_aliases,*level_0_of_nine_aliases,*level_0_of_nine_aliases,*level_0_of_nine_aliases,*level_0_of_nine_aliases,*level_0_of_nine_aliases,*level_0_of_nine_aliases]
  lol2: &level_2_of_nine_aliases [*level_1_of_nine_aliases,*level_1_of_nine_aliases,*level_1_of_nine_aliases,*level_1_of_nine_aliases,*level_1_of_nine_aliases,*level_1_of_nine_aliases,*level_1_of_nine_aliases,*level_1_of_nine_aliases,*level_1_of_nine_aliases]
  lol3: &level_3_of_nine_aliases [*level_2_of_nine_aliases,*level_2_of_nine_aliases,*level_2_of_nine_aliases,*level_2_of_nine_aliases,*level_2_of_nine_aliases,*level_2_of_nine_aliases,*level_2_of_nine_aliases,*level_2_of_nine_aliases,*level_2_of_nine_aliases]
  lol4: &level_4_of_nine_aliases [*level_3_of_nine_aliases,*level_3_of_nine_aliases,*level_3_of_nine_aliases,*level_3_of_nine_aliases,*level_3_of_nine_aliases,*level_3_of_nine_aliases,*level_3_of_nine_aliases,*level_3_of_nine_aliases,*level_3_of_nine_aliases]
  lol5: &level_5_of_nine_aliases [*level_4_of_nine_aliases,*level_4_of_nine_aliases,*level_4_of_nine_aliases,*level_4_of_nine_aliases,*level_4_of_nine_aliases,*level_4_of_nine_aliases,*level_4_of_nine_aliases,*level_4_of_nine_aliases,*level_4_of_nine_aliases]
  lol6: &level_6_of_nine_aliases [*level_5_of_nine_aliases,*level_5_of_nine_aliases,*level_5_of_nine_aliases,*level_5_of_nine_aliases,*level_5_of_nine_aliases,*level_5_of_nine_aliases,*level_5_of_nine_aliases,*level_5_of_nine_aliases,*level_5_of_nine_aliases]
  lol7: &level_7_of_nine_aliases [*level_6_of_nine_aliases,*level_6_of_nine_aliases,*level_6_of_nine_aliases,*level_6_of_nine_aliases,*level_6_of_nine_aliases,*level_6_of_nine_aliases,*level_6_of_nine_aliases,*level_6_of_nine_aliases,*level_6_of_nine_aliases]
  lol8: &level_8_of_nine_aliases [*level_7_of_nine_aliases,*level_7_of_nine_aliases,*level_7_of_nine_aliases,*level_7_of_nine_aliases,*level_7_of_nine_aliases,*level_7_of_nine_aliases,*level_7_of_nine_aliases,*level_7_of_nine_aliases,*level_7_of_nine_aliases]
  speed_mps: *level_8_of_nine_aliases
  turbulence_intensity: 0.0
leash_force: {mode: top, steady_N: [0.0, 0.0, 2178.2]}
simulation: {duration_s: 60.0, seed: 0}
controller: {name: none, rate_hz: 10.0}
