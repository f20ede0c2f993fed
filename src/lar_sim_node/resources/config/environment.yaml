# Gravity and atmosphere, shared by every model (no literals in the physics code).
#
# Key             Unit       Meaning                                    Source
# g_mps2          [m/s^2]    gravitational acceleration                  9.81: reproduces Table 3.3
#                                                                        (2178.2 N = 6442.6 N - 434.7 kg * 9.81)
# rho_air_kg_m3   [kg/m^3]   air density, uniform over the ~350 m column  1.2: not given by the thesis; the
#                                                                        customary engineering value (ISA sea
#                                                                        level 1.225; at DRAO's ~545 m
#                                                                        elevation ISA gives ~1.16, cold
#                                                                        mornings more). Table 3.3's buoyancy,
#                                                                        6442.6 N over 530 m^3, implies ~1.24.

g_mps2: 9.81
rho_air_kg_m3: 1.2
