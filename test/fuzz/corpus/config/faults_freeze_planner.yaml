# SIGSTOP the planner for 3 s from 0.3 s into the first detour: silent heartbeats are a fault after 1 s,
# the supervisor SIGKILLs the frozen process (so that it never comes back) and respawns it.
fault:
  description: planner frozen (SIGSTOP, 3 s) 0.3 s into the first detour
faults:
  events:
    - {action: freeze, component: planner, when_mode: avoiding, after_s: 0.3, duration_s: 3}
