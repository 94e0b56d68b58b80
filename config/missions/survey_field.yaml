# A small photogrammetry survey: 60 x 40 m field at 20 m, QGroundControl Survey conventions.
mission:
  type: survey
  polygon: [[10, -20], [70, -20], [70, 20], [10, 20]]
  altitude: 20.0            # [m]
  cruise_speed: 4.0         # [m/s]
  camera:                   # 1" 20 MP mapping camera
    sensor_width_mm: 13.2
    sensor_height_mm: 8.8
    focal_length_mm: 8.8
    image_width_px: 5472
    image_height_px: 3648
  front_overlap_pct: 75.0   # [%] along a stripe
  side_overlap_pct: 60.0    # [%] between stripes
  stripe_direction: longest_edge  # or: angle (then stripe_angle_deg)
  stripe_angle_deg: 0.0
  cover_edges: true         # stripes and photos reach past the polygon as far as the footprint needs for all of
                            # it to get the planned overlap (false: stripes end at the polygon, QGC-like)
  overlap_margin_m: 1.0     # [m] with cover_edges: the overlap holds for photos this far off their place
                            # (trigger distance / stripe spacing shrink to (footprint - 2 margin) / views)
  # geo_origin: [47.397742, 8.545594, 488.0]  # [lat deg, lon deg, alt m AMSL] of ENU (0, 0, 0) for the
  #                                            # geotags (photos.csv, geo.txt); a .plan's home wins
# Or a QGroundControl plan (README "Photogrammetry outcome"):
#   mission: {type: qgc_plan, file: qgc_survey_pillars.plan}   # path relative to this file
