# tseasl::plugin: the plugin interfaces, parameters and status values, the export macro and the
# ABI version (what a plugin links against).
add_library(tseasl_plugin SHARED src/status.cpp src/parameters.cpp src/lattice_parameters.cpp src/lattice_support.cpp src/arbitration.cpp)
add_library(tseasl::plugin ALIAS tseasl_plugin)
set_target_properties(tseasl_plugin PROPERTIES EXPORT_NAME plugin
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
target_include_directories(tseasl_plugin PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# Boost.DLL on std::filesystem: no Boost.Filesystem library needed.
target_compile_definitions(tseasl_plugin PUBLIC BOOST_DLL_USE_STD_FS)
target_link_libraries(tseasl_plugin PUBLIC tseasl_core Boost::headers)
tseasl_warnings(tseasl_plugin)

# tseasl::plugin_host: what a host links against: the Boost.DLL loader and the YAML config.
add_library(tseasl_plugin_host SHARED src/plugin_loader.cpp src/config.cpp src/registry.cpp)
add_library(tseasl::plugin_host ALIAS tseasl_plugin_host)
set_target_properties(tseasl_plugin_host PROPERTIES EXPORT_NAME plugin_host
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
target_link_libraries(tseasl_plugin_host PUBLIC tseasl_plugin yaml-cpp ${CMAKE_DL_LIBS})
# Where plugins live relative to the installation (and build) prefix, for defaultPluginDirs().
target_compile_definitions(tseasl_plugin_host PRIVATE TSEASL_PLUGIN_RELDIR="${TSEASL_PLUGIN_INSTALL_DIR}")
tseasl_warnings(tseasl_plugin_host)

install(TARGETS tseasl_plugin tseasl_plugin_host EXPORT tseaslTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

# Adds a plugin shared object: tseasl_plugin(<name> SOURCES ...) builds plugins/tseasl_<name>.so.
function(tseasl_add_plugin name)
  cmake_parse_arguments(ARG "" "" "SOURCES" ${ARGN})
  set(target tseasl_${name})
  add_library(${target} MODULE ${ARG_SOURCES})
  set_target_properties(${target} PROPERTIES PREFIX "" OUTPUT_NAME tseasl_${name}
    LIBRARY_OUTPUT_DIRECTORY ${TSEASL_PLUGIN_OUTPUT_DIR}
    CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
    INSTALL_RPATH "$ORIGIN/../..")
  target_link_libraries(${target} PRIVATE tseasl_plugin)
  tseasl_warnings(${target})
  install(TARGETS ${target} LIBRARY DESTINATION ${TSEASL_PLUGIN_INSTALL_DIR})
endfunction()
