# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
# The version of cmake/arm64/OpenCVConfig.cmake (Debian 12's arm64 OpenCV).
set(PACKAGE_VERSION 4.6.0)
if(PACKAGE_FIND_VERSION VERSION_GREATER PACKAGE_VERSION OR
   (PACKAGE_FIND_VERSION_MAJOR AND NOT PACKAGE_FIND_VERSION_MAJOR EQUAL 4))
  set(PACKAGE_VERSION_COMPATIBLE FALSE)
else()
  set(PACKAGE_VERSION_COMPATIBLE TRUE)
endif()
