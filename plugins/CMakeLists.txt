add_subdirectory(state_lattice)
add_subdirectory(keasl)
