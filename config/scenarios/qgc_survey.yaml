# The survey of config/missions/qgc_survey_pillars.plan (a QGroundControl plan: east-west transects,
# angle 90, 20 m, 1" 20 MP camera) over world survey_pillars. Stripes and photos are rebuilt from the
# survey's fields as QGC builds them; geotags use the plan's plannedHomePosition.
include:
  - survey20.yaml
name: qgc_survey
mission:
  type: qgc_plan
  file: ../missions/qgc_survey_pillars.plan   # relative to this file
