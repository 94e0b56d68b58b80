# An empty field: ground only, nothing at any altitude. For the steady-speed check of the speed profile
# (config/scenarios/survey_empty.yaml: the survey of config/missions/survey_field.yaml flown over it).
world:
  name: empty_field
  ground: true
  obstacles: []
