# RRT* planner (planner/rrt_star.hpp, RrtOptions). Every key is optional; the values here are
# the defaults. `preset: authors` starts from the paper's settings (expand 6 m, path resolution
# 1.5 m, goal bias 0.2, 500 iterations, fixed near radius 7 m, no anytime extras) and any key
# written beside it still overrides.
planner:
  preset: detour                 # base values: detour | authors
  step_m: 10.0                   # [m] max distance a new node is steered from its nearest node
  path_resolution_m: 0.0         # [m] spacing of the returned path's points; 0 = tree vertices only
  goal_bias: 0.1                 # fraction of samples that are the goal itself
  goal_connect_m: 1000.0         # [m] a new node this close to the goal tries a straight edge to it (0 = step_m)
  max_iterations: 0              # iteration cap per plan; 0 = none (the time budget stops it)
  time_budget_ms: 1.0            # [ms] wall-clock budget per plan; 0 = none (the cap stops it, and the path
                                 #      is then reproducible for a given seed)
  stop_at_first_solution: false  # return as soon as any path exists instead of improving it
  near_radius: shrinking         # fixed (near_radius_m) | shrinking: min(step_m, gamma_m·(log n/n)^½)
  near_radius_m: 7.0             # [m] near radius when near_radius is fixed
  gamma_m: 40.0                  # [m] scale of the shrinking near radius
  informed: true                 # after a first path, sample only the ellipse of possibly shorter paths
  shortcut: true                 # shorten each new best path on the grid and add it to the tree
  warm_start: true               # replan() seeds the tree with the still-valid part of the last path
  visibility_max_corners: 64     # every plan starts from the shortest path over the blocked cells' convex corners
                                 #   (visibility graph, A* with lazy edge checks) when the map has at most this
                                 #   many corners (square-inflated local maps: 2-42 in the flight maps); above it
                                 #   RRT* alone is faster (round-inflated benchmark worlds: 82-160); 0 = off
  blocked_from: 30               # cell values >= this are not enterable (30 = outer rim and up)
  escalated_blocked_from: 80     # process: blocked_from once the master's no-path ladder lets the planner cross
                                 #   the outer rim (plan_request escalation >= 2); never below blocked_from
  unknown_is_free: true          # unknown (-1) cells count as free
  max_rate_hz: 500.0             # [Hz] process: publish paths at most this often (a plan takes time_budget_ms); 0 = back to back
  lockstep_iterations: 400       # process, sim.lockstep only: iterations per plan instead of time_budget_ms
                                 #   (then ignored), so that paths do not depend on the machine; 400 is the
                                 #   median a 2 ms budget gave on the 2-core development machine in a sweep
                                 #   (max_iterations, when set and lower, still caps it)
  max_failures_before_maximize: 3       # process: consecutive plans without a path before maximize_map
  no_solution_ms_before_maximize: 500.0 # [ms] process: or this long without any path, whichever first
