# SIGSTOP the mapper for 3 s from 0.3 s into the first detour: the master holds on a stale LOCAL_MAP,
# the supervisor SIGKILLs and respawns the mapper.
fault:
  description: mapper frozen (SIGSTOP, 3 s) 0.3 s into the first detour
  # The faults act at wall times, at real time: the line flies without substitute sets (the default since session 13
  # doubles world 1's flight with the re-fly round the pillars, and the suite's 20-minute budget with it). The
  # lockstep kinds fly the defaults, sets and re-fly included (README, *Faults and bad input*).
  set: [master.substitute_lines=false]
faults:
  events:
    - {action: freeze, component: mapper, when_mode: avoiding, after_s: 0.3, duration_s: 3}
