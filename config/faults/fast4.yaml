# No fault: the simulator at four times real time (sim.real_time_factor 4), every other process on
# sim time; one run at a time (what a single user run at 4x gets). Slow is not dead: a mapper that
# falls behind integrates the newest frame, and its heartbeats (from their own thread) stay on time.
fault:
  description: sim.real_time_factor 4, no load
  # The faults act at wall times, at real time: the line flies without substitute sets (the default since session 13
  # doubles world 1's flight with the re-fly round the pillars, and the suite's 20-minute budget with it). The
  # lockstep kinds fly the defaults, sets and re-fly included (README, *Faults and bad input*).
  set: [sim.real_time_factor=4, master.substitute_lines=false]
  jobs: 1
