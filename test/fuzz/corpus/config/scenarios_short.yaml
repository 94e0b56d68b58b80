# A short smoke flight: 12 m along x past one pillar in world1's layout, at 4 m/s. Used by tests.
include:
  - world1.yaml
name: short
mission:
  waypoints: [[0, 0, 5], [12, 0, 5]]
supervisor:
  timeout_s: 60
