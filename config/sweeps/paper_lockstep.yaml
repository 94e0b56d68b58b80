# The paper's experiment in lockstep, faster than real time: config/sweeps/paper.yaml with
# sim.lockstep=true, several runs at a time (jobs: auto, which for a sweep of lockstep runs is one
# more than the cores: each lockstep run leaves part of its core idle). Lockstep runs do not depend
# on the wall clock, so running several at once changes nothing in their flights (see the README,
# "Lockstep and faster than real time").
# tools/sweep config/sweeps/paper_lockstep.yaml  -> runs/sweep-paper_lockstep/{results.csv,table.md}
sweep:
  name: "Paper experiment in lockstep: worlds 1 and 2 at 4 and 6 m/s, 10 runs each"
  scenarios: [../scenarios/world1.yaml, ../scenarios/world2.yaml]
  speeds: [4, 6]
  seeds: 10
  set:
    - sim.lockstep=true                      # step only when every component is done: deterministic
  jobs: auto       # lockstep runs: nproc + 1 at a time
