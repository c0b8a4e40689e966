# Finds OpenCV's core, imgproc and imgcodecs and provides the targets opencv_core,
# opencv_imgproc, opencv_imgcodecs. Uses OpenCV's own package config when it is installed
# (Debian's libopencv-dev); otherwise the split -dev packages (libopencv-core-dev, ...), which
# ship headers and libraries but no config, are located directly.
find_package(OpenCV QUIET CONFIG COMPONENTS core imgproc imgcodecs)
if(OpenCV_FOUND)
  set(TseaslOpenCV_FOUND TRUE)
  return()
endif()
find_path(TSEASL_OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4)
foreach(module core imgproc imgcodecs)
  find_library(TSEASL_OPENCV_${module}_LIBRARY opencv_${module})
  if(TSEASL_OPENCV_${module}_LIBRARY AND TSEASL_OPENCV_INCLUDE_DIR AND NOT TARGET opencv_${module})
    add_library(opencv_${module} UNKNOWN IMPORTED)
    set_target_properties(opencv_${module} PROPERTIES
      IMPORTED_LOCATION ${TSEASL_OPENCV_${module}_LIBRARY}
      INTERFACE_INCLUDE_DIRECTORIES ${TSEASL_OPENCV_INCLUDE_DIR})
  endif()
endforeach()
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(TseaslOpenCV REQUIRED_VARS TSEASL_OPENCV_INCLUDE_DIR
  TSEASL_OPENCV_core_LIBRARY TSEASL_OPENCV_imgproc_LIBRARY TSEASL_OPENCV_imgcodecs_LIBRARY)
