# tseasl::client: the C++ client of the Navigate stream, Plan, ListProfiles and health.
add_library(tseasl_client SHARED src/client.cpp)
add_library(tseasl::client ALIAS tseasl_client)
set_target_properties(tseasl_client PROPERTIES EXPORT_NAME client
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
target_include_directories(tseasl_client PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(tseasl_client PUBLIC tseasl_api_convert gRPC::grpc++ Threads::Threads)
tseasl_warnings(tseasl_client)
install(TARGETS tseasl_client EXPORT tseaslTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
