# A photogrammetry survey at 20 m over obstacles taller than the flight altitude (world
# survey_pillars): 40 x 24 m field, two stripes, 18 photos. The mapper's band follows the altitude
# (mapper.band_follow: altitude), so the pillars are mapped at 20 m and flown around; the 12 m block
# below the band is flown over.
include:
  - world1.yaml
  - ../missions/survey_field.yaml
  - ../worlds/survey_pillars.yaml
name: survey20
mission:
  polygon: [[10, -12], [50, -12], [50, 12], [10, 12]]
  altitude: 20.0
  cover_edges: false   # the two stripes the pillars stand on (covering the polygon, 3 stripes pass between them)
supervisor:
  timeout_s: 240   # 167 s since a photo given up before is re-flown from a substitute set (README)
