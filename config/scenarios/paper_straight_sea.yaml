# Scenario 'paper_straight_sea': paper_straight with realistic sensors and a moderate sea
# (docs/sensors_and_waves.md: the sensors at their model-scale defaults, a delay of one control
# period, GNSS dropouts; first-order wave yaw and sway and a slow drift; seed 19).
# ROS 2 parameter file: the nodes read it with --ros-args --params-file, the in-process runner
# (ship_mission.closed_loop) reads the same keys. Values equal the code defaults where they overlap,
# except where a comment says otherwise (test/test_scenarios.py checks both).
/**:
  ros__parameters:
    use_sim_time: true

mission:
  ros__parameters:
    title: 'Paper section 6: straight legs, current 0.4 m/s along the path, noisy sensors, moderate sea'
    # Current: the paper says U_c = 0.4 m/s, beta_c = 180 deg. Flowing TOWARD 180 deg (south) it would cancel the ship's own 0.41 m/s; the paper's figures show the ship making good progress north, so we read 180 deg as the direction the current comes FROM: it flows toward 0 deg (north, along the path). See README, Ocean current.
    time_limit: 1500.0          # [s] sim time after which the mission is aborted

ship_sim:
  ros__parameters:
    model_variant: literal        # literal | consistent (docs/plant.md)
    current_speed: 0.4           # [m/s] V_c
    current_direction_deg: 0.0   # [deg] beta_c, the direction the current flows TOWARD (NED)
    x0: 0.0                     # [m] north
    y0: 0.0                     # [m] east
    psi0_deg: 26.0              # [deg] initial heading (paper: 26 deg)
    u0: 0.41                    # [m/s] initial surge (paper: U0 = 0.41 m/s)
    desired_speed: 0.41         # [m/s] through the water, held constant (paper)
    rudder_limit: 0.6108652381980153   # [rad] 35 deg
    control_period: 0.1         # [s] 10 Hz control
    integration_step: 0.05      # [s] internal RK4 step
    # Sensors (ship_sim.sensors; the *_std keys stay at their model-scale defaults)
    seed: 19                    # the run's random numbers (compare_laws --seeds N: 19, 20, ...)
    sensor_noise: true          # RTK GNSS, fibre-optic compass and rate gyro, Froude-scaled 1:100
    sensor_delay: 0.1           # [s] one control period (1 s at full scale)
    gnss_loss_probability: 0.02 # single lost GNSS samples
    gnss_outage_rate: 0.01      # [1/s] one outage per 100 s (1000 s at full scale)
    gnss_outage_mean_duration: 1.0   # [s] (10 s at full scale)
    # Moderate sea (ship_sim.waves): sea state 4, T_p 8 s at full scale
    wave_yaw_rms_deg: 0.2       # [deg] first-order wave-induced yaw, RMS
    wave_sway_rms: 0.003        # [m] first-order wave-induced sway, RMS (0.3 m at full scale)
    wave_peak_period: 0.8       # [s] peak encounter period (8 s at full scale)
    wave_damping: 0.1           # lambda of the wave response
    drift_speed: 0.005          # [m/s] mean wave drift (0.05 m/s at full scale)
    drift_direction_deg: 90.0   # [deg] toward east, across the legs
    drift_speed_std: 0.002      # [m/s] slow fluctuation of the drift
    drift_time_constant: 10.0   # [s] (100 s at full scale)

waypoint_manager:
  ros__parameters:
    path_type: straight              # straight | hermite
    # (north, east) pairs [m], the paper's wpt1..wpt7
    waypoints_ned: [40.0, 20.0, 120.0, 25.0, 160.0, 18.0, 200.0, 22.0, 280.0, 5.0, 360.0, 20.0, 440.0, 18.0]
    acceptance_radius: 6.5      # [m] R = 2 Lpp

vf_guidance:
  ros__parameters:
    guidance_law: vector_field  # vector_field | los | ilos | alos | nelson (the paper: vector_field)
    delta: 6.5                  # [m] Delta = 2 Lpp
    theta_0: 1.0                # theta(t, y_e) = theta_0 + theta_gain |y_e|  (paper: 1 + 0.4 |y_e|)
    theta_gain: 0.4             # [1/m]
    # crab_source: filtered over 3 s in this sea (ship_mission.suite_config.SEA_DEFAULTS)

heading_autopilot:
  ros__parameters:
    nomoto_k: 0.19              # [1/s] identified (python -m ship_sim.identification)
    nomoto_t: 8.9               # [s]
    k_d: 0.4                    # paper
    eta: 1.0                    # [rad/s] paper
    lam: 0.1                    # [rad/s] paper lambda
    # In this sea the suite turns on the wave filter (notch at wave_peak_period, low-pass at
    # 0.3 rad/s), phi 20 rad/s and crab_source filtered (3 s): ship_mission.suite_config.SEA_DEFAULTS.
    delta_max: 0.6108652381980153   # [rad] 35 deg
