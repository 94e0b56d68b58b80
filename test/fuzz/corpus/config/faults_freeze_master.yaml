# SIGSTOP the master for 3 s from 0.3 s into the first detour: the simulator holds on stale setpoints,
# the supervisor SIGKILLs and respawns the master, which resumes the mission.
fault:
  description: master frozen (SIGSTOP, 3 s) 0.3 s into the first detour
faults:
  events:
    - {action: freeze, component: master, when_mode: avoiding, after_s: 0.3, duration_s: 3}
