# A survey field with obstacles at survey altitude: two 40 m pillars stand on the stripes of the
# 40 x 24 m survey of config/scenarios/survey20.yaml (flown at 20 m), and a 12 m block (below the
# altitude band) stands on the first stripe between them: it must not cause a detour.
world:
  name: survey_pillars
  ground: true
  obstacles:
    - {type: cylinder, name: tall pillar 24/-6, center: [24, -6], radius: 1.0, height: 40}
    - {type: box, name: low block 33/-6, center: [33, -6], size: [3, 3, 12]}
    - {type: box, name: tall pillar 38/6, center: [38, 6], size: [2, 1.5, 40], yaw_deg: 30}
