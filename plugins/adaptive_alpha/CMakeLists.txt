tseasl_add_plugin(adaptive_alpha SOURCES src/adaptive_alpha.cpp)
