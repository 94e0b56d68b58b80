sweep:
  name: "tmp world2 refly on"
  scenarios: [../scenarios/world2.yaml]
  speeds: [4, 6]
  seeds: 5
  set:
    - sim.lockstep=true
    - master.refly_missed=true
  jobs: auto
