tseasl_add_plugin(keasl SOURCES src/keasl.cpp src/edge_library.cpp)
