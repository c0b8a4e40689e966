# tseasl-sim: simulated robots in partially observed worlds, in closed loop with the server.
add_library(tseasl_sim_lib STATIC src/world.cpp src/robot_run.cpp src/records.cpp)
target_include_directories(tseasl_sim_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tseasl_sim_lib PUBLIC tseasl_client tseasl_core)
tseasl_warnings(tseasl_sim_lib)

add_executable(tseasl-sim src/main.cpp)
target_link_libraries(tseasl-sim PRIVATE tseasl_sim_lib CLI11::CLI11)
tseasl_warnings(tseasl-sim)
install(TARGETS tseasl-sim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
