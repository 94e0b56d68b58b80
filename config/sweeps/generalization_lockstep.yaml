# config/sweeps/generalization.yaml in lockstep (sim.lockstep=true for every run, jobs: auto = nproc + 1):
# the same 60 runs on the same seeded worlds, flights independent of the machine's load.
# build/bin/detour-supervisor sweep config/sweeps/generalization_lockstep.yaml --out DIR
sweep:
  name: "Generalization in lockstep: generated worlds"
  generated:
    - kinds: [forest, walls, buildings, utrap, poles, mixed]
      mission: line
      world_seeds: [11, 12, 13, 14]
      set: [supervisor.timeout_s=300]   # lines: up to 203 s with the substitute sets re-flown (sets on lines, README)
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
  set:
    - sim.lockstep=true
  jobs: auto
