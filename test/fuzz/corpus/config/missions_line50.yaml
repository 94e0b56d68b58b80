# The paper's mission: a straight line from (0, 0) to (50, 0) at 5 m altitude.
mission:
  type: waypoints
  waypoints: [[0, 0, 5], [50, 0, 5]]
  cruise_speed: 4.0         # [m/s] the paper flies 4 and 6 m/s
  photo_spacing_m: 5.0      # [m] a photo position every 5 m along the line (11 photos)
