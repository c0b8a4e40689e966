# tseasl configuration for a Clearpath Warthog (Nav2-style: plugins by id with their `plugin:`
# type and own parameters). Read by `tseasl plan --config` (and, with its server section and
# profiles, by the planning server: `tseasl-server --config deploy/config/default.yaml`).

server:
  listen: "127.0.0.1:50051"         # host:port; port 0 picks a free one
  metrics_listen: "127.0.0.1:9464"  # Prometheus /metrics; "" turns it off
  planning_threads: 2               # worker threads running planning cycles
  max_sessions: 64
  max_map_cells: 4000000            # 2000 x 2000 cells
  max_message_bytes: 67108864       # 64 MiB
  drain_timeout_s: 5.0              # SIGTERM: time running cycles get to finish
  deadline_grace_ms: 250.0          # a cycle this far over its deadline fails with DEADLINE_EXCEEDED
  yield_margin_ms: 60.0             # a queued cycle this close to its deadline makes running searches that have a solution end with it
  max_queued_plans: 8               # Plan calls waiting for a worker; more: RESOURCE_EXHAUSTED
  plan_queue_timeout_ms: 2000.0     # a Plan call that waited this long is answered unplanned
  log_level: info
  # Loopback plaintext, authentication off: fine on one host. Off it, see the README's
  # "TLS, identities and limits":
  # tls: {cert_file: pki/server.pem, key_file: pki/server.key, client_ca_file: pki/ca.pem, client_auth: require}
  # auth: {tokens_file: identities.yaml}
  limits: {messages_per_s: 200, bytes_per_s: 67108864, streams: 8}   # per identity; 0: unlimited

robots:
  warthog:
    # 1.52 m x 1.38 m body; conservative off-road limits (hard limits are 5 m/s and 4 rad/s).
    footprint: [[0.76, 0.69], [0.76, -0.69], [-0.76, -0.69], [-0.76, 0.69]]
    max_speed: 2.0            # m/s
    max_accel: 1.0            # m/s^2
    max_decel: 2.0            # m/s^2
    max_lateral_accel: 1.0    # m/s^2
    min_turning_radius: 2.0   # m
    max_yaw_rate: 4.0         # rad/s
    min_terrain_speed: 0.25   # m/s at the highest traversal cost
    footprint_padding: 0.1    # m on every side, for tracking error; a robot inside it may still start
    # Skid-steer motions (a robot's hello says whether it can follow them; else it gets forward-only
    # plans). Every change of direction stops the robot.
    turn_in_place: true       # turns about its origin, from rest to rest
    max_yaw_accel: 1.0        # rad/s^2, for turns in place (with max_yaw_rate)
    reverse: {enabled: true, max_speed: 1.0, cost_factor: 2.0}   # m/s; reverse time weighs twice

search_spaces:
  keasl:
    plugin: keasl
    lattice_spacing: 1.0
    lateral_offsets: [-2, 0, 2]   # map cells
    longitudinal_offsets: [0]
    eps_initial: 3.0
    eps_step: 0.5
    eps_final: 1.0
    time_budget_ms: 1000
    goal_tolerance: 1.0
    unknown_policy: cost
    precompute_resolution: 0.2
  # KEASL for regional maps of a few hundred metres: ARA*'s bound lowered in steps of 0.1 and
  # proven within 10 % of the optimum (eps_final 1.1). On a 380 m query the default's schedule
  # jumps from eps 1.5 (a plan 10 % slower) to eps 1 (about 390,000 expansions, seconds), so its
  # 1 s budget ends with the eps 1.5 plan; this one reaches eps 1.1 in about 1,500 expansions with
  # a plan about 1 % slower than the optimum (README, "Map size and reuse").
  keasl_regional:
    plugin: keasl
    lattice_spacing: 1.0
    lateral_offsets: [-2, 0, 2]
    longitudinal_offsets: [0]
    eps_initial: 3.0
    eps_step: 0.1
    eps_final: 1.1
    time_budget_ms: 1000
    goal_tolerance: 1.0
    unknown_policy: cost
    precompute_resolution: 0.2
  lattice:
    plugin: state_lattice
    lattice_spacing: 1.0      # m, a whole number of map cells
    max_primitive_length: 5.0
    eps_initial: 3.0
    eps_step: 0.5
    eps_final: 1.0
    time_budget_ms: 1000
    goal_tolerance: 1.0
    unknown_policy: cost
    unknown_cost: 0
    precompute_resolution: 0.2

arbiters:
  tseasl:
    plugin: tseasl_alpha
    alpha: 0.95
  tseasl_dt:
    plugin: distance_threshold
    alpha: 0.95
    distance_threshold: 2.0   # m
  tseasl_adaptive:
    plugin: adaptive_alpha
    alpha_open: 0.999
    alpha_clutter: 0.95
  baseline:
    plugin: passthrough

profiles:
  default:                   {search_space: keasl,   arbiter: tseasl,          robot: warthog}
  keasl_baseline:            {search_space: keasl,   arbiter: baseline,        robot: warthog}
  lattice_baseline:          {search_space: lattice, arbiter: baseline,        robot: warthog}
  tseasl_distance_threshold: {search_space: keasl,   arbiter: tseasl_dt,       robot: warthog}
  tseasl_adaptive:           {search_space: keasl,   arbiter: tseasl_adaptive, robot: warthog}
  regional:                  {search_space: keasl_regional, arbiter: tseasl,   robot: warthog}
