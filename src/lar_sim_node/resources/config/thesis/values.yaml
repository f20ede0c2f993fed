# The thesis' numbers used in any comparison, transcribed once from the thesis text
# ("Dynamics and Control of a Multi-Tethered Aerostat Positioning System").
# Layout:  <table_or_figure>:  {caption: "...", values: {<row>: {<col>: {value, unit}}}}
# Units as printed in the thesis (mm, N, kg, Hz, deg, ...); every entry says its unit.
# Read through lar_sim_node.studies.thesis.thesis_value(table, "row.col").
# "printed": the string as it appears in the seed text near the table's "anchor"
# (checked by tests/lar_sim_node/studies/test_thesis_values.py). An entry the text does not print
# (read off a figure, derived) has no "printed" and a "note" saying so; one printed in another
# unit keeps the printed string with its unit ("12 cm/s") and a note;
# when "printed" states the number ("0.17", "10^{6}", "a \pm bi", "peak at 2 Hz") the test checks it equals "value".

# --- S2: Tables 3.2, 4.1, 4.2, 4.4, 4.6, 4.7; Figures 3.7, 4.6 (studies added-mass, passive-statics, wind)
table_3_2:
  caption: "Table 3.2: Added mass and added moment of inertia for BOB"
  anchor: "Table 3.2:"
  values:
    m_ax: {value: 89.2, unit: kg, printed: "89.2"}
    m_ay: {value: 423.7, unit: kg, printed: "423.7"}
    m_az: {value: 423.7, unit: kg, printed: "423.7"}
    I_axx: {value: 0, unit: kg m^2, printed: "0"}
    I_ayy: {value: 4672, unit: kg m^2, printed: "4672"}
    I_azz: {value: 4672, unit: kg m^2, printed: "4672"}
table_4_1:
  caption: "Table 4.1: Summary of Spring 2004 test flights"
  anchor: "Table 4.1:"
  values:
    flight_1:
      base_radius: {value: 250, unit: m, printed: "250"}
      zenith: {value: 2, unit: deg, printed: "2"}
      azimuth: {value: -101, unit: deg, printed: "-101"}
      platform_height: {value: 175.4, unit: m, printed: "175.4"}
      net_lift: {value: 1913, unit: N, printed: "1913"}
    flight_2:
      base_radius: {value: 250, unit: m, printed: "250"}
      zenith: {value: 29, unit: deg, printed: "29"}
      azimuth: {value: -40, unit: deg, printed: "-40"}
      platform_height: {value: 155.7, unit: m, printed: "155.7"}
      net_lift: {value: 1717, unit: N, printed: "1717"}
    flight_3:
      base_radius: {value: 400, unit: m, printed: "400"}
      zenith: {value: 29, unit: deg, printed: "29"}
      azimuth: {value: -40, unit: deg, printed: "-40"}
      platform_height: {value: 150.2, unit: m, printed: "150.2"}
      net_lift: {value: 1825, unit: N, printed: "1825"}
    flight_4:
      base_radius: {value: 400, unit: m, printed: "400"}
      zenith: {value: 2, unit: deg, printed: "2"}
      azimuth: {value: -101, unit: deg, printed: "-101"}
      platform_height: {value: 172.8, unit: m, printed: "172.8"}
      net_lift: {value: 2325, unit: N, printed: "2325"}
table_4_2:
  caption: "Table 4.2: Test results for mean wind speed, turbulence intensity, aerostat and platform motion (standard deviation) and mean tether tension"
  anchor: "Table 4.2:"
  values:
    flight_1:
      wind_speed: {value: 4.94, unit: m/s, printed: "4.94"}
      wind_direction: {value: 185, unit: deg, printed: "185"}
      turbulence_intensity: {value: 0.14, unit: "-", printed: "0.14"}
      aerostat_horizontal_sigma: {value: 4.26, unit: m, printed: "4.26"}
      platform_horizontal_sigma: {value: 0.03, unit: m, printed: "0.03"}
      horizontal_reduction: {value: 99.3, unit: "%", printed: "99.3"}
      aerostat_vertical_sigma: {value: 0.41, unit: m, printed: "0.41"}
      platform_vertical_sigma: {value: 0.09, unit: m, printed: "0.09"}
      vertical_reduction: {value: 77.4, unit: "%", printed: "77.4"}
      T_L: {value: 2473, unit: N, printed: "2473"}
      T_1: {value: 1309, unit: N, printed: "1309"}
      T_2: {value: 975, unit: N, printed: "975"}
      T_3: {value: 805, unit: N, printed: "805"}
    flight_2:
      wind_speed: {value: 4.49, unit: m/s, printed: "4.49"}
      wind_direction: {value: 203, unit: deg, printed: "203"}
      turbulence_intensity: {value: 0.06, unit: "-", printed: "0.06"}
      aerostat_horizontal_sigma: {value: 3.31, unit: m, printed: "3.31"}
      platform_horizontal_sigma: {value: 0.93, unit: m, printed: "0.93"}
      horizontal_reduction: {value: 71.9, unit: "%", printed: "71.9"}
      aerostat_vertical_sigma: {value: 0.22, unit: m, printed: "0.22"}
      platform_vertical_sigma: {value: 0.21, unit: m, printed: "0.21"}
      vertical_reduction: {value: 5.5, unit: "%", printed: "5.5"}
      T_L: {value: 1849, unit: N, printed: "1849"}
      T_1: {value: 1036, unit: N, printed: "1036"}
      T_2: {value: 913, unit: N, printed: "913"}
      T_3: {value: 173, unit: N, printed: "173"}
    flight_3:
      wind_speed: {value: 3.15, unit: m/s, printed: "3.15"}
      wind_direction: {value: 174, unit: deg, printed: "174"}
      turbulence_intensity: {value: 0.10, unit: "-", printed: "0.10"}
      aerostat_horizontal_sigma: {value: 2.63, unit: m, printed: "2.63"}
      platform_horizontal_sigma: {value: 0.06, unit: m, printed: "0.06"}
      horizontal_reduction: {value: 97.7, unit: "%", printed: "97.7"}
      aerostat_vertical_sigma: {value: 0.17, unit: m, printed: "0.17"}
      platform_vertical_sigma: {value: 0.08, unit: m, printed: "0.08"}
      vertical_reduction: {value: 54.7, unit: "%", printed: "54.7"}
      T_L: {value: 1897, unit: N, printed: "1897"}
      T_1: {value: 1356, unit: N, printed: "1356"}
      T_2: {value: 1287, unit: N, printed: "1287"}
      T_3: {value: 717, unit: N, printed: "717"}
    flight_4:
      wind_speed: {value: 3.75, unit: m/s, printed: "3.75"}
      wind_direction: {value: 185, unit: deg, printed: "185"}
      turbulence_intensity: {value: 0.16, unit: "-", printed: "0.16"}
      aerostat_horizontal_sigma: {value: 3.32, unit: m, printed: "3.32"}
      platform_horizontal_sigma: {value: 0.03, unit: m, printed: "0.03"}
      horizontal_reduction: {value: 99.1, unit: "%", printed: "99.1"}
      aerostat_vertical_sigma: {value: 0.13, unit: m, printed: "0.13"}
      platform_vertical_sigma: {value: 0.10, unit: m, printed: "0.10"}
      vertical_reduction: {value: 29.1, unit: "%", printed: "29.1"}
      T_L: {value: 2627, unit: N, printed: "2627"}
      T_1: {value: 1238, unit: N, printed: "1238"}
      T_2: {value: 1193, unit: N, printed: "1193"}
      T_3: {value: 1091, unit: N, printed: "1091"}
table_4_4:
  caption: "Table 4.4: Comparison of experimental and simulated results for Flights 1 and 3"
  anchor: "Table 4.4:"
  values:
    flight_1:
      platform_sigma_x:
        exp: {value: 0.021, unit: m, printed: "0.021"}
        sim: {value: 0.020, unit: m, printed: "0.020"}
      platform_sigma_y:
        exp: {value: 0.030, unit: m, printed: "0.030"}
        sim: {value: 0.048, unit: m, printed: "0.048"}
      platform_sigma_z:
        exp: {value: 0.093, unit: m, printed: "0.093"}
        sim: {value: 0.085, unit: m, printed: "0.085"}
      x_a:
        exp: {value: -19.94, unit: m, printed: "-19.94"}
        sim: {value: -15.67, unit: m, printed: "-15.67"}
      y_a:
        exp: {value: -9.85, unit: m, printed: "-9.85"}
        sim: {value: -7.17, unit: m, printed: "-7.17"}
      z_a:
        exp: {value: 337.36, unit: m, printed: "337.36"}
        sim: {value: 337.73, unit: m, printed: "337.73"}
      aerostat_sigma_x:
        exp: {value: 3.13, unit: m, printed: "3.13"}
        sim: {value: 2.86, unit: m, printed: "2.86"}
      aerostat_sigma_y:
        exp: {value: 5.09, unit: m, printed: "5.09"}
        sim: {value: 7.68, unit: m, printed: "7.68"}
      aerostat_sigma_z:
        exp: {value: 0.411, unit: m, printed: "0.411"}
        sim: {value: 0.388, unit: m, printed: "0.388"}
      leash_angle:
        exp: {value: 6.9, unit: deg, printed: "6.9"}
        sim: {value: 5.7, unit: deg, printed: "5.7"}
      sigma_phi:
        exp: {value: 2.11, unit: deg, printed: "2.11"}
        sim: {value: 2.35, unit: deg, printed: "2.35"}
      sigma_theta:
        exp: {value: 1.10, unit: deg, printed: "1.10"}
        sim: {value: 0.96, unit: deg, printed: "0.96"}
      sigma_psi:
        exp: {value: 5.24, unit: deg, printed: "5.24"}
        sim: {value: 4.77, unit: deg, printed: "4.77"}
      T_L:
        exp: {value: 2473, unit: N, printed: "2473"}
        sim: {value: 2220, unit: N, printed: "2220"}
      sigma_T_L:
        exp: {value: 182, unit: N, printed: "182"}
        sim: {value: 190, unit: N, printed: "190"}
      sigma_T_1:
        exp: {value: 124, unit: N, printed: "124"}
        sim: {value: 130, unit: N, printed: "130"}
      sigma_T_2:
        exp: {value: 126, unit: N, printed: "126"}
        sim: {value: 136, unit: N, printed: "136"}
      sigma_T_3:
        exp: {value: 89, unit: N, printed: "89"}
        sim: {value: 113, unit: N, printed: "113"}
    flight_3:
      platform_sigma_x:
        exp: {value: 0.039, unit: m, printed: "0.039"}
        sim: {value: 0.047, unit: m, printed: "0.047"}
      platform_sigma_y:
        exp: {value: 0.042, unit: m, printed: "0.042"}
        sim: {value: 0.044, unit: m, printed: "0.044"}
      platform_sigma_z:
        exp: {value: 0.077, unit: m, printed: "0.077"}
        sim: {value: 0.105, unit: m, printed: "0.105"}
      x_a:
        exp: {value: 62.26, unit: m, printed: "62.26"}
        sim: {value: 57.43, unit: m, printed: "57.43"}
      y_a:
        exp: {value: -58.82, unit: m, printed: "-58.82"}
        sim: {value: -56.48, unit: m, printed: "-56.48"}
      z_a:
        exp: {value: 312.66, unit: m, printed: "312.66"}
        sim: {value: 312.57, unit: m, printed: "312.57"}
      aerostat_sigma_x:
        exp: {value: 2.33, unit: m, printed: "2.33"}
        sim: {value: 1.28, unit: m, printed: "1.28"}
      aerostat_sigma_y:
        exp: {value: 4.76, unit: m, printed: "4.76"}
        sim: {value: 3.15, unit: m, printed: "3.15"}
      aerostat_sigma_z:
        exp: {value: 0.170, unit: m, printed: "0.170"}
        sim: {value: 0.150, unit: m, printed: "0.150"}
      leash_angle:
        exp: {value: 1.9, unit: deg, printed: "1.9"}
        sim: {value: 3.1, unit: deg, printed: "3.1"}
      sigma_phi:
        exp: {value: 1.70, unit: deg, printed: "1.70"}
        sim: {value: 0.95, unit: deg, printed: "0.95"}
      sigma_theta:
        exp: {value: 0.59, unit: deg, printed: "0.59"}
        sim: {value: 0.40, unit: deg, printed: "0.40"}
      sigma_psi:
        exp: {value: 11.78, unit: deg, printed: "11.78"}
        sim: {value: 2.41, unit: deg, printed: "2.41"}
      T_L:
        exp: {value: 1897, unit: N, printed: "1897"}
        sim: {value: 1882, unit: N, printed: "1882"}
      sigma_T_L:
        exp: {value: 35, unit: N, printed: "35"}
        sim: {value: 50, unit: N, printed: "50"}
      sigma_T_1:
        exp: {value: 45, unit: N, printed: "45"}
        sim: {value: 55, unit: N, printed: "55"}
      sigma_T_2:
        exp: {value: 51, unit: N, printed: "51"}
        sim: {value: 61, unit: N, printed: "61"}
      sigma_T_3:
        exp: {value: 30, unit: N, printed: "30"}
        sim: {value: 33, unit: N, printed: "33"}
table_4_6:
  caption: "Table 4.6: Conditions for aerostat comparison simulations"
  anchor: "Table 4.6:"
  values:
    case_1:
      zenith: {value: 0, unit: deg, printed: "0"}
      azimuth: {value: 0, unit: deg, note: "printed '-' (undefined at zenith 0)"}
      wind_speed: {value: 5, unit: m/s, printed: "5", note: "height not stated"}
    case_2:
      zenith: {value: 0, unit: deg, printed: "0"}
      azimuth: {value: 0, unit: deg, note: "printed '-' (undefined at zenith 0)"}
      wind_speed: {value: 7, unit: m/s, printed: "7", note: "height not stated"}
    case_3:
      zenith: {value: 60, unit: deg, printed: "60"}
      azimuth: {value: 60, unit: deg, printed: "60"}
      wind_speed: {value: 5, unit: m/s, printed: "5", note: "height not stated"}
    case_4:
      zenith: {value: 60, unit: deg, printed: "60"}
      azimuth: {value: 60, unit: deg, printed: "60"}
      wind_speed: {value: 7, unit: m/s, printed: "7", note: "height not stated"}
table_4_7:
  caption: "Table 4.7: Comparison of simulated results for a spherical and streamlined aerostat"
  anchor: "Table 4.7:"
  values:
    case_1:
      sphere:
        platform_sigma_x: {value: 0.032, unit: m, printed: "0.032"}
        platform_sigma_y: {value: 0.042, unit: m, printed: "0.042"}
        platform_sigma_z: {value: 0.07, unit: m, printed: "0.07"}
        T_L: {value: 3742, unit: N, printed: "3742"}
        T_1: {value: 3006, unit: N, printed: "3006"}
        T_2: {value: 2292, unit: N, printed: "2292"}
        T_3: {value: 2301, unit: N, printed: "2301"}
        sigma_T_L: {value: 71, unit: N, printed: "71"}
        sigma_T_1: {value: 93, unit: N, printed: "93"}
        sigma_T_2: {value: 97, unit: N, printed: "97"}
        sigma_T_3: {value: 113, unit: N, printed: "113"}
      streamlined:
        platform_sigma_x: {value: 0.011, unit: m, printed: "0.011"}
        platform_sigma_y: {value: 0.030, unit: m, printed: "0.030"}
        platform_sigma_z: {value: 0.18, unit: m, printed: "0.18"}
        T_L: {value: 2974, unit: N, printed: "2974"}
        T_1: {value: 1991, unit: N, printed: "1991"}
        T_2: {value: 1879, unit: N, printed: "1879"}
        T_3: {value: 1873, unit: N, printed: "1873"}
        sigma_T_L: {value: 127, unit: N, printed: "127"}
        sigma_T_1: {value: 160, unit: N, printed: "160"}
        sigma_T_2: {value: 139, unit: N, printed: "139"}
        sigma_T_3: {value: 167, unit: N, printed: "167"}
    case_2:
      sphere:
        platform_sigma_x: {value: 0.052, unit: m, printed: "0.052"}
        platform_sigma_y: {value: 0.054, unit: m, printed: "0.054"}
        platform_sigma_z: {value: 0.12, unit: m, printed: "0.12"}
        T_L: {value: 3880, unit: N, printed: "3880"}
        T_1: {value: 3389, unit: N, printed: "3389"}
        T_2: {value: 2089, unit: N, printed: "2089"}
        T_3: {value: 2103, unit: N, printed: "2103"}
        sigma_T_L: {value: 141, unit: N, printed: "141"}
        sigma_T_1: {value: 164, unit: N, printed: "164"}
        sigma_T_2: {value: 153, unit: N, printed: "153"}
        sigma_T_3: {value: 176, unit: N, printed: "176"}
      streamlined:
        platform_sigma_x: {value: 0.023, unit: m, printed: "0.023"}
        platform_sigma_y: {value: 0.038, unit: m, printed: "0.038"}
        platform_sigma_z: {value: 0.33, unit: m, printed: "0.33"}
        T_L: {value: 3068, unit: N, printed: "3068"}
        T_1: {value: 2220, unit: N, printed: "2220"}
        T_2: {value: 1858, unit: N, printed: "1858"}
        T_3: {value: 1992, unit: N, printed: "1992"}
        sigma_T_L: {value: 313, unit: N, printed: "313"}
        sigma_T_1: {value: 274, unit: N, printed: "274"}
        sigma_T_2: {value: 266, unit: N, printed: "266"}
        sigma_T_3: {value: 298, unit: N, printed: "298"}
    case_3:
      sphere:
        platform_sigma_x: {value: 0.039, unit: m, printed: "0.039"}
        platform_sigma_y: {value: 0.061, unit: m, printed: "0.061"}
        platform_sigma_z: {value: 0.15, unit: m, printed: "0.15"}
        T_L: {value: 3730, unit: N, printed: "3730"}
        T_1: {value: 6008, unit: N, printed: "6008"}
        T_2: {value: 5395, unit: N, printed: "5395"}
        T_3: {value: 1794, unit: N, printed: "1794"}
        sigma_T_L: {value: 56, unit: N, printed: "56"}
        sigma_T_1: {value: 115, unit: N, printed: "115"}
        sigma_T_2: {value: 116, unit: N, printed: "116"}
        sigma_T_3: {value: 113, unit: N, printed: "113"}
      streamlined:
        platform_sigma_x: {value: 0.031, unit: m, printed: "0.031"}
        platform_sigma_y: {value: 0.055, unit: m, printed: "0.055"}
        platform_sigma_z: {value: 0.38, unit: m, printed: "0.38"}
        T_L: {value: 2964, unit: N, printed: "2964"}
        T_1: {value: 4336, unit: N, printed: "4336"}
        T_2: {value: 4239, unit: N, printed: "4239"}
        T_3: {value: 1343, unit: N, printed: "1343"}
        sigma_T_L: {value: 134, unit: N, printed: "134"}
        sigma_T_1: {value: 146, unit: N, printed: "146"}
        sigma_T_2: {value: 243, unit: N, printed: "243"}
        sigma_T_3: {value: 115, unit: N, printed: "115"}
    case_4:
      sphere:
        platform_sigma_x: {value: 0.051, unit: m, printed: "0.051"}
        platform_sigma_y: {value: 0.078, unit: m, printed: "0.078"}
        platform_sigma_z: {value: 0.31, unit: m, printed: "0.31"}
        T_L: {value: 3846, unit: N, printed: "3846"}
        T_1: {value: 6281, unit: N, printed: "6281"}
        T_2: {value: 5097, unit: N, printed: "5097"}
        T_3: {value: 1793, unit: N, printed: "1793"}
        sigma_T_L: {value: 120, unit: N, printed: "120"}
        sigma_T_1: {value: 232, unit: N, printed: "232"}
        sigma_T_2: {value: 219, unit: N, printed: "219"}
        sigma_T_3: {value: 154, unit: N, printed: "154"}
      streamlined:
        platform_sigma_x: {value: 0.044, unit: m, printed: "0.044"}
        platform_sigma_y: {value: 0.079, unit: m, printed: "0.079"}
        platform_sigma_z: {value: 0.66, unit: m, printed: "0.66"}
        T_L: {value: 3032, unit: N, printed: "3032"}
        T_1: {value: 4511, unit: N, printed: "4511"}
        T_2: {value: 4317, unit: N, printed: "4317"}
        T_3: {value: 1388, unit: N, printed: "1388"}
        sigma_T_L: {value: 233, unit: N, printed: "233"}
        sigma_T_1: {value: 433, unit: N, printed: "433"}
        sigma_T_2: {value: 425, unit: N, printed: "425"}
        sigma_T_3: {value: 175, unit: N, printed: "175"}
figure_3_7:
  caption: "Figure 3.7: Comparison of the turbulent intensity profiles (eq. 3.27, as printed)"
  anchor: "(3.27)"
  values:
    sigma_u_over_U:
      offset: {value: 0.35, unit: "-", printed: "0.35"}
      coefficient: {value: 0.0635, unit: "-", printed: "0.0635"}
      height_origin: {value: 10, unit: m, printed: "h - 10"}
      exponent: {value: 0.25, unit: "-", printed: "0.25"}
    sigma_v_over_sigma_u:
      offset: {value: 0.8, unit: "-", printed: "0.8"}
      height_scale: {value: 100, unit: m, printed: "{h}{100}"}
    sigma_w_over_sigma_u:
      offset: {value: 0.5, unit: "-", printed: "0.5"}
      height_scale: {value: 250, unit: m, printed: "{h}{250}"}
figure_4_6:
  caption: "Figure 4.6: PSD of the measured and simulated horizontal turbulence, along and transverse to the wind, Flights #1 and #3"
  anchor: "Figure 4.6:"
  values:
    high_frequency_slope: {value: -1.6666667, unit: "-", printed: "-5/3", note: "the text: measured and simulated spectra adhere to the -5/3 slope; no PSD values are printed"}


# ---- S3: bounce, linear-vs-nonlinear, chapter6-core (Tables 5.4, 6.1, 6.2, 6.4, 6.5; Figures 3.8, 5.1, 6.6, 6.8)
# Eigenvector entries of Table 5.4 are printed as "a ± bi" (the conjugate pair); re = a, im = b;
# "printed" is then the whole pair as the seed text writes it ("a \pm bi"), shared by re and im.
table_5_4:
  caption: "Table 5.4: Characteristics of vertical bounce mode (theta_ze = 0 deg, complete model, 186 states)"
  anchor: "Table 5.4:"
  values:
    eigenvalue:
      real: {value: -0.145, unit: 1/s, printed: "-0.145 \\pm 0.850i"}
      imag: {value: 0.850, unit: rad/s, printed: "-0.145 \\pm 0.850i"}
    frequency: {value: 0.137, unit: Hz, printed: "0.137", note: "printed as the damped natural frequency omega_d; numerically |lambda|/2pi = 0.1372 Hz (undamped), while Im(lambda)/2pi = 0.1353 Hz"}
    damping_ratio: {value: 0.17, unit: "-", printed: "0.17"}
    zp_over_zA: {value: 0.76, unit: "-", printed: "0.76", note: "text below the table: 0.0829/0.1093"}
    zA_magnitude: {value: 0.1093, unit: "-", printed: "0.1093", note: "text below the table (|z_A| of the table's -0.11 +- 0.0068i is 0.110)"}
    eigenvector:
      platform:
        xdot:
          re: {value: 0.001, unit: "-", printed: "0.001 \\pm 0.0001i"}
          im: {value: 0.0001, unit: "-", printed: "0.001 \\pm 0.0001i"}
        x:
          re: {value: 0.011, unit: "-", printed: "0.011 \\pm 0.0003i"}
          im: {value: 0.0003, unit: "-", printed: "0.011 \\pm 0.0003i"}
        ydot:
          re: {value: -0.001, unit: "-", printed: "-0.001 \\pm 0.0004i"}
          im: {value: 0.0004, unit: "-", printed: "-0.001 \\pm 0.0004i"}
        y:
          re: {value: 0.005, unit: "-", printed: "0.005"}
          im: {value: 0.0, unit: "-", note: "not printed: the table gives the real 0.005"}
        zdot:
          re: {value: 0.012, unit: "-", printed: "0.012\\pm 0.070i"}
          im: {value: 0.070, unit: "-", printed: "0.012\\pm 0.070i"}
        z:
          re: {value: -0.0829, unit: "-", printed: "-0.0829 \\pm 0.0002i"}
          im: {value: 0.0002, unit: "-", printed: "-0.0829 \\pm 0.0002i"}
      aerostat:
        xdot:
          re: {value: 0.0034, unit: "-", printed: "0.0034 \\pm 0.0005 i"}
          im: {value: 0.0005, unit: "-", printed: "0.0034 \\pm 0.0005 i"}
        x:
          re: {value: -0.0001, unit: "-", printed: "-0.0001 \\pm 0.0040i"}
          im: {value: 0.0040, unit: "-", printed: "-0.0001 \\pm 0.0040i"}
        ydot:
          re: {value: 0.0, unit: "-", printed: "0"}
          im: {value: 0.0, unit: "-", note: "not printed: the table gives the real 0"}
        y:
          re: {value: 0.0, unit: "-", printed: "0"}
          im: {value: 0.0, unit: "-", note: "not printed: the table gives the real 0"}
        zdot:
          re: {value: 0.010, unit: "-", printed: "0.010\\pm 0.094i"}
          im: {value: 0.094, unit: "-", printed: "0.010\\pm 0.094i"}
        z:
          re: {value: -0.11, unit: "-", printed: "-0.11 \\pm 0.0068i"}
          im: {value: 0.0068, unit: "-", printed: "-0.11 \\pm 0.0068i"}
    leash_5GPa:   # section 5.3, text after Table 5.4
      youngs_modulus: {value: 5.0e9, unit: Pa, printed: "E = 5 GPa", note: "printed in GPa"}
      damping_ratio: {value: 0.19, unit: "-", printed: "0.19"}
      zp_over_zA: {value: 0.49, unit: "-", printed: "0.49"}
    observed_band:   # section 5.3: "observed at 0.13 - 0.2 Hz"
      low: {value: 0.13, unit: Hz, printed: "0.13"}
      high: {value: 0.2, unit: Hz, printed: "0.2"}
figure_5_1:
  caption: "Figure 5.1: Bode plot, winch 1 -> payload position, theta_ze = 0 deg (section 5.2)"
  anchor: "Figure 5.1:"
  values:
    vertical_bounce_peak_measured: {value: 0.13, unit: Hz, printed: "peak near 0.13 Hz", note: "open-loop flight data, 'a peak near 0.13 Hz in the vertical Bode plot'"}
    vertical_high_peak_model: {value: 2.0, unit: Hz, printed: "peak at 2 Hz", note: "'the peak at 2 Hz, which crosses the 0-dB line' (model, overstated)"}
    highest_tested_frequency: {value: 2.5, unit: Hz, printed: "2.5 Hz"}
figure_3_8:
  caption: "Figure 3.8: linear vs nonlinear zero-input response of the platform (section 3.8.1)"
  anchor: "Figure 3.8:"
  values:
    wind_speed: {value: 5.0, unit: m/s, printed: "U = 5 m/s", note: "symmetric configuration, theta_ze = 0"}
    initial_offset: {value: 0.05, unit: m, printed: "0.05 m", note: "x0 of the platform position states 164, 166, 168"}
figure_6_6:
  caption: "Figure 6.6: nonlinear vs linear platform position, no control, May 27 leash force (section 6.2)"
  anchor: "Figure 6.6:"
  values:
    wind_speed: {value: 4.0, unit: m/s, printed: "\\approx 4 \\text{ m/s}", note: "May 27, 2005: 'high wind speed (approx. 4 m/s)'"}
figure_6_8:
  caption: "Figure 6.8: nonlinear vs linear platform position with the LQR, May 27 leash force (section 6.3.2)"
  anchor: "Figure 6.8:"
  values:
    q_output_weight: {value: 1.0e6, unit: 1/m^2, printed: "10^{6}", note: "Q diagonal with identical entries; the text gives no unit"}
    max_winch_speed: {value: 0.12, unit: m/s, printed: "12 cm/s", note: "'the winch velocities were below 12 cm/s' (printed in cm/s)"}
table_6_1:
  caption: "Table 6.1: sigma and maximum displacement (mm), discrete LQG regulator, no measurement noise"
  anchor: "Table 6.1:"
  values:
    none:
      sigma_x: {value: 4.2, unit: mm, printed: "4.2"}
      sigma_y: {value: 9.7, unit: mm, printed: "9.7"}
      sigma_z: {value: 66.1, unit: mm, printed: "66.1"}
      max_x: {value: 14.3, unit: mm, printed: "14.3"}
      max_y: {value: 26.3, unit: mm, printed: "26.3"}
      max_z: {value: 189.1, unit: mm, printed: "189.1"}
    lqg_10hz:
      sigma_x: {value: 3.6, unit: mm, printed: "3.6"}
      sigma_y: {value: 8.1, unit: mm, printed: "8.1"}
      sigma_z: {value: 19.1, unit: mm, printed: "19.1"}
      max_x: {value: 11.9, unit: mm, printed: "11.9"}
      max_y: {value: 21.5, unit: mm, printed: "21.5"}
      max_z: {value: 55.9, unit: mm, printed: "55.9"}
    lqg_100hz:
      sigma_x: {value: 0.8, unit: mm, printed: "0.8"}
      sigma_y: {value: 1.9, unit: mm, printed: "1.9"}
      sigma_z: {value: 5.0, unit: mm, printed: "5.0"}
      max_x: {value: 2.8, unit: mm, printed: "2.8"}
      max_y: {value: 5.0, unit: mm, printed: "5.0"}
      max_z: {value: 14.7, unit: mm, printed: "14.7"}
    lqg_2000hz:
      sigma_x: {value: 0.7, unit: mm, printed: "0.7"}
      sigma_y: {value: 1.6, unit: mm, printed: "1.6"}
      sigma_z: {value: 4.4, unit: mm, printed: "4.4"}
      max_x: {value: 2.4, unit: mm, printed: "2.4"}
      max_y: {value: 4.3, unit: mm, printed: "4.3"}
      max_z: {value: 13.0, unit: mm, printed: "13.0"}
table_6_2:
  caption: "Table 6.2: sigma and maximum displacement (mm), 10 Hz LQG and PID, no measurement noise"
  anchor: "Table 6.2:"
  values:
    lqg_10hz:
      sigma_x: {value: 3.6, unit: mm, printed: "3.6"}
      sigma_y: {value: 8.1, unit: mm, printed: "8.1"}
      sigma_z: {value: 19.1, unit: mm, printed: "19.1"}
      max_x: {value: 11.9, unit: mm, printed: "11.9"}
      max_y: {value: 21.5, unit: mm, printed: "21.5"}
      max_z: {value: 55.9, unit: mm, printed: "55.9"}
    pid_10hz:
      sigma_x: {value: 1.5, unit: mm, printed: "1.5"}
      sigma_y: {value: 3.1, unit: mm, printed: "3.1"}
      sigma_z: {value: 37.3, unit: mm, printed: "37.3"}
      max_x: {value: 4.7, unit: mm, printed: "4.7"}
      max_y: {value: 5.9, unit: mm, printed: "5.9"}
      max_z: {value: 93.5, unit: mm, printed: "93.5", note: "Table 6.4's bracket prints 92.4 for the same run"}
table_6_4:
  caption: "Table 6.4: sigma and maximum displacement (mm) with measurement noise (noise-free in brackets)"
  anchor: "Table 6.4:"
  values:
    lqg_10hz:
      noisy:
        sigma_x: {value: 3.4, unit: mm, printed: "3.4"}
        sigma_y: {value: 7.9, unit: mm, printed: "7.9"}
        sigma_z: {value: 19.9, unit: mm, printed: "19.9"}
        max_x: {value: 11.7, unit: mm, printed: "11.7"}
        max_y: {value: 21.3, unit: mm, printed: "21.3"}
        max_z: {value: 57.9, unit: mm, printed: "57.9"}
      noise_free:
        sigma_x: {value: 3.6, unit: mm, printed: "3.6"}
        sigma_y: {value: 8.1, unit: mm, printed: "8.1"}
        sigma_z: {value: 19.1, unit: mm, printed: "19.1"}
        max_x: {value: 11.9, unit: mm, printed: "11.9"}
        max_y: {value: 21.5, unit: mm, printed: "21.5"}
        max_z: {value: 55.9, unit: mm, printed: "55.9"}
    lqg_2000hz:
      noisy:
        sigma_x: {value: 1.4, unit: mm, printed: "1.4"}
        sigma_y: {value: 2.5, unit: mm, printed: "2.5"}
        sigma_z: {value: 6.9, unit: mm, printed: "6.9"}
        max_x: {value: 4.5, unit: mm, printed: "4.5"}
        max_y: {value: 7.2, unit: mm, printed: "7.2"}
        max_z: {value: 19.9, unit: mm, printed: "19.9"}
      noise_free:
        sigma_x: {value: 0.7, unit: mm, printed: "0.7"}
        sigma_y: {value: 1.6, unit: mm, printed: "1.6"}
        sigma_z: {value: 4.4, unit: mm, printed: "4.4"}
        max_x: {value: 2.4, unit: mm, printed: "2.4"}
        max_y: {value: 4.3, unit: mm, printed: "4.3"}
        max_z: {value: 13.0, unit: mm, printed: "13.0"}
    pid_10hz:
      noisy:
        sigma_x: {value: 1.8, unit: mm, printed: "1.8"}
        sigma_y: {value: 3.3, unit: mm, printed: "3.3"}
        sigma_z: {value: 37.7, unit: mm, printed: "37.7"}
        max_x: {value: 5.3, unit: mm, printed: "5.3"}
        max_y: {value: 7.7, unit: mm, printed: "7.7"}
        max_z: {value: 93.5, unit: mm, printed: "93.5"}
      noise_free:
        sigma_x: {value: 1.5, unit: mm, printed: "1.5"}
        sigma_y: {value: 3.1, unit: mm, printed: "3.1"}
        sigma_z: {value: 37.3, unit: mm, printed: "37.3"}
        max_x: {value: 4.7, unit: mm, printed: "4.7"}
        max_y: {value: 5.9, unit: mm, printed: "5.9"}
        max_z: {value: 92.4, unit: mm, printed: "92.4", note: "Table 6.2 prints 93.5 for the same noise-free run"}
table_6_5:
  caption: "Table 6.5: sigma and maximum displacement (mm), 10 Hz feedforward + feedback controllers"
  anchor: "Table 6.5:"
  values:
    ff_lqr:   # v = 0
      sigma_x: {value: 0.06, unit: mm, printed: "0.06"}
      sigma_y: {value: 0.1, unit: mm, printed: "0.1"}
      sigma_z: {value: 1.6, unit: mm, printed: "1.6"}
      max_x: {value: 0.2, unit: mm, printed: "0.2"}
      max_y: {value: 0.2, unit: mm, printed: "0.2"}
      max_z: {value: 5.6, unit: mm, printed: "5.6"}
    lqg:
      sigma_x: {value: 3.4, unit: mm, printed: "3.4"}
      sigma_y: {value: 7.9, unit: mm, printed: "7.9"}
      sigma_z: {value: 19.9, unit: mm, printed: "19.9"}
      max_x: {value: 11.7, unit: mm, printed: "11.7"}
      max_y: {value: 21.3, unit: mm, printed: "21.3"}
      max_z: {value: 57.9, unit: mm, printed: "57.9"}
    ff_lqg:
      sigma_x: {value: 0.4, unit: mm, printed: "0.4"}
      sigma_y: {value: 0.5, unit: mm, printed: "0.5"}
      sigma_z: {value: 1.7, unit: mm, printed: "1.7"}
      max_x: {value: 1.3, unit: mm, printed: "1.3"}
      max_y: {value: 1.3, unit: mm, printed: "1.3"}
      max_z: {value: 6.7, unit: mm, printed: "6.7"}
    pid:
      sigma_x: {value: 1.8, unit: mm, printed: "1.8"}
      sigma_y: {value: 3.3, unit: mm, printed: "3.3"}
      sigma_z: {value: 37.7, unit: mm, printed: "37.7"}
      max_x: {value: 5.3, unit: mm, printed: "5.3"}
      max_y: {value: 7.7, unit: mm, printed: "7.7"}
      max_z: {value: 92.4, unit: mm, printed: "92.4", note: "as printed for the noisy PID (v = No); Table 6.4 prints 93.5 with noise and 92.4 without"}
    ff_pid:
      sigma_x: {value: 0.8, unit: mm, printed: "0.8"}
      sigma_y: {value: 1.1, unit: mm, printed: "1.1"}
      sigma_z: {value: 6.8, unit: mm, printed: "6.8"}
      max_x: {value: 2.9, unit: mm, printed: "2.9"}
      max_y: {value: 3.3, unit: mm, printed: "3.3"}
      max_z: {value: 20.3, unit: mm, printed: "20.3"}
