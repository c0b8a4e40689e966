# Small limits, to test that they are enforced with RESOURCE_EXHAUSTED.
server:
  max_sessions: 3
  max_map_cells: 90000        # 300 x 300
  max_message_bytes: 200000
robots:
  warthog: {}
search_spaces:
  lattice: {plugin: state_lattice}
arbiters:
  baseline: {plugin: passthrough}
profiles:
  default: {search_space: lattice, arbiter: baseline, robot: warthog}
