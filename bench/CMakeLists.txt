# Google Benchmark suites. Each writes JSON with --benchmark_out=FILE --benchmark_out_format=json;
# scripts/bench.sh runs them all and keeps the results in bench/results/.
set(TSEASL_SHARED_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH "External maps and scenarios")
function(tseasl_add_benchmark name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE benchmark::benchmark ${ARG_LIBS})
  target_compile_definitions(${name} PRIVATE TSEASL_SHARED_DATA_DIR="${TSEASL_SHARED_DATA_DIR}"
    TSEASL_PLUGIN_DIR="${TSEASL_PLUGIN_OUTPUT_DIR}")
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE tseasl_test_compile_options)
endfunction()

tseasl_add_benchmark(tseasl_lattice_bench SOURCES lattice_bench.cpp LIBS tseasl_plugin_host)
add_dependencies(tseasl_lattice_bench tseasl_state_lattice)

tseasl_add_benchmark(tseasl_keasl_bench SOURCES keasl_bench.cpp ${CMAKE_SOURCE_DIR}/plugins/keasl/src/edge_library.cpp
  LIBS tseasl_plugin_host)
target_include_directories(tseasl_keasl_bench PRIVATE ${CMAKE_SOURCE_DIR}/plugins/keasl/src)
add_dependencies(tseasl_keasl_bench tseasl_state_lattice tseasl_keasl)

tseasl_add_benchmark(tseasl_arbitration_bench SOURCES arbitration_bench.cpp LIBS tseasl_plugin_host)
add_dependencies(tseasl_arbitration_bench tseasl_keasl)

# Benchmarks that start real servers (tests/support's ServerProcess) with the shipped plugins.
function(tseasl_add_server_benchmark name source)
  tseasl_add_benchmark(${name} SOURCES ${source} LIBS tseasl_plugin_host tseasl_client)
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/tests/support)
  target_compile_definitions(${name} PRIVATE TSEASL_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    TSEASL_BIN_DIR="${CMAKE_BINARY_DIR}/bin" TSEASL_TEST_PLUGIN_DIR="${CMAKE_BINARY_DIR}/test_plugins")
  add_dependencies(${name} tseasl-server tseasl_keasl tseasl_tseasl_alpha tseasl_passthrough
    tseasl_state_lattice tseasl_distance_threshold tseasl_adaptive_alpha)
endfunction()
tseasl_add_server_benchmark(tseasl_server_bench server_bench.cpp)
tseasl_add_server_benchmark(tseasl_abuse_bench abuse_bench.cpp)
tseasl_add_server_benchmark(tseasl_fleet_bench fleet_bench.cpp)

tseasl_add_benchmark(tseasl_skid_steer_bench SOURCES skid_steer_bench.cpp LIBS tseasl_plugin_host)
target_include_directories(tseasl_skid_steer_bench PRIVATE ${CMAKE_SOURCE_DIR}/tests/support)
add_dependencies(tseasl_skid_steer_bench tseasl_state_lattice tseasl_keasl)

tseasl_add_benchmark(tseasl_terrain_bench SOURCES terrain_bench.cpp LIBS tseasl_plugin_host)
add_dependencies(tseasl_terrain_bench tseasl_state_lattice tseasl_keasl)

tseasl_add_server_benchmark(tseasl_map_size_bench map_size_bench.cpp)
add_dependencies(tseasl_map_size_bench tseasl-sim)
