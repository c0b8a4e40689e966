# The stability experiment: a program, not a Google Benchmark (minutes of closed loop); built
# with or without TSEASL_BUILD_BENCHMARKS because a test runs a short version of it.
set(TSEASL_SHARED_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH "External maps and scenarios")
add_executable(tseasl_stability stability.cpp)
target_link_libraries(tseasl_stability PRIVATE tseasl_sim_lib CLI11::CLI11 nlohmann_json::nlohmann_json
  tseasl_test_compile_options)
target_include_directories(tseasl_stability PRIVATE ${CMAKE_SOURCE_DIR}/tests/support)
target_compile_definitions(tseasl_stability PRIVATE TSEASL_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  TSEASL_BIN_DIR="${CMAKE_BINARY_DIR}/bin" TSEASL_TEST_PLUGIN_DIR="${CMAKE_BINARY_DIR}/test_plugins"
  TSEASL_SHARED_DATA_DIR="${TSEASL_SHARED_DATA_DIR}" TSEASL_PLUGIN_DIR="${TSEASL_PLUGIN_OUTPUT_DIR}")
add_dependencies(tseasl_stability tseasl-server tseasl_keasl tseasl_tseasl_alpha tseasl_passthrough
  tseasl_distance_threshold tseasl_adaptive_alpha)
