# tseasl-warthog-adapter: the ROS 1 bridge (roscpp through its plain-CMake config, no catkin).
# ROS 1's message headers do not compile as C++20, so the ROS side (ros_io.cpp) is its own C++17
# library behind a plain-data header.
add_library(tseasl_warthog_ros_io STATIC src/ros_io.cpp)
set_target_properties(tseasl_warthog_ros_io PROPERTIES CXX_STANDARD 17)
target_include_directories(tseasl_warthog_ros_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(tseasl_warthog_ros_io SYSTEM PUBLIC ${roscpp_INCLUDE_DIRS} ${TSEASL_ROS_MSGS_INCLUDE_DIR})
target_link_libraries(tseasl_warthog_ros_io PUBLIC ${roscpp_LIBRARIES})

add_library(tseasl_warthog_adapter_lib STATIC src/grid_conversion.cpp src/adapter.cpp)
target_include_directories(tseasl_warthog_adapter_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tseasl_warthog_adapter_lib PUBLIC tseasl_warthog_ros_io tseasl_client tseasl_core yaml-cpp)
tseasl_warnings(tseasl_warthog_adapter_lib)

add_executable(tseasl-warthog-adapter src/main.cpp)
target_link_libraries(tseasl-warthog-adapter PRIVATE tseasl_warthog_adapter_lib CLI11::CLI11)
tseasl_warnings(tseasl-warthog-adapter)
install(TARGETS tseasl-warthog-adapter RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES config/warthog_adapter.yaml DESTINATION ${CMAKE_INSTALL_DATADIR}/tseasl/config)
