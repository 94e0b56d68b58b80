# Simulated multicopter (detour-sim): airframe and PX4 parameters. Keys starting with MPC_ are
# PX4's own parameter names, in PX4's units; values are the paper's where it gives them
# (MPC_JERK_AUTO 4, MPC_ACC_HOR 5), PX4 defaults otherwise. Loaded by sim/vehicle.hpp (struct
# VehicleParams). MPC_XY_CRUISE is not set here: it follows mission.cruise_speed unless a scenario
# sets it; the master's braking distance uses MPC_ACC_HOR and MPC_JERK_AUTO.
vehicle:
  # ---- airframe (ours, roughly a 3DR Iris) ----
  mass_kg: 1.5                # rigid body mass, kg
  size_m: [0.5, 0.5, 0.2]     # collision box edge lengths x, y, z, m; also sets the inertia
  drag_n_per_mps: 0.2         # linear air drag F = -drag * v, N/(m/s)
  motor_tau_s: 0.05           # first-order lag of the collective thrust, s (0: none)
  attitude_tau_s: 0.1         # roll/pitch attitude response time constant, s
  yaw_tau_s: 0.3              # yaw attitude response time constant, s
  rate_tau_s: 0.02            # body-rate loop time constant, s (at most half the attitude ones)
  rate_max_dps: 220.0         # body-rate limit, deg/s (PX4 MC_ROLLRATE_MAX)
  # ---- PX4 auto-mode trajectory (FlightTaskAutoLineSmoothVel) ----
  # MPC_XY_CRUISE: horizontal cruise speed when a setpoint gives none, m/s (default: mission.cruise_speed)
  MPC_XY_VEL_MAX: 12.0        # hard cap on horizontal speed, m/s
  MPC_ACC_HOR: 5.0            # horizontal acceleration limit, m/s^2
  MPC_JERK_AUTO: 4.0          # jerk limit, m/s^3
  MPC_Z_VEL_MAX_UP: 3.0       # maximum climb rate, m/s
  MPC_Z_VEL_MAX_DN: 1.0       # maximum descent rate, m/s
  MPC_ACC_UP_MAX: 4.0         # upward acceleration limit, m/s^2
  MPC_ACC_DOWN_MAX: 3.0       # downward acceleration limit, m/s^2
  MPC_YAWRAUTO_MAX: 45.0      # yaw rate limit, deg/s
  MPC_XY_ERR_MAX: 2.0         # the trajectory waits for a vehicle lagging this far behind, m
  # ---- PX4 position controller (mc_pos_control) ----
  MPC_XY_P: 0.95              # horizontal position gain, 1/s
  MPC_XY_VEL_P_ACC: 1.8       # horizontal velocity P gain, 1/s
  MPC_XY_VEL_I_ACC: 0.4       # horizontal velocity I gain, 1/s^2
  MPC_XY_VEL_D_ACC: 0.2       # horizontal velocity D gain (on the measured acceleration)
  MPC_Z_P: 1.0                # vertical position gain, 1/s
  MPC_Z_VEL_P_ACC: 4.0        # vertical velocity P gain, 1/s
  MPC_Z_VEL_I_ACC: 2.0        # vertical velocity I gain, 1/s^2
  MPC_Z_VEL_D_ACC: 0.0        # vertical velocity D gain
  MPC_TILTMAX_AIR: 45.0       # maximum tilt, deg
  MPC_THR_HOVER: 0.5          # normalised hover thrust; maximum thrust = m g / MPC_THR_HOVER
  MPC_THR_MIN: 0.12           # minimum collective thrust (normalised)
  MPC_THR_MAX: 1.0            # maximum collective thrust (normalised)
  MPC_THR_XY_MARG: 0.3        # thrust kept for horizontal control when climbing hard
