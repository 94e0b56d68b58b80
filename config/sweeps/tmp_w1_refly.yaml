sweep:
  name: "tmp world1 refly on"
  scenarios: [../scenarios/world1.yaml]
  speeds: [4, 6]
  seeds: 3
  set:
    - sim.lockstep=true
    - master.refly_missed=true
  jobs: auto
