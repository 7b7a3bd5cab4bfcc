# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#
# OpenCV 4.6 for the ARM64 cross build (cmake/toolchains/aarch64-linux-gnu.cmake): the modules
# this project links, from Debian's arm64 packages unpacked into CMAKE_SYSROOT. Debian's own
# OpenCVConfig.cmake would demand every contrib module's library.
set(OpenCV_VERSION 4.6.0)
set(OpenCV_VERSION_MAJOR 4)
set(OpenCV_VERSION_MINOR 6)
set(OpenCV_VERSION_PATCH 0)
set(_tstdepth_cv_lib ${CMAKE_SYSROOT}/usr/lib/aarch64-linux-gnu)
set(OpenCV_INCLUDE_DIRS ${CMAKE_SYSROOT}/usr/include/opencv4 ${CMAKE_SYSROOT}/usr/include/aarch64-linux-gnu/opencv4)
set(OpenCV_LIBS)
foreach(module core imgproc imgcodecs videoio dnn)
  if(NOT EXISTS ${_tstdepth_cv_lib}/libopencv_${module}.so)
    set(OpenCV_FOUND FALSE)
    set(OpenCV_NOT_FOUND_MESSAGE "libopencv_${module}.so is not in ${_tstdepth_cv_lib}")
    return()
  endif()
  if(NOT TARGET opencv_${module})
    add_library(opencv_${module} SHARED IMPORTED)
    set_target_properties(opencv_${module} PROPERTIES IMPORTED_LOCATION ${_tstdepth_cv_lib}/libopencv_${module}.so
                          INTERFACE_INCLUDE_DIRECTORIES "${OpenCV_INCLUDE_DIRS}")
  endif()
  list(APPEND OpenCV_LIBS opencv_${module})
  set(OpenCV_${module}_FOUND TRUE)
endforeach()
set(OpenCV_hdf_FOUND FALSE)
set(OpenCV_FOUND TRUE)
