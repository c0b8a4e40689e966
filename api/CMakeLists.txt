# tseasl::api: the generated protobuf / gRPC code of api/tseasl/v1 (no logic), and
# tseasl::api_convert: the one place where core types and messages are converted.
set(TSEASL_PROTOS tseasl/v1/types.proto tseasl/v1/planning.proto grpc/health/v1/health.proto)
set(TSEASL_API_GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/gen)
file(MAKE_DIRECTORY ${TSEASL_API_GEN_DIR})

set(TSEASL_PROTOS_ABS)
foreach(proto ${TSEASL_PROTOS})
  list(APPEND TSEASL_PROTOS_ABS ${CMAKE_CURRENT_SOURCE_DIR}/${proto})
endforeach()
set(generated)
foreach(proto ${TSEASL_PROTOS})
  get_filename_component(dir ${proto} DIRECTORY)
  get_filename_component(stem ${proto} NAME_WE)
  set(base ${TSEASL_API_GEN_DIR}/${dir}/${stem})
  set(outputs ${base}.pb.cc ${base}.pb.h ${base}.grpc.pb.cc ${base}.grpc.pb.h)
  add_custom_command(
    OUTPUT ${outputs}
    COMMAND ${TSEASL_PROTOC} --proto_path=${CMAKE_CURRENT_SOURCE_DIR} --cpp_out=${TSEASL_API_GEN_DIR}
            --grpc_out=${TSEASL_API_GEN_DIR} --plugin=protoc-gen-grpc=${TSEASL_GRPC_CPP_PLUGIN}
            ${CMAKE_CURRENT_SOURCE_DIR}/${proto}
    DEPENDS ${TSEASL_PROTOS_ABS}
    COMMENT "protoc ${proto}" VERBATIM)
  list(APPEND generated ${outputs})
endforeach()

add_library(tseasl_api SHARED ${generated})
add_library(tseasl::api ALIAS tseasl_api)
set_target_properties(tseasl_api PROPERTIES EXPORT_NAME api
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
target_include_directories(tseasl_api SYSTEM PUBLIC
  $<BUILD_INTERFACE:${TSEASL_API_GEN_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(tseasl_api PUBLIC protobuf::libprotobuf gRPC::grpc++)

add_library(tseasl_api_convert SHARED convert/src/convert.cpp)
add_library(tseasl::api_convert ALIAS tseasl_api_convert)
set_target_properties(tseasl_api_convert PROPERTIES EXPORT_NAME api_convert
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
target_include_directories(tseasl_api_convert PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/convert/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(tseasl_api_convert PUBLIC tseasl_api tseasl_core)
tseasl_warnings(tseasl_api_convert)

# The plugin SDK's results to messages and back (the server encodes, the CLI decodes); internal.
add_library(tseasl_api_plugin_convert STATIC convert/src/plugin_convert.cpp)
target_link_libraries(tseasl_api_plugin_convert PUBLIC tseasl_api_convert tseasl_plugin)
set_target_properties(tseasl_api_plugin_convert PROPERTIES POSITION_INDEPENDENT_CODE ON)
tseasl_warnings(tseasl_api_plugin_convert)

install(TARGETS tseasl_api tseasl_api_convert EXPORT tseaslTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ${TSEASL_API_GEN_DIR}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.h")
install(DIRECTORY tseasl DESTINATION ${CMAKE_INSTALL_DATADIR}/tseasl/proto FILES_MATCHING PATTERN "*.proto")
install(DIRECTORY convert/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
