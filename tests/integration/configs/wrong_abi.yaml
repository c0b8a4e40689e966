robots:
  warthog: {}
search_spaces:
  broken: {plugin: wrong_abi}
arbiters:
  baseline: {plugin: passthrough}
profiles:
  default: {search_space: broken, arbiter: baseline, robot: warthog}
