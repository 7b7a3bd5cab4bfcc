# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#
# libFuzzer targets (doc/reliability.md). Configured by the top-level TSTDEPTH_FUZZ=ON:
#   cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
#         -DTSTDEPTH_FUZZ=ON -DTSTDEPTH_BUILD_TESTS=OFF -DTSTDEPTH_BUILD_SAMPLES=OFF -DTSTDEPTH_BUILD_SYNTH=OFF
#   cmake --build build-fuzz -j2 && bash test/fuzz/run.sh build-fuzz 30      # 30 s per target
foreach(target fuzz_model_loading fuzz_layer_params fuzz_camera_file fuzz_npy_file fuzz_kitti_files
               fuzz_dataset_list fuzz_nyu_raw_pgm)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE opencv_tstdepth)
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/modules/tstdepth/src)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
# tstdepth_synth's street-world readers (TORCS's AC3D models and SGI textures): only OpenCV's core.
foreach(target fuzz_ac3d_model fuzz_sgi_image)
  string(REPLACE "fuzz_" "" _reader ${target})
  string(REPLACE "_model" "_reader" _reader ${_reader})
  add_executable(${target} ${target}.cpp ${PROJECT_SOURCE_DIR}/tools/synth/${_reader}.cpp)
  target_link_libraries(${target} PRIVATE opencv_core)
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/tools/synth ${OpenCV_INCLUDE_DIRS})
  target_compile_features(${target} PRIVATE cxx_std_17)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
# NYU's labeled .mat needs OpenCV's hdf module, as the reader does.
if(OpenCV_hdf_FOUND)
  add_executable(fuzz_nyu_mat fuzz_nyu_mat.cpp)
  target_link_libraries(fuzz_nyu_mat PRIVATE opencv_tstdepth opencv_hdf)
  target_compile_options(fuzz_nyu_mat PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_nyu_mat PRIVATE -fsanitize=fuzzer)
endif()
