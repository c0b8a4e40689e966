tseasl_add_plugin(tseasl_alpha SOURCES src/tseasl_alpha.cpp)
