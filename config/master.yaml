# Mission master (planner/master/master.hpp, MasterOptions): the paper's values unless noted.
master:
  increment_m: 3.0          # [m] incremental waypoints this far apart along the mission (paper: 3 m)
  acceptance_m: 0.7         # [m] a waypoint or path node counts as reached within this (paper: 0.7 m)
  blocked_value: 80         # cells >= this block the master's straight path: safety zone 80, occupied 100
  rim_value: 30             # cells >= this and < blocked_value are the outer rim (allowed to the master)
  rim_weight: 0.8           # path cost C = remaining length + n_OR * cell_size * rim_weight (paper: 80 %)
  graze_m: 0.0              # [m] a segment entering the safety zone less deep than this is not blocked by it (0: never).
                            #   Planner paths pass the zones' corners within mm; > 0 lets a drone tracking them a few cm
                            #   off keep the path, at the price of entering the zone by up to that much
  hysteresis_m: 1.0         # [m] an incoming path replaces the current one only if this much cheaper
  off_course_m: 1.5         # [m] farther than this from the mission line (a gust): request a plan back
  check_ahead_m: 8.0        # [m] the straight path is checked at least this far (and the braking distance)
  setpoint_lead_m: 8.0      # [m] mission setpoint: farthest free incremental waypoint within this; 0: paper's
                            #   (speed_profile: at least the stopping distance from cruise + increment + margin)
  brake_margin_m: 1.0       # [m] added to the braking distance; kept before a block while waiting for a path
  stale_s: 0.5              # [s] hold when the local map or vehicle state is older than this
  planner_silent_s: 1.0     # [s] hold when an active plan request has had no SAFE_PATH (of any outcome) for this long
  yaw_mode: flight_direction  # flight_direction (face where it flies) | mission (camera along the survey line)
  look_before_turn_deg: 35.0  # [deg] flight_direction: heading this far off the way ahead -> turn first (0: off)
  turn_in_place: true         # stop and turn in place, where braking straight on is free of the safety zone
  look_speed_mps: 1.0         # [m/s] otherwise fly the way ahead this slowly while the camera turns
  photo_tolerance_m: 1.0    # [m] a photo is taken when the drone passes within this of its planned position
  # Photos are not given up silently: missed photos are re-flown in a short order (nearest neighbour,
  # then 2-opt on the local map); one whose position lies in an inflated zone (cell >= rim_value) is taken
  # from the closest free cell that still sees its ground, else reported "photo N unreachable: <why>".
  refly_missed: true        # fly back to missed photos where reachable (MASTER_STATUS counts the others)
  photo_weight_m: 15.0      # [m] refly_missed: a detour flies through a photo it would miss when that adds fewer
                            #   metres than this (legs: straight length, x2 where the local map blocks); 0: never
  refly_when: after_detour  # after_detour: each detour's missed photos right after it | end_of_mission: one pass
  refly_timeout_s: 60.0     # [s] give up re-flying one photo after this long (it is then reported unreachable)
  refly_no_path_s: 10.0     # [s] ... or when a stop of its tour has had no valid path this long, counted from the
                            #   ladder's last step below (0: off, only the timeout). Without the ladder, 10 s cost
                            #   held-back forest line w91 at 6 m/s a photo (99.78 -> 98.07 %); with it, none
  lead_clear_m: 3.0         # [m] a held photo heading's lead beyond a stop ends this far from cells the camera never
                            #   looked at (a metre shorter at a time, down to 1 m; 0: off). Held-back forest line w94:
                            #   the 4 m lead ended 2.1 m from a pillar never in the image (airframe 0.82 m)
  refly_ladder: true        # a re-fly stop without a valid path climbs the no-path ladder's map steps, one each
                            #   escalate_after_s: grow map, cross rim, whole map (false: it only waits)
  refly_shift_max_m: 1.5    # [m] line missions (no footprint): how far from its planned position a photo may be taken
  refly_overlap_min: 0.9    # survey: a shifted photo's footprint overlaps the planned one by this share, so the shift
                            #   is at most footprint * (1 - share); 20 m altitude, 1" camera: 20 m footprint -> 2 m
  refly_shift_cap_m: 5.0    # [m] survey: the shift never exceeds this, whatever the footprint (min(footprint*0.1, 5 m))
  # Substitute photo sets: a missed photo whose position is in an inflated zone is taken instead from up to
  # substitute_max_photos free positions (the leg's heading or across it) whose footprints together see its
  # obstacle-free ground (greedy set cover on the local map, the most views per metre of way); every set
  # position of a detour's missed photos is one stop of a single re-fly tour (nearest neighbour + 2-opt), taken
  # in passing where the drone arrives with its heading, else after a turn. A photo no such set sees is reported
  # unreachable. 0: the shift above, else a pair along the stripe (README, *Substitute photo sets*).
  substitute_max_photos: 6
  substitute_min_share: 0.9   # share of the photo's obstacle-free ground (footprints less the margin) the set must see
  substitute_margin_m: 0.5    # [m] every footprint counted this much smaller on each side (trigger offset; the
                              #   trigger distance of a substitute, at most photo_tolerance_m)
  substitute_stop_m: 5.0      # [m] the set choice: a position costs its way plus this (its stop) per views it adds
  substitute_lines: true      # substitute sets on waypoint lines too (the paper's worlds), as on surveys: a line's photos
                              #   are then taken within 0.5 m of their place and a zone's photos are shot in passing. World 1
                              #   flies 93 s instead of 50 s for 99.9 % instead of 64 % (README *Sets on lines by default*);
                              #   false: a line keeps the shift rule (refly_shift_max_m) and gives up photos in zones
  dead_end_stops: true        # lines with sets: a detour still in a dead end first flies the positions there that see a
                              #   photo's ground (session 18: 12 utrap lines of seeds 85-88, 97, 98 at 4 / 6 m/s
                              #   94.7-99.5 -> 99.3-100 %, 0 collisions instead of 1; world 2 114.1 -> 107.7 s: README
                              #   *Dead-end stops by default*); false: the set after the detour is such a photo's only chance
  sight_cap: true             # a planner path is flown no faster than the drone can stop (speed, acceleration, x 1.2,
                              #   + brake_margin_m) within the cells the camera has looked at along it (held-back utrap
                              #   line w88 at 6 m/s, dead_end_stops off: a collision before, 1.96 m airframe with it)
  brake_guard: true           # in a detour, a setpoint more than 45 deg off the velocity waits (the drone stops) while
                              #   the stopping way along the velocity enters a safety zone (held-back utrap line w102 at
                              #   4 m/s: a re-fly stop behind, the drone still speeding toward a wall's end: a collision)
  request_resend_s: 1.0     # [s] repeat the active plan request (same id, current start); 0: never
  escape_max_m: 1.5         # [m] a straight segment may start with at most this much safety zone (leaving it)
  # The no-path ladder: a detour with no valid path for escalate_after_s (or no progress_m closer to its
  # target for stuck_s) takes the next step: 1 grow the map, 2 let the planner cross outer-rim cells,
  # 3 re-target past the blocked part, 4 plan on everything seen, 5 skip the segment (or abort when
  # nothing is left). Each step is named in MASTER_STATUS.
  escalate_after_s: 3.0     # [s] no valid path this long -> next step
  stuck_s: 20.0             # [s] no progress toward the detour target this long -> next step
  progress_m: 1.0           # [m] progress: this much closer to the target than ever before in the detour
  retarget_ahead_m: 6.0     # [m] step 3 moves the target at least this far along the mission
  climb_in_place: true      # a leg that changes altitude climbs/descends vertically first, then flies level
  # Following (README "Faster detours"): a time-parametrised speed profile along the way ahead, streamed as a
  # moving setpoint with its velocity. Corners are rounded by arcs at the highest speed the limits allow;
  # corners sharper than look_before_turn_deg are stops where the drone turns in place first.
  speed_profile: false      # off (default: world 1's V-bar during RRT* meets 2.5 m/s, but generated forest/poles lines still
                            #   collide with it at 6 m/s, see README): a setpoint the vehicle stops at, the lead setpoint_lead_m
  corner_cut_m: 0.5         # [m] an arc passes at most this far inside its corner (clearance given up there)
  lateral_share: 0.6        # share of brake_accel / brake_jerk left to the arcs; the rest brakes and accelerates
  yaw_rate_dps: 45.0        # [deg/s] MPC_YAWRAUTO_MAX: the heading turns no faster (round a sharp arc it turns over the
                            #   straights beside it too, within 80 % of look_before_turn_deg of the way)
  follow_lag_m: 1.0         # [m] the profile slows for a vehicle lagging more than this, stops at twice this
  seen_range_m: 8.0         # [m] a corner sharper than look_before_turn_deg is rounded, not a stop, where the camera has
                            #   looked along its way on (within this range and look_before_turn_deg of the heading, up to
                            #   the first occupied cell; the stopping distance from the arc's speed); 0: always a stop
  seen_half_angle_deg: 43.0 # [deg] the cells counted seen span this each side of the heading: the camera's half horizontal
                            #   field of view (87 deg, config/camera.yaml) less a margin (was look_before_turn_deg, 35)
  sight_margin_m: 1.5       # [m] the way ends (a stop) this far before its first cell of the local map that is unknown,
                            #   blocked (past a free one) or outside the map, so the drone can always stop within what the
                            #   camera has seen; the stop moves on as it sees on (0: off, the way leads into unseen space)
