# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#
# A C++ application that uses an installed cv::tstdepth, as a user's project would:
#   cmake -S samples/downstream_cpp -B build-app -DCMAKE_PREFIX_PATH=<install prefix>
#   cmake --build build-app && build-app/depth_of_image <image>
cmake_minimum_required(VERSION 3.16)
project(tstdepth_downstream LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(tstdepth 0.1 REQUIRED)
add_executable(depth_of_image depth_of_image.cpp)
target_link_libraries(depth_of_image PRIVATE tstdepth::opencv_tstdepth)
# The installed package's bundled model, as the default of --model.
target_compile_definitions(depth_of_image PRIVATE TSTDEPTH_MODELS_DIR="${tstdepth_MODELS_DIR}")
