cmake_minimum_required(VERSION 3.22)
project(tseasl VERSION 0.1.0 LANGUAGES CXX)

# One build for the SDK, the plugins, the server, the clients, the tests and the benchmarks.
option(TSEASL_BUILD_TESTS "Build the GoogleTest suites" ON)
option(TSEASL_BUILD_BENCHMARKS "Build the Google Benchmark suites in bench/" ON)
option(TSEASL_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(TSEASL_TSAN "Build with ThreadSanitizer (exclusive with TSEASL_SANITIZE)" OFF)
option(TSEASL_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
option(TSEASL_BUILD_ROS_ADAPTER "Build the Warthog adapter (ROS 1) when roscpp is found" ON)
option(TSEASL_FUZZ "Build the libFuzzer harnesses in fuzz/ (Clang; everything with ASan and UBSan)" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(TseaslCompileOptions)

# Built artefacts land in predictable places so tests can find plugins as a user would.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR})
set(TSEASL_PLUGIN_OUTPUT_DIR ${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}/tseasl/plugins)
set(TSEASL_PLUGIN_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/tseasl/plugins)
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(TseaslOpenCV REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
# The wire contract and the service (Debian's gRPC and protobuf packages).
find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)
find_package(prometheus-cpp CONFIG REQUIRED)
find_program(TSEASL_PROTOC protoc REQUIRED)
find_program(TSEASL_GRPC_CPP_PLUGIN grpc_cpp_plugin REQUIRED)
# ROS 1 (Debian's roscpp and message packages) for the Warthog adapter; the rest builds without.
set(TSEASL_WITH_ROS OFF)
if(TSEASL_BUILD_ROS_ADAPTER)
  find_package(roscpp QUIET)
  # The message packages are header-only; their CMake configs need catkin, so look for headers.
  find_path(TSEASL_ROS_MSGS_INCLUDE_DIR nav_msgs/OccupancyGrid.h)
  find_path(TSEASL_ROS_MAP_MSGS_INCLUDE_DIR map_msgs/OccupancyGridUpdate.h)
  find_path(TSEASL_ROS_TRAJ_MSGS_INCLUDE_DIR trajectory_msgs/MultiDOFJointTrajectory.h)
  find_path(TSEASL_ROS_STD_MSGS_INCLUDE_DIR std_msgs/Bool.h)
  find_path(TSEASL_ROS_SENSOR_MSGS_INCLUDE_DIR sensor_msgs/Image.h)
  if(roscpp_FOUND AND TSEASL_ROS_MSGS_INCLUDE_DIR AND TSEASL_ROS_MAP_MSGS_INCLUDE_DIR AND TSEASL_ROS_TRAJ_MSGS_INCLUDE_DIR
     AND TSEASL_ROS_STD_MSGS_INCLUDE_DIR AND TSEASL_ROS_SENSOR_MSGS_INCLUDE_DIR)
    set(TSEASL_WITH_ROS ON)
  else()
    message(STATUS "roscpp or ROS message headers not found: the Warthog adapter is not built")
  endif()
endif()

add_subdirectory(api)
add_subdirectory(sdk)
add_subdirectory(plugins)
add_subdirectory(server)
add_subdirectory(clients)

if(TSEASL_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(TSEASL_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
add_subdirectory(bench/stability)
if(TSEASL_FUZZ)
  add_subdirectory(fuzz)
endif()

# Installed SDK: headers, libraries and a package config for plugins built out of tree.
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/tseaslConfig.cmake.in
  ${CMAKE_BINARY_DIR}/tseaslConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/tseasl)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/tseaslConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(EXPORT tseaslTargets NAMESPACE tseasl:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/tseasl)
install(FILES ${CMAKE_BINARY_DIR}/tseaslConfig.cmake ${CMAKE_BINARY_DIR}/tseaslConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/tseasl)
install(DIRECTORY deploy/config/ DESTINATION ${CMAKE_INSTALL_DATADIR}/tseasl/config)
