# Finds individual OpenCV modules from Debian's per-module -dev packages
# (libopencv-core-dev, ...), which ship headers and libraries but not OpenCVConfig.cmake.
# Creates an imported target OpenCV::<module> for each requested component.
find_path(OpenCVModules_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4)
set(_ocv_ok TRUE)
foreach(_m IN LISTS OpenCVModules_FIND_COMPONENTS)
  find_library(OpenCVModules_${_m}_LIBRARY opencv_${_m})
  if(OpenCVModules_${_m}_LIBRARY AND OpenCVModules_INCLUDE_DIR)
    if(NOT TARGET OpenCV::${_m})
      add_library(OpenCV::${_m} UNKNOWN IMPORTED)
      set_target_properties(OpenCV::${_m} PROPERTIES
        IMPORTED_LOCATION ${OpenCVModules_${_m}_LIBRARY}
        INTERFACE_INCLUDE_DIRECTORIES ${OpenCVModules_INCLUDE_DIR})
    endif()
    set(OpenCVModules_${_m}_FOUND TRUE)
  else()
    set(_ocv_ok FALSE)
  endif()
endforeach()
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(OpenCVModules
  REQUIRED_VARS OpenCVModules_INCLUDE_DIR _ocv_ok HANDLE_COMPONENTS)
