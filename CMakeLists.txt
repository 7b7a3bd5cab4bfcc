# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#
# Standalone build of the cv::tstdepth module against an installed OpenCV (Debian 12: 4.6 + contrib).
#   cmake -S . -B build -DCMAKE_BUILD_TYPE=Release && cmake --build build -j2 && ctest --test-dir build
# The module itself lives in modules/tstdepth/ and can also be dropped into an opencv_contrib checkout
# (OPENCV_EXTRA_MODULES_PATH); see modules/tstdepth/CMakeLists.txt.
cmake_minimum_required(VERSION 3.16)
project(tstdepth VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# x86-64: AVX2+FMA is the baseline of every x86-64 CPU this targets (robot PCs); the AVX-512 kernels
# are built beside it and chosen at run time. SSE2 builds for any x86-64 CPU, with the AVX2 and
# AVX-512 builds of the universal-intrinsics kernels dispatched (a portable binary; the rest of
# the library, Eigen's GEMM included, at SSE2). NONE: the compiler's baseline and nothing else,
# which other processors take (ARM64: NEON is part of the ISA).
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64")
  set(tstdepth_default_baseline AVX2)
else()
  set(tstdepth_default_baseline NONE)
endif()
set(TSTDEPTH_CPU_BASELINE "${tstdepth_default_baseline}" CACHE STRING "Instruction set baseline: NONE, SSE2, AVX2, AVX512 or NATIVE")
set_property(CACHE TSTDEPTH_CPU_BASELINE PROPERTY STRINGS NONE SSE2 AVX2 AVX512 NATIVE)
option(TSTDEPTH_BUILD_TESTS "Build opencv_test_tstdepth and opencv_perf_tstdepth" ON)
option(TSTDEPTH_BUILD_SAMPLES "Build the sample binaries" ON)

find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio dnn OPTIONAL_COMPONENTS hdf)
add_compile_definitions($<$<BOOL:${OpenCV_hdf_FOUND}>:TSTDEPTH_HAVE_HDF>)  # NYU labeled .mat reader
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)

# ---- Reliability builds (doc/reliability.md) -------------------------------------------
# TSTDEPTH_SANITIZE: library, tests and samples with AddressSanitizer + UndefinedBehaviorSanitizer
#   (any UB aborts). Use a separate build dir, e.g. build-asan.
# TSTDEPTH_FUZZ: the libFuzzer targets in test/fuzz/ (clang only; the library gets fuzzer coverage
#   instrumentation + ASan/UBSan). Use a separate build dir, e.g. build-fuzz.
option(TSTDEPTH_SANITIZE "Build with -fsanitize=address,undefined" OFF)
option(TSTDEPTH_FUZZ "Build the libFuzzer targets in test/fuzz/ (needs clang)" OFF)
if(TSTDEPTH_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "TSTDEPTH_FUZZ=ON needs clang: -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
  set(TSTDEPTH_SANITIZE ON)
endif()
if(TSTDEPTH_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  add_compile_definitions(TSTDEPTH_SANITIZED_BUILD=1)
endif()
# --------------------------------------------------------------------------------------------------

enable_testing()
if(TSTDEPTH_BUILD_TESTS)
  find_package(GTest REQUIRED)
  add_subdirectory(test/ts)
endif()
add_subdirectory(modules/tstdepth)
if(TSTDEPTH_FUZZ)  # reliability (doc/reliability.md)
  add_subdirectory(test/fuzz)
endif()

option(TSTDEPTH_BUILD_SYNTH "Build the synthetic RGB-D generator (needs EGL, assimp, libzip)" ON)
if(TSTDEPTH_BUILD_SYNTH)
  add_subdirectory(tools/synth)
endif()
include(cmake/install.cmake)
if(TSTDEPTH_BUILD_TESTS)
  # One C++ style (.clang-format); clang-format 14 is Debian 12's, which scripts/install_deps.sh installs.
  find_program(TSTDEPTH_CLANG_FORMAT NAMES clang-format-14 clang-format)
  if(TSTDEPTH_CLANG_FORMAT)
    add_test(NAME format_check COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/format.sh --check)
  else()
    message(STATUS "tstdepth: clang-format not found, no format_check test (apt-get install clang-format)")
  endif()
endif()
if(TSTDEPTH_BUILD_TESTS AND TSTDEPTH_BUILD_SAMPLES)
  # Install into a temporary prefix, then build and run samples/downstream_cpp against it.
  add_test(NAME install_downstream COMMAND bash ${PROJECT_SOURCE_DIR}/test/install_downstream.sh ${CMAKE_BINARY_DIR})
endif()
