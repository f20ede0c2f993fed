# Winch drives (Bosch Rexroth PPC + MHD090 servomotors, sections 2.6-2.7), as one record for all winches.
#
# Key              Unit      Meaning                                                     Source
# zeta             [-]       damping ratio of the drive's velocity response (eq. 6.3)     section 6.2.1 (0.44)
# omega_n_rad_s    [rad/s]   natural frequency of the velocity response (eq. 6.3)         section 6.2.1 (200)
# max_speed_mps    [m/s]     payout speed limit                                           section 6.3.2 (0.23: "23 cm/s capability")
# max_accel_mps2   [m/s^2]   payout acceleration limit                                    section 6.3.2 (approx. 5)
# rate_hz          [Hz]      update rate of the drive's internal loop                    section 2.7 (500)
# watchdog_s       [s]       command timeout before the drive ramps to zero speed         not in the thesis: a
#                            (within max_accel_mps2)                                      safety choice of ours (0.5)

zeta: 0.44
omega_n_rad_s: 200.0
max_speed_mps: 0.23
max_accel_mps2: 5.0
rate_hz: 500.0
watchdog_s: 0.5
