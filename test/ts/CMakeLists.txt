# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#
# tstdepth_ts: a small OpenCV-ts-compatible test/perf shim over GoogleTest.
#
# Debian does not package OpenCV's own opencv_ts, so tests include our
# <opencv2/ts.hpp> instead. Usage from the parent project:
#
#   add_subdirectory(ts)
#   target_link_libraries(my_test PRIVATE tstdepth_ts)
#   target_compile_definitions(my_test PRIVATE TSTDEPTH_TEST_DATA_DIR="${CMAKE_SOURCE_DIR}/test/data")
#
# The shim can also be configured on its own: `cmake -S ts -B build-ts` (the
# self-test is then ON by default).
cmake_minimum_required(VERSION 3.16)

if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  project(tstdepth_ts LANGUAGES CXX)
  set(CMAKE_CXX_STANDARD 17)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  set(_tstdepth_ts_selftest_default ON)
  enable_testing()
else()
  set(_tstdepth_ts_selftest_default OFF)
endif()

option(TSTDEPTH_TS_SELFTEST "Build the tstdepth_ts self-test executables" ${_tstdepth_ts_selftest_default})

# --- dependencies (the parent may already have found them) -------------------
if(NOT OpenCV_FOUND)
  find_package(OpenCV REQUIRED core imgproc)
endif()

if(NOT TARGET GTest::gtest)
  find_package(GTest QUIET)
  if(NOT GTest_FOUND AND NOT GTEST_FOUND AND EXISTS /usr/src/googletest/CMakeLists.txt)
    # Debian's libgtest-dev always ships the sources; build them if no package config is usable.
    set(INSTALL_GTEST OFF CACHE BOOL "" FORCE)
    set(BUILD_GMOCK OFF CACHE BOOL "" FORCE)
    add_subdirectory(/usr/src/googletest ${CMAKE_BINARY_DIR}/_tstdepth_googletest EXCLUDE_FROM_ALL)
    add_library(GTest::gtest ALIAS gtest)
  elseif(NOT TARGET GTest::gtest)
    message(FATAL_ERROR "tstdepth_ts: GoogleTest not found (install libgtest-dev)")
  endif()
endif()

if(NOT TARGET Threads::Threads)
  find_package(Threads REQUIRED)
endif()

# --- the library --------------------------------------------------------------
add_library(tstdepth_ts STATIC
  src/ts_data.cpp
  src/ts_mat.cpp
  src/ts_options.cpp
  src/ts_main.cpp
  src/perf_stats.cpp
  src/perf_sampler.cpp
  src/perf_testbase.cpp
  src/perf_report.cpp
)
target_include_directories(tstdepth_ts PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR}/include
  ${OpenCV_INCLUDE_DIRS})
target_link_libraries(tstdepth_ts PUBLIC GTest::gtest ${OpenCV_LIBS} Threads::Threads)
target_compile_features(tstdepth_ts PUBLIC cxx_std_17)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(tstdepth_ts PRIVATE -Wall -Wextra)
endif()

if(TSTDEPTH_TS_SELFTEST AND NOT TSTDEPTH_TS_SELFTEST_STANDALONE)
  add_subdirectory(selftest)
endif()
