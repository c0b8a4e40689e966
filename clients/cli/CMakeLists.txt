add_executable(tseasl src/main.cpp src/plan.cpp src/scen_check.cpp src/gen_forest.cpp src/plugins.cpp
  src/setup.cpp src/pose_arg.cpp)
target_link_libraries(tseasl PRIVATE tseasl_plugin_host tseasl_api_plugin_convert tseasl_client CLI11::CLI11 nlohmann_json::nlohmann_json)
tseasl_warnings(tseasl)
install(TARGETS tseasl RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
