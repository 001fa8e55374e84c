# Ship file: the Esso Osaka as the paper's Abkowitz model, read literally (docs/plant.md), at
# 1:100. The plant integrates the coefficients of ship_sim.esso_osaka (its code constants);
# the abkowitz table here is the same numbers as data (src/ship_sim/test/test_ship_file.py
# checks that they are equal). docs/ships.md.
name: esso_osaka_literal
title: Esso Osaka, the paper's Abkowitz model as printed (literal)
model_variant: literal
sources:
  particulars: the paper's source model (docs/plant.md), full scale L_pp 325 m at 1:100
  abkowitz: Abkowitz, M. A. (1980) Measurement of hydrodynamic characteristics from ship
    maneuvering trials by system identification, SNAME Transactions 88, 283-318 (Esso Osaka),
    as the paper prints them (docs/plant.md)
  actuators: the suite's defaults (rudder stop 35 deg; 2.33 deg/s full scale, 23.3 deg/s at 1:100)
  autopilot: the paper's sliding-mode gains with the Nomoto K, T identified on this plant
    (python -m ship_sim.identification)
particulars:
  lpp_m: 325.0
  full_scale_lpp_m: 325.0
  scale: 100.0
  breadth_m: 53.0
  draft_m: 21.73
  block_coefficient: 0.831
  x_g_m: 10.30
  propeller_diameter_m: 9.10
  rudder_area_m2: 119.817
abkowitz:
  M_P: 0.0181
  M_XUDOT: 0.0188
  M_YVDOT: 0.0352
  I_NRDOT: 0.00222
  X_VR_M: 0.0266
  X_VV: -0.006
  X_RR: 0.00515
  X_EE: -0.00224
  X_VVRR: -0.00715
  Y_0: 1.90e-6
  N_0: -0.00028
  Y_V: -0.0261
  Y_R: 0.00365
  Y_D: 0.00508
  Y_VRR: -0.0450
  Y_EEE: -0.00185
  N_V: -0.0105
  N_R: -0.00480
  N_D: -0.00283
  N_VRR: 0.00611
  N_EEE: 0.00116
  T_UU: -0.962e-5
  T_UN: -0.446e-5
  T_NN: 0.0309e-5
  C_R: 0.00226
actuators:
  rudder_limit_deg: 35.0
  rudder_rate_deg_s: 23.3
  rudder_time_constant_s: 0.1
  shaft_speed_max_rev_s: 15.0
autopilot:
  nomoto_k: 0.19
  nomoto_t: 8.9
  k_d: 0.4
  eta: 1.0
  lam: 0.1
  phi: 1.0
  identified: this plant, 10/10 zig-zag at 0.41 m/s (K 0.1939 1/s, T 8.92 s)
speeds:
  design_m_s: 0.41
  run_m_s: [0.41, 0.74]
