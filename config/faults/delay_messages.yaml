# Late links for the whole flight: the master gets LOCAL_MAP and SAFE_PATH 0.2 s late, the mapper its
# depth frames 0.1 s late.
fault:
  description: LOCAL_MAP and SAFE_PATH 0.2 s late at the master, DEPTH_IMAGE 0.1 s late at the mapper
  # The faults act at wall times, at real time: the line flies without substitute sets (the default since session 13
  # doubles world 1's flight with the re-fly round the pillars, and the suite's 20-minute budget with it). The
  # lockstep kinds fly the defaults, sets and re-fly included (README, *Faults and bad input*).
  set: [master.substitute_lines=false]
faults:
  delay:
    - {component: master, channel: LOCAL_MAP, delay_s: 0.2}
    - {component: master, channel: SAFE_PATH, delay_s: 0.2}
    - {component: mapper, channel: DEPTH_IMAGE, delay_s: 0.1}
