# The paper's world 2 (U-shaped wall open toward the start) at 4 m/s: start (0, 0), goal (50, 0), 5 m altitude.
include:
  - ../sim.yaml
  - ../vehicle.yaml
  - ../camera.yaml
  - ../mapper.yaml
  - ../planner.yaml
  - ../master.yaml
  - ../supervisor.yaml
  - ../missions/line50.yaml
  - ../worlds/world2.yaml
name: world2
seed: 1
mission:
  cruise_speed: 4.0
planner:
  max_rate_hz: 50        # leaves CPU for the simulator and mapper on two cores
  time_budget_ms: 2      # anytime RRT*: best path found within 2 ms per replan
