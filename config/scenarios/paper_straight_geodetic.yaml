# Scenario 'paper_straight_geodetic': paper_straight placed at a real datum, its waypoints as latitude/longitude
# ROS 2 parameter file: the nodes read it with --ros-args --params-file, the in-process runner
# (ship_mission.closed_loop) reads the same keys. Values equal the code defaults where they overlap,
# except where a comment says otherwise (test/test_scenarios.py checks both).
/**:
  ros__parameters:
    use_sim_time: true
    # The datum (origin of map, WGS 84): the southern part of the Aussenalster, Hamburg, a lake
    # basin about 1.6 km north-south and 0.7 km wide (OpenStreetMap: centre about 53.566 N,
    # 10.006 E); the route runs 440 m north from here, inside the basin.
    datum_lat_deg: 53.5615
    datum_lon_deg: 10.005
    datum_alt_m: 0.0

mission:
  ros__parameters:
    title: 'Paper section 6: straight legs, current 0.4 m/s along the path, at a geodetic datum'
    # Current: the paper says U_c = 0.4 m/s, beta_c = 180 deg. Flowing TOWARD 180 deg (south) it would cancel the ship's own 0.41 m/s; the paper's figures show the ship making good progress north, so we read 180 deg as the direction the current comes FROM: it flows toward 0 deg (north, along the path). See docs/scenarios.md, Ocean current.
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

waypoint_manager:
  ros__parameters:
    path_type: straight              # straight | hermite
    # (latitude, longitude) pairs [deg] of the paper's wpt1..wpt7 (paper_straight's waypoints_ned
    # about the datum; they load as those metres to within 1e-5 m)
    waypoints_geodetic: [53.5618593989, 10.0053018302, 53.5625781973, 10.0053772941, 53.5629375968, 10.0052716541, 53.5632969959, 10.0053320245, 53.5640157948, 10.0050754614, 53.5647345927, 10.0053018507, 53.5654533910, 10.0052716702]
    acceptance_radius: 6.5      # [m] R = 2 Lpp

vf_guidance:
  ros__parameters:
    guidance_law: vector_field  # vector_field | los | ilos | alos | nelson (the paper: vector_field)
    delta: 6.5                  # [m] Delta = 2 Lpp
    theta_0: 1.0                # theta(t, y_e) = theta_0 + theta_gain |y_e|  (paper: 1 + 0.4 |y_e|)
    theta_gain: 0.4             # [1/m]
    crab_source: measured       # measured | filtered | none (eq. 43: atan2(v, u) over ground)

heading_autopilot:
  ros__parameters:
    nomoto_k: 0.19              # [1/s] identified (python -m ship_sim.identification)
    nomoto_t: 8.9               # [s]
    k_d: 0.4                    # paper
    eta: 1.0                    # [rad/s] paper
    lam: 0.1                    # [rad/s] paper lambda
    phi: 1.0                    # [rad/s] tanh boundary layer
    delta_max: 0.6108652381980153   # [rad] 35 deg
