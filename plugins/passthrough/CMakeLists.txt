tseasl_add_plugin(passthrough SOURCES src/passthrough.cpp)
