# One planning thread, room for two queued Plan calls: a search space that sleeps 10 s unless it
# is stopped (cancelled, or at its deadline), one that sleeps 600 ms whatever, and a real one.
server:
  planning_threads: 1
  max_queued_plans: 2
  plan_queue_timeout_ms: 1500
robots:
  warthog: {}
search_spaces:
  keasl: {plugin: keasl, time_budget_ms: 1000}
  polite: {plugin: slow, sleep_ms: 10000, honour_stop: true}
  stubborn: {plugin: slow, sleep_ms: 600}
arbiters:
  tseasl: {plugin: tseasl_alpha, alpha: 0.95}
profiles:
  default: {search_space: keasl, arbiter: tseasl, robot: warthog}
  polite: {search_space: polite, arbiter: tseasl, robot: warthog}
  stubborn: {search_space: stubborn, arbiter: tseasl, robot: warthog}
