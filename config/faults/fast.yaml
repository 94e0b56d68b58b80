# No fault: the simulator at twice real time (sim.real_time_factor 2), every other process on sim time
# (runs at --jobs 2 too: a mapper that falls behind is slow, not dead).
fault:
  description: sim.real_time_factor 2, no load
  # The faults act at wall times, at real time: the line flies without substitute sets (the default since session 13
  # doubles world 1's flight with the re-fly round the pillars, and the suite's 20-minute budget with it). The
  # lockstep kinds fly the defaults, sets and re-fly included (README, *Faults and bad input*).
  set: [sim.real_time_factor=2, master.substitute_lines=false]
