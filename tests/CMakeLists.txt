include(GoogleTest)

# Real data from outside the project (../shared/data beside the checkout), read in place.
set(TSEASL_SHARED_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH "External maps and scenarios")

add_library(tseasl_test_support INTERFACE)
target_include_directories(tseasl_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_compile_definitions(tseasl_test_support INTERFACE
  TSEASL_SHARED_DATA_DIR="${TSEASL_SHARED_DATA_DIR}"
  TSEASL_PLUGIN_DIR="${TSEASL_PLUGIN_OUTPUT_DIR}"
  TSEASL_TEST_PLUGIN_DIR="${CMAKE_BINARY_DIR}/test_plugins"
  TSEASL_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
  TSEASL_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_link_libraries(tseasl_test_support INTERFACE GTest::gtest GTest::gtest_main)

# The TSan build reads its suppressions (for Debian's uninstrumented gRPC libraries) from here.
set(TSEASL_TEST_ENVIRONMENT "")
if(TSEASL_TSAN)
  set(TSEASL_TEST_ENVIRONMENT "TSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/tsan.supp second_deadlock_stack=1")
endif()

function(tseasl_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE tseasl_test_support ${ARG_LIBS})
  target_link_libraries(${name} PRIVATE tseasl_test_compile_options)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 ENVIRONMENT "${TSEASL_TEST_ENVIRONMENT}")
endfunction()

add_subdirectory(unit)
add_subdirectory(plugins)
add_subdirectory(integration)

# The installed SDK used from outside the tree (needs the whole build: it installs it).
add_test(NAME Sdk.OutOfTreePluginIsServedByTheInstalledServer
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/sdk/out_of_tree_plugin.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
set_tests_properties(Sdk.OutOfTreePluginIsServedByTheInstalledServer PROPERTIES TIMEOUT 600)

# The deploy files (nginx, systemd, Kubernetes, the Containerfile), checked offline.
add_test(NAME DeployFiles.PassNginxSystemdAndSchemaChecks
  COMMAND ${CMAKE_SOURCE_DIR}/scripts/check-deploy.sh ${CMAKE_BINARY_DIR})
set_tests_properties(DeployFiles.PassNginxSystemdAndSchemaChecks PROPERTIES TIMEOUT 120)

# The Warthog adapter (ROS 1), when it is built.
if(TSEASL_WITH_ROS)
  add_subdirectory(e2e)
endif()
