# Generalization: does the system survey worlds it was not tuned on? Seeded worlds from
# supervisor/world_gen (detour-worlds), each checked to have a route that keeps d_safe, written into
# <sweep folder>/worlds/ (regenerated identically when the sweep resumes).
#
# 6 kinds × 4 world seeds × 2 speeds line missions (48 runs, ~50 s wall each) + the survey
# field × 3 altitudes × 4 world seeds at 4 m/s (12 runs over the 40 × 30 m field: routes of
# 109 m at 40 m, 149 m at 20 m, 228 m at 10 m; the 40 m one took 95 s wall here, with the climb
# and the turns) = 60 runs, ~62 min of runs one at a time: ~35-45 min with 2 jobs on 2 cores.
#
# World seeds 11-14 were never flown while the system was tuned (development used seeds 1-3 and
# the e2e test seed 7), so the table judges it on worlds nobody looked at.
#
# table.md: one row per kind, mission, altitude and cruise speed: outcomes, the least clearance
# (vehicle centre and airframe), D_trv over the shortest safe route (median, max), mission time;
# then every run that did not complete, with its reason.
sweep:
  name: "Generalization: generated worlds"
  generated:
    # Line missions (50 m along +x at 5 m), flown at sweep.speeds.
    - kinds: [forest, walls, buildings, utrap, poles, mixed]
      mission: line
      world_seeds: [11, 12, 13, 14]
      set: [supervisor.timeout_s=300]   # lines: up to 203 s with the substitute sets re-flown (sets on lines, README)
    # Surveys of the 40 × 30 m field with tall and low obstacles on the stripes.
    - kinds: [field]
      mission: survey
      altitudes: [20, 40]
      world_seeds: [11, 12, 13, 14]
      speeds: [4]
      set: [supervisor.timeout_s=360]   # 20 and 40 m: up to 218 s with the substitute sets re-flown
    - kinds: [field]
      mission: survey
      altitudes: [10]
      world_seeds: [11, 12, 13, 14]
      speeds: [4]
      set: [supervisor.timeout_s=900]   # with the substitute sets re-flown the 10 m surveys took 485-632 s (README)
  speeds: [4, 6]
  seeds: 1
  jobs: 2
