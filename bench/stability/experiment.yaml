# The stability experiment's profiles (bench/stability). Searches are bounded by an expansion cap
# per cycle, which tseasl_stability sends with every cycle request, never by wall-clock time:
# the time budgets below are out of reach, so the same seed gives the same numbers anywhere.
server:
  planning_threads: 2
  max_sessions: 64
robots:
  warthog:
    footprint: [[0.76, 0.69], [0.76, -0.69], [-0.76, -0.69], [-0.76, 0.69]]
    max_speed: 2.0
    max_accel: 1.0
    max_decel: 2.0
    max_lateral_accel: 1.0
    min_turning_radius: 2.0
    max_yaw_rate: 4.0
    min_terrain_speed: 0.25
    footprint_padding: 0.1    # m on every side, for tracking error (the sim checks the bare footprint)
    turn_in_place: true       # the simulated Warthog turns in place and reverses (its hello says so)
    max_yaw_accel: 1.0
    reverse: {enabled: true, max_speed: 1.0, cost_factor: 2.0}
search_spaces:
  keasl:
    plugin: keasl
    lattice_spacing: 1.0
    lateral_offsets: [-2, 0, 2]
    longitudinal_offsets: [0]
    eps_initial: 3.0
    eps_step: 0.5
    eps_final: 1.0
    time_budget_ms: 3600000
    goal_tolerance: 1.0
    unknown_policy: cost
    precompute_resolution: 0.2
arbiters:
  baseline: {plugin: passthrough}
  alpha_0950: {plugin: tseasl_alpha, alpha: 0.95}
  alpha_0960: {plugin: tseasl_alpha, alpha: 0.96}
  alpha_0970: {plugin: tseasl_alpha, alpha: 0.97}
  alpha_0980: {plugin: tseasl_alpha, alpha: 0.98}
  alpha_0990: {plugin: tseasl_alpha, alpha: 0.99}
  alpha_0999: {plugin: tseasl_alpha, alpha: 0.999}
  distance_threshold: {plugin: distance_threshold, alpha: 0.95, distance_threshold: 2.0}
  # For the hilly forests, where the robot slips off its trajectory: thresholds inside the
  # deviation that experiment shows (bench/results/stability-hills).
  distance_005: {plugin: distance_threshold, alpha: 0.95, distance_threshold: 0.05}
  distance_010: {plugin: distance_threshold, alpha: 0.95, distance_threshold: 0.1}
  adaptive: {plugin: adaptive_alpha, alpha_open: 0.999, alpha_clutter: 0.95}
profiles:
  keasl_baseline: {search_space: keasl, arbiter: baseline, robot: warthog}
  tseasl_0.95: {search_space: keasl, arbiter: alpha_0950, robot: warthog}
  tseasl_0.96: {search_space: keasl, arbiter: alpha_0960, robot: warthog}
  tseasl_0.97: {search_space: keasl, arbiter: alpha_0970, robot: warthog}
  tseasl_0.98: {search_space: keasl, arbiter: alpha_0980, robot: warthog}
  tseasl_0.99: {search_space: keasl, arbiter: alpha_0990, robot: warthog}
  tseasl_0.999: {search_space: keasl, arbiter: alpha_0999, robot: warthog}
  tseasl_distance_threshold: {search_space: keasl, arbiter: distance_threshold, robot: warthog}
  tseasl_distance_0.05: {search_space: keasl, arbiter: distance_005, robot: warthog}
  tseasl_distance_0.1: {search_space: keasl, arbiter: distance_010, robot: warthog}
  tseasl_adaptive: {search_space: keasl, arbiter: adaptive, robot: warthog}
