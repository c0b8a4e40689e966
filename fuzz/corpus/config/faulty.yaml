# Profiles whose search spaces fail: one throws from every entry point, one sleeps past every
# deadline. The default profile is healthy, to show that the others do not disturb it.
robots:
  warthog: {}
search_spaces:
  keasl: {plugin: keasl, time_budget_ms: 1000}
  throwing: {plugin: throwing}
  slow: {plugin: slow, sleep_ms: 700}
arbiters:
  tseasl: {plugin: tseasl_alpha, alpha: 0.95}
profiles:
  default: {search_space: keasl, arbiter: tseasl, robot: warthog}
  throws: {search_space: throwing, arbiter: tseasl, robot: warthog}
  slow: {search_space: slow, arbiter: tseasl, robot: warthog}
