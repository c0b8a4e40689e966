# An out-of-tree tseasl plugin, built against the installed SDK:
#   cmake -S examples/straight_line_plugin -B build-example -DCMAKE_PREFIX_PATH=<tseasl prefix>
#   cmake --build build-example        -> build-example/plugins/tseasl_straight_line.so
# Point a server's plugin_dirs at build-example/plugins and declare {plugin: straight_line}.
cmake_minimum_required(VERSION 3.22)
project(tseasl_straight_line LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(tseasl 0.1 REQUIRED)

add_library(tseasl_straight_line MODULE straight_line.cpp)
set_target_properties(tseasl_straight_line PROPERTIES PREFIX "" CXX_VISIBILITY_PRESET hidden
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/plugins)
target_link_libraries(tseasl_straight_line PRIVATE tseasl::plugin)
