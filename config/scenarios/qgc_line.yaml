# The waypoint plan config/missions/qgc_line_world1.plan (QGroundControl, three NAV_WAYPOINTs at 5 m
# relative altitude) over the paper's world 1; photos every mission.photo_spacing_m along it.
include:
  - world1.yaml
name: qgc_line
mission:
  type: qgc_plan
  file: ../missions/qgc_line_world1.plan      # relative to this file
  photo_spacing_m: 5.0
