# End-to-end tests of the Warthog adapter: a real roscore, the fake Warthog, the real server.
add_executable(tseasl_fake_warthog fake_warthog.cpp)
set_target_properties(tseasl_fake_warthog PROPERTIES CXX_STANDARD 17)  # ROS 1 message headers
target_include_directories(tseasl_fake_warthog SYSTEM PRIVATE ${roscpp_INCLUDE_DIRS} ${TSEASL_ROS_MSGS_INCLUDE_DIR})
target_link_libraries(tseasl_fake_warthog PRIVATE ${roscpp_LIBRARIES})

tseasl_add_test(tseasl_e2e_tests SOURCES warthog_e2e_test.cpp LIBS tseasl_core)
add_dependencies(tseasl_e2e_tests tseasl_fake_warthog tseasl-warthog-adapter tseasl-server tseasl_keasl
  tseasl_tseasl_alpha tseasl_passthrough tseasl_state_lattice tseasl_distance_threshold tseasl_adaptive_alpha)

# OccupancyGrid conversions (C++17 for the ROS messages on one side of the boundary).
add_executable(tseasl_adapter_ros_tests adapter_conversion_ros_test.cpp)
set_target_properties(tseasl_adapter_ros_tests PROPERTIES CXX_STANDARD 17)
target_link_libraries(tseasl_adapter_ros_tests PRIVATE tseasl_warthog_ros_io GTest::gtest GTest::gtest_main)
gtest_discover_tests(tseasl_adapter_ros_tests DISCOVERY_TIMEOUT 60)
tseasl_add_test(tseasl_adapter_tests SOURCES adapter_conversion_test.cpp LIBS tseasl_warthog_adapter_lib)
