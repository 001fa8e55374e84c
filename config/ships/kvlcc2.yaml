# Ship file: the KVLCC2 tanker, the 7.00 m model of the MMG standard method's own example
# (Yasukawa and Yoshimura 2015), with its published coefficients. docs/ships.md.
name: kvlcc2
title: KVLCC2, 7 m model, MMG standard method (Yasukawa and Yoshimura 2015)
model_variant: mmg
sources:
  particulars: Yasukawa, H., Yoshimura, Y. (2015) Introduction of MMG standard method for ship
    maneuvering predictions, J. Mar. Sci. Technol. 20, 37-52, principal particulars of KVLCC2
    (full scale 320 m and the 7.00 m model)
  mmg: Yasukawa and Yoshimura (2015), hydrodynamic force coefficients and interaction
    parameters of KVLCC2 (the polynomial hull of eq. 8, the wake of eq. 16, the rudder of
    eqs. 21-27)
  actuators: rudder stop 35 deg; rudder rate 2.32 deg/s full scale (SOLAS II-1/29.3.2, 35 deg one
    side to 30 deg the other in 28 s), Froude-scaled to the model (x sqrt(320 / 7))
  wind: none published with the MMG coefficients; the plant's wind force (ship_sim.wind) is the
    Esso Osaka's Blendermann tanker for every hull
  autopilot: the paper's sliding-mode gains with the Nomoto K, T identified on this hull
    (python -m ship_sim.autopilot_tuning kvlcc2)
particulars:                    # of the 7.00 m model
  lpp_m: 7.0
  full_scale_lpp_m: 320.0
  scale: 45.714285714285715     # 320 m / 7 m: the plant is the 7 m model
  breadth_m: 1.27
  draft_m: 0.46
  displacement_m3: 3.27
  x_g_m: 0.25
  block_coefficient: 0.810
  propeller_diameter_m: 0.216
  rudder_height_m: 0.345
  rudder_area_m2: 0.0539
mmg:
  hull_form: polynomial
  m_x: 0.022
  m_y: 0.223
  k_zz_L: 0.25                  # I_zG = m (0.25 L)^2
  J_z: 0.011
  R_0: 0.022
  X_vv: -0.040
  X_vr: 0.002
  X_rr: 0.011
  X_vvvv: 0.771
  Y_v: -0.315
  Y_r: 0.083
  Y_vvv: -1.607
  Y_vvr: 0.379
  Y_vrr: -0.391
  Y_rrr: 0.008
  N_v: -0.137
  N_r: -0.049
  N_vvv: -0.030
  N_vvr: -0.294
  N_vrr: 0.055
  N_rrr: -0.013
  k_0: 0.2931
  k_1: -0.2753
  k_2: -0.1385
  t_P: 0.220
  w_P0: 0.40
  wake: yasukawa                # (1 - w_P) / (1 - w_P0) = 1 + (1 - exp(-C_1 |beta_P|)) (C_2 - 1)
  C_1: 2.0
  C_2_pos: 1.6                  # beta_P > 0
  C_2_neg: 1.1
  x_P: -0.48
  t_R: 0.387
  a_H: 0.312
  x_H: -0.464
  x_R: -0.5
  l_R: -0.710
  kappa: 0.50
  epsilon: 1.09
  f_alpha: 2.747
  gamma_R_pos: 0.395            # beta_R < 0, i.e. v + l_R r > 0
  gamma_R_neg: 0.640
  gamma_R_switch: l_R
actuators:                      # at the plant's scale (the 7 m model)
  rudder_limit_deg: 35.0
  rudder_rate_deg_s: 15.69
  rudder_time_constant_s: 0.1
  shaft_speed_max_rev_s: 40.0
autopilot:
  nomoto_k: 0.19
  nomoto_t: 8.9
  k_d: 0.4
  eta: 1.0
  lam: 0.1
  phi: 1.0
  identified: not yet (the Esso Osaka literal plant's K, T)
speeds:
  design_m_s: 1.179             # Fn 0.142, the standard method's approach speed
  run_m_s: [1.179]
