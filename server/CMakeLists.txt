# tseasl-server: the gRPC planning service. The library holds everything but main(), so that
# tests and benchmarks can also run the server in-process.
find_package(OpenSSL REQUIRED)
add_library(tseasl_server_lib STATIC src/server_options.cpp src/worker_pool.cpp src/metrics.cpp src/session.cpp
  src/navigate_stream.cpp src/planner_service.cpp src/server.cpp src/auth.cpp src/limits.cpp)
target_include_directories(tseasl_server_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(tseasl_server_lib PUBLIC tseasl_plugin_host tseasl_api_convert tseasl_api_plugin_convert gRPC::grpc++
  gRPC::grpc++_reflection prometheus-cpp::pull spdlog::spdlog OpenSSL::Crypto)
target_compile_definitions(tseasl_server_lib PRIVATE TSEASL_VERSION="${PROJECT_VERSION}")
tseasl_warnings(tseasl_server_lib)

add_executable(tseasl-server src/main.cpp)
target_link_libraries(tseasl-server PRIVATE tseasl_server_lib CLI11::CLI11)
tseasl_warnings(tseasl-server)
install(TARGETS tseasl-server RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
