# The 60 x 40 m survey of config/missions/survey_field.yaml at 20 m over an empty field, in lockstep:
# does the drone hold its cruise speed on the stripes (README "Faster detours")? At 8 m/s:
#   tools/run config/scenarios/survey_empty.yaml --set mission.cruise_speed=8 --set vehicle.MPC_XY_CRUISE=8
include:
  - world1.yaml
  - ../missions/survey_field.yaml
  - ../worlds/empty_field.yaml
name: survey_empty
sim:
  lockstep: true
supervisor:
  timeout_s: 300
