# SIGSTOP the mapper for 3 s from 0.3 s into the first detour: the master holds on a stale LOCAL_MAP,
# the supervisor SIGKILLs and respawns the mapper.
fault:
  description: mapper frozen (SIGSTOP, 3 s) 0.3 s into the first detour
faults:
  events:
    - {action: freeze, component: mapper, when_mode: avoiding, after_s: 0.3, duration_s: 3}
