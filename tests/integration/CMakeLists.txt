# Integration tests: a real tseasl-server process on a loopback port, the real plugin .so files,
# real gRPC through the client SDK.
tseasl_add_test(tseasl_server_tests SOURCES server_test.cpp bad_input_test.cpp cli_server_test.cpp sim_test.cpp
  plan_lane_test.cpp abuse_test.cpp secure_test.cpp resume_test.cpp fleet_test.cpp
  LIBS tseasl_client tseasl_sim_lib tseasl_core nlohmann_json::nlohmann_json)
target_include_directories(tseasl_server_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
add_dependencies(tseasl_server_tests tseasl-server tseasl tseasl-sim tseasl_stability tseasl_state_lattice tseasl_keasl tseasl_passthrough
  tseasl_tseasl_alpha tseasl_distance_threshold tseasl_adaptive_alpha tseasl_wrong_abi tseasl_no_factory
  tseasl_throwing tseasl_slow)
