# One planning thread, and a queued cycle that needs it 9.8 s before its deadline: a running
# search that has a solution then ends with it (yield_margin_ms), so the queued one gets the thread.
server:
  planning_threads: 1
  yield_margin_ms: 9800
robots:
  warthog: {}
search_spaces:
  keasl: {plugin: keasl, time_budget_ms: 20000}
arbiters:
  tseasl: {plugin: tseasl_alpha, alpha: 0.95}
profiles:
  default: {search_space: keasl, arbiter: tseasl, robot: warthog}
