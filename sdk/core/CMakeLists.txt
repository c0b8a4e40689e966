# tseasl::core: types and algorithms (cost maps, robot model, trajectories, lattice and control
# sets, swaths, heuristics, ARA*, velocity profiles, MHD and route sides, map I/O, pictures).
add_library(tseasl_core SHARED
  src/pure_pursuit.cpp
  src/ara_star.cpp
  src/costmap.cpp
  src/edge_check_cache.cpp
  src/evaluation.cpp
  src/grid_dijkstra.cpp
  src/homotopy.cpp
  src/lattice.cpp
  src/lattice_search.cpp
  src/map_io.cpp
  src/map_ops.cpp
  src/mhd.cpp
  src/movingai.cpp
  src/forest.cpp
  src/render.cpp
  src/robot_model.cpp
  src/spiral.cpp
  src/terrain.cpp
  src/trajectory.cpp
  src/trajectory_repair.cpp
)
add_library(tseasl::core ALIAS tseasl_core)
set_target_properties(tseasl_core PROPERTIES OUTPUT_NAME tseasl_core EXPORT_NAME core
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
target_include_directories(tseasl_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(tseasl_core PUBLIC cxx_std_20)
target_link_libraries(tseasl_core
  PUBLIC Eigen3::Eigen
  PRIVATE opencv_core opencv_imgproc opencv_imgcodecs yaml-cpp)
tseasl_warnings(tseasl_core)

install(TARGETS tseasl_core EXPORT tseaslTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
