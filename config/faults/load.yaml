# A busy loop pinned on core 0 for the whole flight (every process shares the remaining capacity).
fault:
  description: a busy loop pinned on core 0 for the whole flight
  jobs: 1                    # its own busy core: one run at a time
  # The faults act at wall times, at real time: the line flies without substitute sets (the default since session 13
  # doubles world 1's flight with the re-fly round the pillars, and the suite's 20-minute budget with it). The
  # lockstep kinds fly the defaults, sets and re-fly included (README, *Faults and bad input*).
  set: [master.substitute_lines=false]
faults:
  events:
    - {action: load, at_s: 0, duration_s: 100000, core: 0}
