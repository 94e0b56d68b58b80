# The paper's world 1 (four pillars) at 4 m/s: start (0, 0), goal (50, 0), 5 m altitude.
# tools/run flies this by default. Override anything with --set, e.g. --set mission.cruise_speed=6.
include:
  - ../sim.yaml
  - ../vehicle.yaml
  - ../camera.yaml
  - ../mapper.yaml
  - ../planner.yaml
  - ../master.yaml
  - ../supervisor.yaml
  - ../missions/line50.yaml
  - ../worlds/world1.yaml
name: world1
seed: 1
mission:
  cruise_speed: 4.0
planner:
  max_rate_hz: 50        # leaves CPU for the simulator and mapper on two cores
  time_budget_ms: 2      # anytime RRT*: best path found within 2 ms per replan
