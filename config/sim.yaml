# Simulator process settings, section `sim` (sim/simulator.hpp documents each key).
sim:
  real_time_factor: 1.0   # sim seconds per wall second (free-running mode; ignored in lockstep)
  lockstep: false         # true: step only when every lockstep component has handled the previous step
                          #   (acknowledged on LOCKSTEP), as fast as they allow, never paced on the wall
                          #   clock; same scenario + seed -> same flight and metrics.json, bit for bit.
                          #   false: free-running real time (latency measurements, timing faults)
  lockstep_components: [mapper, planner, master]  # whom the simulator waits for in lockstep
  physics_hz: 500         # fixed physics step (250-2000)
  state_hz: 100           # VEHICLE_STATE + SIM_STATUS (the clock)
  stale_setpoint_s: 0.5   # silent setpoint stream -> hold (PX4 offboard loss)
  ready_stable_s: 0.5     # stable this long after spawn -> ready
  start_yaw_deg: 0
  gusts: []               # e.g. [{start_s: 5, duration_s: 1, force_n: [0, 6, 0]}]
