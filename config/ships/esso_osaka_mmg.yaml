# Ship file: the Esso Osaka as the MMG model of its 3.0 m free-running model (ship_sim.mmg),
# Froude-scaled to 3.25 m (1:100 of the 325 m tanker). These numbers are those the code's
# defaults hold (ship_sim.mmg, ship_sim.esso_osaka.ShipParams, ship_sim.wind):
# src/ship_sim/test/test_ship_file.py checks that they are equal. docs/ships.md.
name: esso_osaka_mmg
title: Esso Osaka, MMG model of the 3.0 m free-running model (Miyauchi et al. 2022)
model_variant: mmg
sources:
  particulars: Miyauchi et al. (2022), J. Mar. Sci. Technol. 27, 1065-1083, Table 1; full scale L_pp 325 m (the paper's 1:100 scenario, docs/plant.md)
  mmg: Miyauchi et al. (2022), Table 3 (coefficients identified from the FRT-DS-ESSO
    free-running tests); equations of Yasukawa, H., Yoshimura, Y. (2015) Introduction of MMG
    standard method for ship maneuvering predictions, J. Mar. Sci. Technol. 20, 37-52, with
    Yoshimura's low-speed cross-flow hull form
  actuators: the suite's defaults (rudder stop 35 deg; 2.33 deg/s full scale, 23.3 deg/s at 1:100)
  wind: Blendermann, W. (1994) Parameter identification of wind loads on ships, J. Wind Eng.
    Ind. Aerodyn. 51, 339-351 (loaded tanker), with the windage areas of the tested model
    (FRT-DS-ESSO); fujiwara is the Fujiwara-method wind geometry of this model as the authors'
    simulator publishes it (NAOE-5thLab/mmg-1p1r-simulator, input table of the 3 m model; the
    numbers as facts, CC BY-NC 4.0) for Fujiwara, T., Ueno, M., Nimura, T. (1998) Estimation
    of wind forces and moments acting on ships, J. Soc. Nav. Archit. Japan 183, 77-90
  autopilot: the paper's sliding-mode gains (k_d, eta, lam, phi) with the Nomoto K, T
    identified on the literal plant (python -m ship_sim.identification)
particulars:                    # of the 3.0 m model the coefficients belong to
  lpp_m: 3.0
  full_scale_lpp_m: 325.0
  scale: 100.0                  # the plant: 325 m / 100 = 3.25 m
  breadth_m: 0.48925
  draft_m: 0.20114
  mass_prime: 0.27078           # m / (rho/2 L^2 d)
  x_g_L: 0.03119
  propeller_diameter_m: 0.084
  rudder_area_m2: 0.01063
  rudder_aspect_ratio: 1.539
mmg:
  hull_form: crossflow
  m_x: 0.0467
  m_y: 0.2579
  I_zG_plus_J_z: 0.0286         # on rho/2 L^4 d
  X_0F: -0.02139
  X_0A: -0.03189
  X_vr: -0.0081
  Y_v: -0.3728
  Y_r: 0.116
  N_v: -0.1458
  N_r: -0.04849
  C_D: 0.9665
  C_rY: 2.217
  C_rN: 0.8097
  k_0: 0.3278
  k_1: -0.3323
  k_2: -0.156
  t_P: 0.22
  w_P0: 0.614
  wake: miyauchi                # 1 - w_P = 1 - w_P0 + tau_P |beta_P| + C_P beta_P^2
  tau_P: 0.871
  C_P: -0.359
  x_P: -0.517
  t_R: 0.19
  a_H: 0.393
  x_H: -0.45
  x_R: -0.5
  l_R: -1.08
  k_x: 0.288                    # kappa = k_x / epsilon
  epsilon: 1.42
  gamma_R_pos: 0.3506           # where v + x_R r >= 0 (as identified)
  gamma_R_neg: 0.4406
  gamma_R_switch: x_R
actuators:                      # at the plant's scale
  rudder_limit_deg: 35.0
  rudder_rate_deg_s: 23.3
  rudder_time_constant_s: 0.1
  shaft_speed_max_rev_s: 15.0
wind:
  model: blendermann_tanker
  frontal_area_m2: 0.135        # of the 3.0 m model (scaled with L^2)
  lateral_area_m2: 0.520
  lateral_centroid_L: 0.0       # assumed midship by the plant; Fujiwara's LCW below is -0.00433 L
  CD_t: 0.70
  CD_lAF_ahead: 0.90
  CD_lAF_astern: 0.55
  delta: 0.40
  fujiwara:                     # published geometry of the 3.0 m model [m, m^2], not used by the plant
    A_T: 0.13544
    A_L: 0.52038
    AOD: 0.1423
    LCW: -0.01299
    LCBR: -0.06209
    HBR: 0.294
    HC: 0.10359
    SBW: 0.48925
    rho_air: 1.166
autopilot:
  nomoto_k: 0.19
  nomoto_t: 8.9
  k_d: 0.4
  eta: 1.0
  lam: 0.1
  phi: 1.0
  identified: literal plant, 10/10 zig-zag at 0.41 m/s
speeds:
  design_m_s: 0.41              # the paper's scenario
  run_m_s: [0.41, 0.74]
