tseasl_add_plugin(state_lattice SOURCES src/state_lattice.cpp)
