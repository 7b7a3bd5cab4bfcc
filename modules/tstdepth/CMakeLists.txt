# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#
# cv::tstdepth — Token-Sharing Transformer (TST) monocular depth estimation.
#
# Two ways to build this folder:
#  * in-tree: found through OPENCV_EXTRA_MODULES_PATH=<repo>/modules by OpenCV's own build, whose
#    ocv_define_module globs include/, src/ (recursively), test/ and perf/ and builds
#    opencv_tstdepth, opencv_test_tstdepth and opencv_perf_tstdepth with the real opencv_ts.
#    OpenCV must be configured WITH_EIGEN. scripts/build_intree.sh does it (doc/platforms.md).
#  * standalone: from the repository's top-level CMakeLists.txt against an installed OpenCV.
set(the_description "Token-Sharing Transformer (TST) monocular depth estimation")

# The GEMM, depthwise, Winograd and few-output kernels are also built for AVX-512 and chosen at
# run time (OpenCV's CPU detection), whatever the baseline; the BF16 GEMM also needs AVX512-BF16 (GCC >= 10,
# Clang >= 9), the int8 GEMM AVX512-VNNI. Without these flags the *_avx512.cpp files compile to stubs that say so.
function(tstdepth_set_avx512_flags)
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag("-mavx512f -mavx512bw -mavx512vl -mavx512dq" TSTDEPTH_HAVE_AVX512_FLAGS)
  if(NOT TSTDEPTH_HAVE_AVX512_FLAGS)
    return()
  endif()
  set(kernels ${CMAKE_CURRENT_SOURCE_DIR}/src/kernels)
  set(gnu_quiet "$<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>")
  set_source_files_properties(${kernels}/gemm_avx512.cpp ${kernels}/depthwise_conv_avx512.cpp
                              ${kernels}/winograd_conv_avx512.cpp ${kernels}/conv_few_outputs_avx512.cpp
    PROPERTIES COMPILE_OPTIONS "-mavx512f;-mavx512bw;-mavx512vl;-mavx512dq;-mfma;${gnu_quiet}")
  check_cxx_compiler_flag("-mavx512f -mavx512bw -mavx512vnni" TSTDEPTH_HAVE_AVX512VNNI_FLAGS)
  if(TSTDEPTH_HAVE_AVX512VNNI_FLAGS)
    set_source_files_properties(${kernels}/gemm_int8_vnni.cpp PROPERTIES
      COMPILE_OPTIONS "-mavx512f;-mavx512bw;-mavx512vl;-mavx512dq;-mavx512vnni;-mfma;${gnu_quiet}")
  endif()
  check_cxx_compiler_flag("-mavx512f -mavx512bw -mavx512bf16" TSTDEPTH_HAVE_AVX512BF16_FLAGS)
  if(TSTDEPTH_HAVE_AVX512BF16_FLAGS)
    set_source_files_properties(${kernels}/gemm_bf16_avx512.cpp PROPERTIES
      COMPILE_OPTIONS "-mavx512f;-mavx512bw;-mavx512vl;-mavx512dq;-mavx512bf16;-mfma;${gnu_quiet}")
  endif()
endfunction()

# Whole-model tests read fixtures that the PyTorch reference writes at test time (tens of MB, not
# committed) into the build's tstdepth_fixtures/: python3-torch makes them (ctest
# roundtrip_fixtures), then the C++ round trip and ONNX Runtime read them.
set(TSTDEPTH_FIXTURE_DIR ${CMAKE_BINARY_DIR}/tstdepth_fixtures)

# The universal-intrinsics kernels: src/kernels/<name>.simd.hpp, built at the baseline inside
# <name>.dispatch.cpp and again for each dispatched instruction set, chosen at run time
# (src/kernels/kernel_dispatch.hpp). In-tree, OpenCV's ocv_add_dispatched_file builds them for
# the sets of its CPU_DISPATCH; standalone, the loop after add_library below does the same.
set(tstdepth_dispatched_kernels gemm_universal winograd_conv_universal conv_few_outputs_universal softmax
    universal_isa)

# What the tests need to know of the build: where the repository's data is, and what the
# universal-intrinsics kernels were built for: the baseline's instruction set (AVX-512, AVX2,
# SSE2, NEON; NATIVE: whatever -march=native gives) and the dispatched ones (AVX2, AVX512_SKX).
function(tstdepth_configure_test_target target baseline_isa dispatched)
  get_filename_component(repo ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)
  string(REPLACE ";" " " dispatched "${dispatched}")
  target_compile_definitions(${target} PRIVATE TSTDEPTH_TEST_DATA_DIR="${repo}/test/data"
    TSTDEPTH_MODELS_DIR="${repo}/models" TSTDEPTH_ROUNDTRIP_DIR="${TSTDEPTH_FIXTURE_DIR}"
    TSTDEPTH_EXPECTED_UNIVERSAL_ISA="${baseline_isa}" TSTDEPTH_EXPECTED_DISPATCHED_SETS="${dispatched}")
endfunction()

if(COMMAND ocv_define_module)
  if(NOT HAVE_EIGEN)
    ocv_module_disable(tstdepth)
  endif()
  set(CMAKE_CXX_STANDARD 17)  # OpenCV 4.6 builds its modules as C++11
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  foreach(name ${tstdepth_dispatched_kernels})
    ocv_add_dispatched_file(kernels/${name} AVX2 AVX512_SKX)
  endforeach()
  ocv_define_module(tstdepth opencv_core opencv_imgproc opencv_imgcodecs opencv_dnn
                    OPTIONAL opencv_videoio WRAP python)
  ocv_include_directories(${EIGEN_INCLUDE_PATH})
  tstdepth_set_avx512_flags()
  if(CMAKE_SYSTEM_PROCESSOR MATCHES "aarch64|arm64")
    set(baseline_isa NEON)
  elseif(";${CPU_BASELINE_FINAL};" MATCHES ";AVX512_SKX;")
    set(baseline_isa AVX-512)
  elseif(";${CPU_BASELINE_FINAL};" MATCHES ";AVX2;")
    set(baseline_isa AVX2)
  else()
    set(baseline_isa SSE2)
  endif()
  set(dispatched "")
  foreach(set_name AVX2 AVX512_SKX)
    if(";${CPU_DISPATCH_FINAL};" MATCHES ";${set_name};")
      list(APPEND dispatched ${set_name})
    endif()
  endforeach()
  foreach(target opencv_test_tstdepth opencv_perf_tstdepth)
    if(TARGET ${target})
      tstdepth_configure_test_target(${target} "${baseline_isa}" "${dispatched}")
    endif()
  endforeach()
  return()
endif()

file(GLOB_RECURSE tstdepth_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(opencv_tstdepth SHARED ${tstdepth_sources})
target_include_directories(opencv_tstdepth
  PUBLIC  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> ${OpenCV_INCLUDE_DIRS}
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(opencv_tstdepth PUBLIC ${OpenCV_LIBS} PRIVATE Eigen3::Eigen Threads::Threads)
target_compile_options(opencv_tstdepth PRIVATE -Wall -Wextra)
# The library registers its layers when it is loaded; keep it linked even if a binary only
# reaches cv::dnn (--as-needed would otherwise drop it).
target_link_options(opencv_tstdepth INTERFACE "LINKER:--no-as-needed")

set(tstdepth_avx2_flags -mavx2 -mfma -mf16c)
set(tstdepth_avx512_skx_flags -mavx512f -mavx512cd -mavx512bw -mavx512vl -mavx512dq ${tstdepth_avx2_flags})
set(tstdepth_dispatch "")
if(TSTDEPTH_CPU_BASELINE STREQUAL "SSE2")
  set(tstdepth_dispatch AVX2 AVX512_SKX)
elseif(TSTDEPTH_CPU_BASELINE STREQUAL "AVX2")
  target_compile_options(opencv_tstdepth PRIVATE ${tstdepth_avx2_flags})
  set(tstdepth_dispatch AVX512_SKX)
elseif(TSTDEPTH_CPU_BASELINE STREQUAL "AVX512")
  target_compile_options(opencv_tstdepth PRIVATE ${tstdepth_avx512_skx_flags})
elseif(TSTDEPTH_CPU_BASELINE STREQUAL "NATIVE")
  target_compile_options(opencv_tstdepth PRIVATE -march=native)
elseif(NOT TSTDEPTH_CPU_BASELINE STREQUAL "NONE")
  message(FATAL_ERROR "TSTDEPTH_CPU_BASELINE=${TSTDEPTH_CPU_BASELINE}: use NONE, SSE2, AVX2, AVX512 or NATIVE")
endif()
if(NOT TSTDEPTH_CPU_BASELINE STREQUAL "NONE")
  tstdepth_set_avx512_flags()
endif()

# What ocv_add_dispatched_file does in-tree: per kernel and dispatched set, a file that compiles
# src/kernels/<name>.simd.hpp with that set's flags, and <name>.simd_declarations.hpp, which
# declares each build's functions for the dispatcher (written only when their text changes, so
# that a re-configure rebuilds nothing).
function(tstdepth_write_if_changed path text)
  if(EXISTS "${path}")
    file(READ "${path}" old)
    if(old STREQUAL text)
      return()
    endif()
  endif()
  file(WRITE "${path}" "${text}")
endfunction()
set(generated ${CMAKE_CURRENT_BINARY_DIR}/dispatch)
foreach(name ${tstdepth_dispatched_kernels})
  set(simd ${CMAKE_CURRENT_SOURCE_DIR}/src/kernels/${name}.simd.hpp)
  set(declarations "#define CV_CPU_SIMD_FILENAME \"${simd}\"\n")
  set(modes "BASELINE")
  foreach(set_name ${tstdepth_dispatch})
    string(TOLOWER ${set_name} lower)
    set(source ${generated}/kernels/${name}.${lower}.cpp)
    tstdepth_write_if_changed(${source} "#define CV_CPU_DISPATCH_MODE ${set_name}\n#include \"${simd}\"\n")
    target_sources(opencv_tstdepth PRIVATE ${source})
    # (GCC 12 warns of uninitialised lanes inside its own AVX-512 headers, as for *_avx512.cpp)
    set_source_files_properties(${source} PROPERTIES COMPILE_OPTIONS
      "${tstdepth_${lower}_flags};$<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>")
    string(APPEND declarations "#define CV_CPU_DISPATCH_MODE ${set_name}\n"
           "#include \"${CMAKE_CURRENT_SOURCE_DIR}/src/kernels/simd_declarations.hpp\"\n")
    set(modes "${set_name}, ${modes}")
  endforeach()
  string(APPEND declarations "#define CV_CPU_DISPATCH_MODES_ALL ${modes}\n#undef CV_CPU_SIMD_FILENAME\n")
  tstdepth_write_if_changed(${generated}/kernels/${name}.simd_declarations.hpp "${declarations}")
endforeach()
target_include_directories(opencv_tstdepth PRIVATE ${generated})
foreach(set_name AVX2 AVX512_SKX)
  if(set_name IN_LIST tstdepth_dispatch)
    target_compile_definitions(opencv_tstdepth PRIVATE TSTDEPTH_DISPATCHED_${set_name}=1)
  endif()
endforeach()

if(TSTDEPTH_BUILD_TESTS)
  file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test/*.cpp)
  add_executable(opencv_test_tstdepth ${test_sources})
  target_link_libraries(opencv_test_tstdepth PRIVATE opencv_tstdepth tstdepth_ts)
  # (the kernel tests include the internal headers as ../src/..., which works in-tree too)
  target_include_directories(opencv_test_tstdepth PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/test)
  if(CMAKE_SYSTEM_PROCESSOR MATCHES "aarch64|arm64")
    set(baseline_isa NEON)
  elseif(TSTDEPTH_CPU_BASELINE MATCHES "NONE|SSE2")
    set(baseline_isa SSE2)
  elseif(TSTDEPTH_CPU_BASELINE STREQUAL "AVX512")
    set(baseline_isa AVX-512)
  else()
    set(baseline_isa ${TSTDEPTH_CPU_BASELINE})
  endif()
  tstdepth_configure_test_target(opencv_test_tstdepth "${baseline_isa}" "${tstdepth_dispatch}")
  add_test(NAME opencv_test_tstdepth COMMAND opencv_test_tstdepth --gtest_filter=-TstRoundtrip.*)
  # The kernels and fused layers again on the AVX2 / Eigen path (the run above takes the AVX-512
  # kernels wherever the CPU has them).
  add_test(NAME opencv_test_tstdepth_avx2_kernels
           COMMAND opencv_test_tstdepth --gtest_filter=*Kernels_*:*InvertedResidual*:*SelectiveFeatureFusion*:*DepthHead*)
  set_tests_properties(opencv_test_tstdepth_avx2_kernels PROPERTIES ENVIRONMENT TSTDEPTH_DISABLE_AVX512=1)
  # ... and the fused layers on the universal-intrinsics GEMM instead of Eigen's.
  add_test(NAME opencv_test_tstdepth_universal_gemm
           COMMAND opencv_test_tstdepth --gtest_filter=*Kernels_*:*InvertedResidual*:*SelectiveFeatureFusion*:*DepthHead*:*UniversalIntrinsics*)
  set_tests_properties(opencv_test_tstdepth_universal_gemm PROPERTIES
                       ENVIRONMENT "TSTDEPTH_DISABLE_AVX512=1;TSTDEPTH_GEMM=universal")
  # The AVX-512 kernels follow OpenCV's CPU detection, its OPENCV_CPU_DISABLE switch included.
  add_test(NAME opencv_cpu_disable_turns_avx512_kernels_off
           COMMAND opencv_test_tstdepth --gtest_filter=*UniversalIntrinsics*)
  set_tests_properties(opencv_cpu_disable_turns_avx512_kernels_off PROPERTIES
                       ENVIRONMENT OPENCV_CPU_DISABLE=AVX512F PASS_REGULAR_EXPRESSION "AVX-512 kernels off")

  if(TSTDEPTH_BUILD_SAMPLES)
    add_test(NAME sample_cli COMMAND bash ${PROJECT_SOURCE_DIR}/test/cli_tests.sh
             ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} ${PROJECT_SOURCE_DIR})
    # The soak benchmark's short form: two estimators on two threads over 490 frames of changing
    # sizes and types; fails on any malformed depth map (doc/reliability.md has the long runs).
    add_test(NAME soak_short COMMAND tstdepth_soak --model=${PROJECT_SOURCE_DIR}/models/tst-s.onnx
             --frames=490 --estimators=2 --sample-every=245)
  endif()

  find_program(TSTDEPTH_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
  if(TSTDEPTH_PYTHON)
    add_test(NAME python_reference_model
             COMMAND ${TSTDEPTH_PYTHON} -m unittest discover -s test/tools
             WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    add_test(NAME roundtrip_fixtures
             COMMAND ${TSTDEPTH_PYTHON} tools/make_roundtrip_fixtures.py --out ${TSTDEPTH_FIXTURE_DIR}
             WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(roundtrip_fixtures PROPERTIES FIXTURES_SETUP tstdepth_models)
    add_test(NAME opencv_test_tstdepth_roundtrip
             COMMAND opencv_test_tstdepth --gtest_filter=TstRoundtrip.*)
    add_test(NAME onnxruntime_standard_form
             COMMAND ${TSTDEPTH_PYTHON} tools/check_ort.py --dir ${TSTDEPTH_FIXTURE_DIR}
             WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(opencv_test_tstdepth_roundtrip onnxruntime_standard_form PROPERTIES
                         FIXTURES_REQUIRED tstdepth_models)
    # check_ort.py says SKIP (and exits 0) only where Node.js or onnxruntime-node is missing.
    set_tests_properties(onnxruntime_standard_form PROPERTIES SKIP_REGULAR_EXPRESSION "SKIP")
    if(TSTDEPTH_BUILD_SAMPLES)  # the peers benchmark end to end, one tiny case
      add_test(NAME compare_peers_smoke
               COMMAND bash ${PROJECT_SOURCE_DIR}/test/smoke_compare_peers.sh ${CMAKE_BINARY_DIR})
    endif()
  else()
    message(WARNING "/usr/bin/python3 not found: the PyTorch reference and round-trip tests are not registered")
  endif()

  file(GLOB perf_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/perf/*.cpp)
  add_executable(opencv_perf_tstdepth ${perf_sources})
  target_link_libraries(opencv_perf_tstdepth PRIVATE opencv_tstdepth tstdepth_ts)
  target_include_directories(opencv_perf_tstdepth PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/perf)
  tstdepth_configure_test_target(opencv_perf_tstdepth "${baseline_isa}" "${tstdepth_dispatch}")
  # A smoke run so a broken perf binary is caught by ctest; timings are read from the binary itself.
  add_test(NAME opencv_perf_tstdepth_smoke
           COMMAND opencv_perf_tstdepth --perf_min_samples=1 --perf_time_limit=0.01 --perf_warmup=0)
endif()

if(TSTDEPTH_BUILD_SAMPLES)
  file(GLOB sample_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/samples/*.cpp)
  foreach(sample ${sample_sources})
    get_filename_component(sample_name ${sample} NAME_WE)
    add_executable(${sample_name} ${sample})
    target_link_libraries(${sample_name} PRIVATE opencv_tstdepth)
  endforeach()
endif()

# The Python module `tstdepth` (pybind11; doc/python.md), built into ${CMAKE_BINARY_DIR}/python/.
# Debian's interpreter: a python3 earlier on PATH (pyenv) may be another build with other headers.
set(PYTHON_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python the bindings are built for")
find_package(pybind11 CONFIG QUIET)
option(TSTDEPTH_BUILD_PYTHON "Build the Python bindings (needs pybind11-dev)" ${pybind11_FOUND})
if(NOT pybind11_FOUND)
  message(STATUS "pybind11 not found (Debian: apt-get install pybind11-dev): the Python module tstdepth is not built")
elseif(TSTDEPTH_BUILD_PYTHON)
  file(GLOB python_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/python/*.cpp)
  pybind11_add_module(tstdepth_python ${python_sources})
  target_link_libraries(tstdepth_python PRIVATE opencv_tstdepth)
  target_compile_options(tstdepth_python PRIVATE -Wall -Wextra)
  set_target_properties(tstdepth_python PROPERTIES OUTPUT_NAME tstdepth
                        LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
  if(TSTDEPTH_BUILD_TESTS)
    # Exits with "No module named pytest" (reported as skipped) where python3-pytest is missing.
    add_test(NAME python_bindings
             COMMAND ${PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/test/python
             WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(python_bindings PROPERTIES
      ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;TSTDEPTH_BUILD_DIR=${CMAKE_BINARY_DIR};PYTHONDONTWRITEBYTECODE=1"
      SKIP_REGULAR_EXPRESSION "No module named pytest")
  endif()
endif()
