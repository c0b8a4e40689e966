# Deliberately broken plugins, to test that the host rejects them with clear errors, and the
# plugin conformance suite, which loads the real plugins from their .so files.
set(TEST_PLUGIN_DIR ${CMAKE_BINARY_DIR}/test_plugins)
function(tseasl_test_plugin name source)
  add_library(${name} MODULE ${source})
  set_target_properties(${name} PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${TEST_PLUGIN_DIR}
    CXX_VISIBILITY_PRESET hidden)
  target_link_libraries(${name} PRIVATE tseasl_plugin)
endfunction()
tseasl_test_plugin(tseasl_wrong_abi wrong_abi.cpp)
tseasl_test_plugin(tseasl_no_factory no_factory.cpp)
tseasl_test_plugin(tseasl_throwing throwing.cpp)
tseasl_test_plugin(tseasl_not_a_plugin not_a_plugin.cpp)
tseasl_test_plugin(tseasl_slow slow.cpp)

tseasl_add_test(tseasl_plugin_tests SOURCES loader_test.cpp search_space_conformance_test.cpp keasl_test.cpp
  arbiter_test.cpp repair_test.cpp golden_plans_test.cpp skid_steer_test.cpp terrain_planning_test.cpp
  keasl_edge_library_test.cpp ${CMAKE_SOURCE_DIR}/plugins/keasl/src/edge_library.cpp
  LIBS tseasl_plugin_host nlohmann_json::nlohmann_json)
target_include_directories(tseasl_plugin_tests PRIVATE ${CMAKE_SOURCE_DIR}/plugins/keasl/src)
add_dependencies(tseasl_plugin_tests tseasl_state_lattice tseasl_keasl tseasl_passthrough tseasl_tseasl_alpha
  tseasl_distance_threshold tseasl_adaptive_alpha tseasl_wrong_abi tseasl_no_factory tseasl_throwing
  tseasl_not_a_plugin)

tseasl_add_test(tseasl_cli_tests SOURCES cli_test.cpp LIBS tseasl_core nlohmann_json::nlohmann_json)
add_dependencies(tseasl_cli_tests tseasl tseasl_state_lattice)
