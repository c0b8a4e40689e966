robots:
  warthog: {}
search_spaces:
  broken: {plugin: no_factory}
arbiters:
  baseline: {plugin: passthrough}
profiles:
  default: {search_space: broken, arbiter: baseline, robot: warthog}
