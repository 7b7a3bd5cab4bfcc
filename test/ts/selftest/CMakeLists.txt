# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#
# Self-test of the tstdepth_ts shim. Three ways in:
#   cmake -S test/ts/selftest -B build-ts-selftest      (standalone project)
#   cmake -S ts -B build-ts                         (shim standalone, selftest ON by default)
#   parent: add_subdirectory(test/ts) with -DTSTDEPTH_TS_SELFTEST=ON, or add_subdirectory(test/ts/selftest)
cmake_minimum_required(VERSION 3.16)

if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  project(tstdepth_ts_selftest LANGUAGES CXX)
  set(CMAKE_CXX_STANDARD 17)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  enable_testing()
endif()

if(NOT TARGET tstdepth_ts)
  # Stop test/ts/CMakeLists.txt from adding this directory a second time.
  set(TSTDEPTH_TS_SELFTEST_STANDALONE ON)
  add_subdirectory(.. ${CMAKE_CURRENT_BINARY_DIR}/tstdepth_ts)
endif()

set(_selftest_warnings)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set(_selftest_warnings -Wall -Wextra)
endif()

add_executable(tstdepth_ts_selftest
  test_main.cpp
  test_data_path.cpp
  test_mat_near.cpp
  test_options.cpp
  test_perf_logic.cpp
  test_print.cpp
)
target_link_libraries(tstdepth_ts_selftest PRIVATE tstdepth_ts)
target_compile_definitions(tstdepth_ts_selftest PRIVATE
  TSTDEPTH_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
target_compile_options(tstdepth_ts_selftest PRIVATE ${_selftest_warnings})

add_executable(tstdepth_ts_selftest_perf
  perf_main.cpp
  perf_selftest.cpp
)
target_link_libraries(tstdepth_ts_selftest_perf PRIVATE tstdepth_ts)
target_compile_options(tstdepth_ts_selftest_perf PRIVATE ${_selftest_warnings})

add_test(NAME tstdepth_ts_selftest COMMAND tstdepth_ts_selftest)
# Perf smoke run: few samples, short budget, and the CSV path is checked by the test itself.
add_test(NAME tstdepth_ts_selftest_perf
         COMMAND tstdepth_ts_selftest_perf --perf_min_samples=3 --perf_time_limit=0.2
                 --perf_write_csv=${CMAKE_CURRENT_BINARY_DIR}/perf_selftest.csv)
