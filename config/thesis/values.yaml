# The thesis' numbers used in any comparison, transcribed once from the thesis text
# ("Dynamics and Control of a Multi-Tethered Aerostat Positioning System").
# Layout:  <table_or_figure>:  {caption: "...", values: {<row>: {<col>: {value, unit}}}}
# Units as printed in the thesis (mm, N, kg, Hz, deg, ...); every entry says its unit.
# Read through lar_sim_node.studies.thesis.thesis_value(table, "row.col").

# ---- S3: bounce, linear-vs-nonlinear, chapter6-core (Tables 5.4, 6.1, 6.2, 6.4, 6.5; Figures 3.8, 5.1, 6.6, 6.8)
# Eigenvector entries of Table 5.4 are printed as "a ± bi" (the conjugate pair); re = a, im = b.
table_5_4:
  caption: "Table 5.4: Characteristics of vertical bounce mode (theta_ze = 0 deg, complete model, 186 states)"
  values:
    eigenvalue: {real: {value: -0.145, unit: 1/s}, imag: {value: 0.850, unit: rad/s}}
    frequency: {value: 0.137, unit: Hz, note: "damped natural frequency omega_d"}
    damping_ratio: {value: 0.17, unit: "-"}
    zp_over_zA: {value: 0.76, unit: "-", note: "text below the table: 0.0829/0.1093"}
    zA_magnitude: {value: 0.1093, unit: "-", note: "text below the table"}
    eigenvector:
      platform:
        xdot: {re: {value: 0.001, unit: "-"}, im: {value: 0.0001, unit: "-"}}
        x: {re: {value: 0.011, unit: "-"}, im: {value: 0.0003, unit: "-"}}
        ydot: {re: {value: -0.001, unit: "-"}, im: {value: 0.0004, unit: "-"}}
        y: {re: {value: 0.005, unit: "-"}, im: {value: 0.0, unit: "-"}}
        zdot: {re: {value: 0.012, unit: "-"}, im: {value: 0.070, unit: "-"}}
        z: {re: {value: -0.0829, unit: "-"}, im: {value: 0.0002, unit: "-"}}
      aerostat:
        xdot: {re: {value: 0.0034, unit: "-"}, im: {value: 0.0005, unit: "-"}}
        x: {re: {value: -0.0001, unit: "-"}, im: {value: 0.0040, unit: "-"}}
        ydot: {re: {value: 0.0, unit: "-"}, im: {value: 0.0, unit: "-"}}
        y: {re: {value: 0.0, unit: "-"}, im: {value: 0.0, unit: "-"}}
        zdot: {re: {value: 0.010, unit: "-"}, im: {value: 0.094, unit: "-"}}
        z: {re: {value: -0.11, unit: "-"}, im: {value: 0.0068, unit: "-"}}
    leash_5GPa:   # section 5.3, text after Table 5.4
      youngs_modulus: {value: 5.0e9, unit: Pa}
      damping_ratio: {value: 0.19, unit: "-"}
      zp_over_zA: {value: 0.49, unit: "-"}
    observed_band:   # section 5.3: "observed at 0.13 - 0.2 Hz"
      low: {value: 0.13, unit: Hz}
      high: {value: 0.2, unit: Hz}
figure_5_1:
  caption: "Figure 5.1: Bode plot, winch 1 -> payload position, theta_ze = 0 deg (section 5.2)"
  values:
    vertical_bounce_peak_measured: {value: 0.13, unit: Hz, note: "open-loop flight data, 'a peak near 0.13 Hz in the vertical Bode plot'"}
    vertical_high_peak_model: {value: 2.0, unit: Hz, note: "'the peak at 2 Hz, which crosses the 0-dB line' (model, overstated)"}
    highest_tested_frequency: {value: 2.5, unit: Hz}
figure_3_8:
  caption: "Figure 3.8: linear vs nonlinear zero-input response of the platform (section 3.8.1)"
  values:
    wind_speed: {value: 5.0, unit: m/s, note: "symmetric configuration, theta_ze = 0"}
    initial_offset: {value: 0.05, unit: m, note: "x0 of the platform position states 164, 166, 168"}
figure_6_6:
  caption: "Figure 6.6: nonlinear vs linear platform position, no control, May 27 leash force (section 6.2)"
  values:
    wind_speed: {value: 4.0, unit: m/s, note: "May 27, 2005: 'high wind speed (approx. 4 m/s)'"}
figure_6_8:
  caption: "Figure 6.8: nonlinear vs linear platform position with the LQR, May 27 leash force (section 6.3.2)"
  values:
    q_output_weight: {value: 1.0e6, unit: 1/m^2}
    max_winch_speed: {value: 0.12, unit: m/s, note: "'the winch velocities were below 12 cm/s'"}
table_6_1:
  caption: "Table 6.1: sigma and maximum displacement (mm), discrete LQG regulator, no measurement noise"
  values:
    none:
      sigma_x: {value: 4.2, unit: mm}
      sigma_y: {value: 9.7, unit: mm}
      sigma_z: {value: 66.1, unit: mm}
      max_x: {value: 14.3, unit: mm}
      max_y: {value: 26.3, unit: mm}
      max_z: {value: 189.1, unit: mm}
    lqg_10hz:
      sigma_x: {value: 3.6, unit: mm}
      sigma_y: {value: 8.1, unit: mm}
      sigma_z: {value: 19.1, unit: mm}
      max_x: {value: 11.9, unit: mm}
      max_y: {value: 21.5, unit: mm}
      max_z: {value: 55.9, unit: mm}
    lqg_100hz:
      sigma_x: {value: 0.8, unit: mm}
      sigma_y: {value: 1.9, unit: mm}
      sigma_z: {value: 5.0, unit: mm}
      max_x: {value: 2.8, unit: mm}
      max_y: {value: 5.0, unit: mm}
      max_z: {value: 14.7, unit: mm}
    lqg_2000hz:
      sigma_x: {value: 0.7, unit: mm}
      sigma_y: {value: 1.6, unit: mm}
      sigma_z: {value: 4.4, unit: mm}
      max_x: {value: 2.4, unit: mm}
      max_y: {value: 4.3, unit: mm}
      max_z: {value: 13.0, unit: mm}
table_6_2:
  caption: "Table 6.2: sigma and maximum displacement (mm), 10 Hz LQG and PID, no measurement noise"
  values:
    lqg_10hz:
      sigma_x: {value: 3.6, unit: mm}
      sigma_y: {value: 8.1, unit: mm}
      sigma_z: {value: 19.1, unit: mm}
      max_x: {value: 11.9, unit: mm}
      max_y: {value: 21.5, unit: mm}
      max_z: {value: 55.9, unit: mm}
    pid_10hz:
      sigma_x: {value: 1.5, unit: mm}
      sigma_y: {value: 3.1, unit: mm}
      sigma_z: {value: 37.3, unit: mm}
      max_x: {value: 4.7, unit: mm}
      max_y: {value: 5.9, unit: mm}
      max_z: {value: 93.5, unit: mm, note: "Table 6.4's bracket prints 92.4 for the same run"}
table_6_4:
  caption: "Table 6.4: sigma and maximum displacement (mm) with measurement noise (noise-free in brackets)"
  values:
    lqg_10hz:
      noisy:
        sigma_x: {value: 3.4, unit: mm}
        sigma_y: {value: 7.9, unit: mm}
        sigma_z: {value: 19.9, unit: mm}
        max_x: {value: 11.7, unit: mm}
        max_y: {value: 21.3, unit: mm}
        max_z: {value: 57.9, unit: mm}
      noise_free:
        sigma_x: {value: 3.6, unit: mm}
        sigma_y: {value: 8.1, unit: mm}
        sigma_z: {value: 19.1, unit: mm}
        max_x: {value: 11.9, unit: mm}
        max_y: {value: 21.5, unit: mm}
        max_z: {value: 55.9, unit: mm}
    lqg_2000hz:
      noisy:
        sigma_x: {value: 1.4, unit: mm}
        sigma_y: {value: 2.5, unit: mm}
        sigma_z: {value: 6.9, unit: mm}
        max_x: {value: 4.5, unit: mm}
        max_y: {value: 7.2, unit: mm}
        max_z: {value: 19.9, unit: mm}
      noise_free:
        sigma_x: {value: 0.7, unit: mm}
        sigma_y: {value: 1.6, unit: mm}
        sigma_z: {value: 4.4, unit: mm}
        max_x: {value: 2.4, unit: mm}
        max_y: {value: 4.3, unit: mm}
        max_z: {value: 13.0, unit: mm}
    pid_10hz:
      noisy:
        sigma_x: {value: 1.8, unit: mm}
        sigma_y: {value: 3.3, unit: mm}
        sigma_z: {value: 37.7, unit: mm}
        max_x: {value: 5.3, unit: mm}
        max_y: {value: 7.7, unit: mm}
        max_z: {value: 93.5, unit: mm}
      noise_free:
        sigma_x: {value: 1.5, unit: mm}
        sigma_y: {value: 3.1, unit: mm}
        sigma_z: {value: 37.3, unit: mm}
        max_x: {value: 4.7, unit: mm}
        max_y: {value: 5.9, unit: mm}
        max_z: {value: 92.4, unit: mm}
table_6_5:
  caption: "Table 6.5: sigma and maximum displacement (mm), 10 Hz feedforward + feedback controllers"
  values:
    ff_lqr:   # v = 0
      sigma_x: {value: 0.06, unit: mm}
      sigma_y: {value: 0.1, unit: mm}
      sigma_z: {value: 1.6, unit: mm}
      max_x: {value: 0.2, unit: mm}
      max_y: {value: 0.2, unit: mm}
      max_z: {value: 5.6, unit: mm}
    lqg:
      sigma_x: {value: 3.4, unit: mm}
      sigma_y: {value: 7.9, unit: mm}
      sigma_z: {value: 19.9, unit: mm}
      max_x: {value: 11.7, unit: mm}
      max_y: {value: 21.3, unit: mm}
      max_z: {value: 57.9, unit: mm}
    ff_lqg:
      sigma_x: {value: 0.4, unit: mm}
      sigma_y: {value: 0.5, unit: mm}
      sigma_z: {value: 1.7, unit: mm}
      max_x: {value: 1.3, unit: mm}
      max_y: {value: 1.3, unit: mm}
      max_z: {value: 6.7, unit: mm}
    pid:
      sigma_x: {value: 1.8, unit: mm}
      sigma_y: {value: 3.3, unit: mm}
      sigma_z: {value: 37.7, unit: mm}
      max_x: {value: 5.3, unit: mm}
      max_y: {value: 7.7, unit: mm}
      max_z: {value: 92.4, unit: mm}
    ff_pid:
      sigma_x: {value: 0.8, unit: mm}
      sigma_y: {value: 1.1, unit: mm}
      sigma_z: {value: 6.8, unit: mm}
      max_x: {value: 2.9, unit: mm}
      max_y: {value: 3.3, unit: mm}
      max_z: {value: 20.3, unit: mm}
