# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#
# tstdepth_synth: synthetic NYU-like RGB-D generator (Sweet Home 3D furniture, headless OpenGL via EGL).
# Build deps (Debian 12): libegl-dev libopengl-dev libgl-dev libassimp-dev libzip-dev (+ libopencv-dev,
# libgtest-dev). Runtime: libegl-mesa0 libgl1-mesa-dri, assets: sweethome3d-furniture, sweethome3d,
# blender-data (optional window HDRIs).
set(_synth_missing "")
find_package(OpenGL QUIET COMPONENTS OpenGL EGL)
if(NOT TARGET OpenGL::OpenGL OR NOT TARGET OpenGL::EGL)
  list(APPEND _synth_missing "OpenGL/EGL (libegl-dev libopengl-dev libgl-dev)")
endif()
find_package(assimp CONFIG QUIET)
if(NOT TARGET assimp::assimp)
  list(APPEND _synth_missing "assimp (libassimp-dev)")
endif()
# Not libzip's CMake config: on Debian it references /usr/bin/zipcmp (package zipcmp) and fails.
find_path(SYNTH_LIBZIP_INCLUDE_DIR zip.h)
find_library(SYNTH_LIBZIP_LIBRARY NAMES zip)
if(NOT SYNTH_LIBZIP_INCLUDE_DIR OR NOT SYNTH_LIBZIP_LIBRARY)
  list(APPEND _synth_missing "libzip (libzip-dev)")
endif()
if(NOT OpenCV_FOUND)
  find_package(OpenCV 4 QUIET COMPONENTS core imgproc imgcodecs)
endif()
if(NOT OpenCV_FOUND)
  list(APPEND _synth_missing "OpenCV (libopencv-dev)")
endif()
if(_synth_missing)
  string(REPLACE ";" ", " _synth_missing "${_synth_missing}")
  message(STATUS "tstdepth_synth: NOT built, missing ${_synth_missing}. "
                 "Install: apt-get install libegl-dev libopengl-dev libgl-dev libassimp-dev libzip-dev")
  return()
endif()

if(NOT TARGET Threads::Threads)
  find_package(Threads REQUIRED)
endif()
add_library(tstdepth_synth_core STATIC
  catalog.cpp model_loader.cpp asset_library.cpp scene_geometry.cpp room_types.cpp room_builder.cpp room_shell.cpp
  room_recipes.cpp room_decoration.cpp room_lighting.cpp camera_sampling.cpp renderer.cpp generator.cpp
  frame_output.cpp frame_loop.cpp ac3d_reader.cpp sgi_image.cpp street_world.cpp street_generator.cpp
  synth.hpp scene_geometry.hpp room_types.hpp room_builder.hpp frame_output.hpp frame_loop.hpp ac3d_reader.hpp sgi_image.hpp
  street_world.hpp)
# json_writer.hpp: the JSON writer the module's CLIs use too
target_include_directories(tstdepth_synth_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/modules/tstdepth/samples
                           ${OpenCV_INCLUDE_DIRS} ${SYNTH_LIBZIP_INCLUDE_DIR})
target_link_libraries(tstdepth_synth_core PUBLIC opencv_core opencv_imgproc opencv_imgcodecs
  OpenGL::OpenGL OpenGL::EGL assimp::assimp ${SYNTH_LIBZIP_LIBRARY} Threads::Threads)
target_compile_features(tstdepth_synth_core PUBLIC cxx_std_17)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(tstdepth_synth_core PRIVATE -Wall -Wextra -Wno-unused-parameter)
endif()

add_executable(tstdepth_synth main.cpp)
target_link_libraries(tstdepth_synth PRIVATE tstdepth_synth_core)

if(NOT TARGET GTest::gtest_main)
  find_package(GTest QUIET)
endif()
if(TARGET GTest::gtest_main)
  add_executable(tstdepth_synth_test test_synth.cpp test_street.cpp)
  target_link_libraries(tstdepth_synth_test PRIVATE tstdepth_synth_core GTest::gtest_main)
  target_compile_definitions(tstdepth_synth_test PRIVATE TSTDEPTH_SYNTH_BIN="$<TARGET_FILE:tstdepth_synth>")
  add_dependencies(tstdepth_synth_test tstdepth_synth)
  add_test(NAME tstdepth_synth_test COMMAND tstdepth_synth_test)
  set_tests_properties(tstdepth_synth_test PROPERTIES TIMEOUT 600
    ENVIRONMENT "LP_NUM_THREADS=2;LIBGL_ALWAYS_SOFTWARE=1;OPENCV_IO_ENABLE_OPENEXR=1")
else()
  message(STATUS "tstdepth_synth_test: NOT built, GoogleTest missing (libgtest-dev)")
endif()
