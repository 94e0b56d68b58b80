sim:
  real_time_factor: 1.0
  physics_hz: 500
  state_hz: 100
  stale_setpoint_s: 0.5
  ready_stable_s: 0.5
  start_yaw_deg: 0
  gusts: []
vehicle:
  mass_kg: 1.5
  size_m: [0.5, 0.5, 0.2]
  drag_n_per_mps: 0.2
  motor_tau_s: 0.05
  attitude_tau_s: 0.1
  yaw_tau_s: 0.3
  rate_tau_s: 0.02
  rate_max_dps: 220.0
  MPC_XY_CRUISE: 4.0
  MPC_XY_VEL_MAX: 12.0
  MPC_ACC_HOR: 5.0
  MPC_JERK_AUTO: 4.0
  MPC_Z_VEL_MAX_UP: 3.0
  MPC_Z_VEL_MAX_DN: 1.0
  MPC_ACC_UP_MAX: 4.0
  MPC_ACC_DOWN_MAX: 3.0
  MPC_YAWRAUTO_MAX: 45.0
  MPC_XY_ERR_MAX: 2.0
  MPC_XY_P: 0.95
  MPC_XY_VEL_P_ACC: 1.8
  MPC_XY_VEL_I_ACC: 0.4
  MPC_XY_VEL_D_ACC: 0.2
  MPC_Z_P: 1.0
  MPC_Z_VEL_P_ACC: 4.0
  MPC_Z_VEL_I_ACC: 2.0
  MPC_Z_VEL_D_ACC: 0.0
  MPC_TILTMAX_AIR: 45.0
  MPC_THR_HOVER: 0.5
  MPC_THR_MIN: 0.12
  MPC_THR_MAX: 1.0
  MPC_THR_XY_MARG: 0.3
camera:
  backend: exact
  width: 424
  height: 240
  hfov_deg: 87.0
  vfov_deg: 58.0
  rate_hz: 30.0
  min_range_m: 0.2
  max_range_m: 10.0
  mount_xyz_m: [0.1, 0.0, 0.0]
  mount_pitch_deg: 0.0
  mount_yaw_deg: 0.0
  threads: 1
  embree_cylinder_segments: 0
  noise:
    enabled: false
    subpixel: 0.08
    baseline_m: 0.05
    seed: 1
mapper:
  resolution_m: 0.2
  band_min_z: 3.5
  band_max_z: 6.5
  max_range_m: 10.0
  clear_no_return: true
  d_safe_m: 3.0
  d_corner_m: 6.0
  d_corner_step_m: 6.0
  max_growths: 4
  target_tolerance_m: 0.5
  inflation: square
  rim_width_m: 1.0
  unknown_as: free
  prob_hit: 0.7
  prob_miss: 0.4
  clamp_min: 0.12
  clamp_max: 0.97
  occupancy_threshold: 0.5
planner:
  preset: detour
  step_m: 10.0
  path_resolution_m: 0.0
  goal_bias: 0.1
  goal_connect_m: 1000.0
  max_iterations: 0
  time_budget_ms: 2
  stop_at_first_solution: false
  near_radius: shrinking
  near_radius_m: 7.0
  gamma_m: 40.0
  informed: true
  shortcut: true
  warm_start: true
  blocked_from: 30
  unknown_is_free: true
  max_rate_hz: 50
  max_failures_before_maximize: 3
  no_solution_ms_before_maximize: 500.0
master:
  increment_m: 3.0
  acceptance_m: 0.7
  blocked_value: 80
  rim_value: 30
  rim_weight: 0.8
  hysteresis_m: 1.0
  off_course_m: 1.5
  check_ahead_m: 8.0
  setpoint_lead_m: 8.0
  brake_accel: 5.0
  brake_jerk: 4.0
  brake_margin_m: 1.0
  stale_s: 0.5
  planner_silent_s: 1.0
  yaw_mode: flight_direction
  look_before_turn_deg: 35.0
  look_speed_mps: 1.0
  photo_tolerance_m: 1.0
  refly_missed: false
  refly_timeout_s: 60.0
  request_resend_s: 1.0
  planner_silent_s: 1.0
  escape_max_m: 1.5
supervisor:
  components: [sim, mapper, planner, master]
  respawn: [mapper, planner, master]
  timeout_s: 180
  ready_timeout_s: 60
  heartbeat_timeout_s: 1.0
  max_respawns: 3
  respawn_backoff_s: 0.5
  end_grace_s: 0.5
  record: true
  record_depth_images: true
  plots: true
mission:
  type: waypoints
  waypoints: [[0, 0, 5], [50, 0, 5]]
  cruise_speed: 4.0
  photo_spacing_m: 5.0
world:
  name: world2
  ground: true
  obstacles:
    - {type: box, name: U-wall back, center: [34.1, -0.1], size: [0.2, 41.8, 25]}
    - {type: box, name: U-wall arm +y, center: [30.6, 20.9], size: [17.2, 0.2, 25]}
    - {type: box, name: U-wall arm -y, center: [30.6, -21.1], size: [17.2, 0.2, 25]}
    - {type: box, name: U-wall arm +y thick, center: [24.5, 21.5], size: [5, 1, 25]}
    - {type: box, name: U-wall arm -y thick, center: [24.5, -21.7], size: [5, 1, 25]}
name: world2
seed: 1