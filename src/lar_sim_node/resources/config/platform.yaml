# Instrument platform (section 3.4): a point mass with the drag of a sphere (eq. 3.22).
#
# Key                Unit   Meaning                                                  Source
# mass_kg            [kg]   platform mass with its instruments                        section 3.4 (17.9)
# diameter_m         [m]    diameter of the equivalent sphere = diameter of the plate  sections 2.5, 3.4 (0.8)
# drag_coefficient   [-]    C_Dsph of eq. 3.22                                        section 3.4 (0.4-0.15)
#
# Choice of drag_coefficient: section 3.4 gives C_Dsph between 0.4 and 0.15 depending on the
# Reynolds number (Wieselsberger's fixed sphere, section 4.3.2: 0.4 subcritical, 0.15
# supercritical). For the 0.8-m platform in a 1-10 m/s wind, Re = U D / nu = 5e4 - 5e5 with
# nu = 1.5e-5 m^2/s, mostly below the drag crisis (Re ~ 3e5), so the subcritical 0.4 is used.
# It is also the conservative (larger-drag) end of the range. The platform's drag is small
# next to the leash force and the tether tensions either way.

mass_kg: 17.9
diameter_m: 0.8
drag_coefficient: 0.4
