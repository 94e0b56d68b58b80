# SIGKILL the mapper 0.3 s into the first detour: the master holds on a stale LOCAL_MAP until the
# respawned mapper has seen the obstacles again.
fault:
  description: mapper SIGKILLed 0.3 s into the first detour
faults:
  events:
    - {action: kill, component: mapper, when_mode: avoiding, after_s: 0.3}
