# The paper's experiment in lockstep without re-flying missed photos (master.refly_missed=false, so no
# detour through a photo either; refly is on by default): config/sweeps/paper_lockstep.yaml's grid, for the
# README's table with and without refly.
# tools/sweep config/sweeps/paper_lockstep_norefly.yaml  -> runs/sweep-paper_lockstep_norefly/{results.csv,table.md}
sweep:
  name: "Paper experiment in lockstep, no re-fly: worlds 1 and 2 at 4 and 6 m/s, 10 runs each"
  scenarios: [../scenarios/world1.yaml, ../scenarios/world2.yaml]
  speeds: [4, 6]
  seeds: 10
  set:
    - supervisor.record_depth_images=false
    - sim.lockstep=true
    - master.refly_missed=false              # photos missed inside detours stay missed (the paper's master)
  jobs: auto
