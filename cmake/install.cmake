# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#
# `cmake --install BUILD --prefix P`: the headers (P/include/opencv4/opencv2/, beside OpenCV's own),
# the library, the command-line tools, the bundled models (P/share/tstdepth/models), the Python
# module where it is built, a CMake package (find_package(tstdepth)) and a pkg-config file.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set(TSTDEPTH_INSTALL_MODELSDIR ${CMAKE_INSTALL_DATADIR}/tstdepth/models)
set(TSTDEPTH_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/tstdepth)
set_target_properties(opencv_tstdepth PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
# Installed tools find the installed library (the targets exist already, so the property is set on
# each: CMAKE_INSTALL_RPATH only reaches targets created after it).
set(TSTDEPTH_TOOLS_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

target_include_directories(opencv_tstdepth PUBLIC $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/opencv4>)
install(TARGETS opencv_tstdepth EXPORT tstdepthTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/modules/tstdepth/include/opencv2
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/opencv4)
install(EXPORT tstdepthTargets NAMESPACE tstdepth:: DESTINATION ${TSTDEPTH_INSTALL_CMAKEDIR})

foreach(tool tstdepth_estimate tstdepth_eval tstdepth_info tstdepth_profile tstdepth_soak)
  if(TARGET ${tool})
    set_target_properties(${tool} PROPERTIES INSTALL_RPATH "${TSTDEPTH_TOOLS_RPATH}")
    install(TARGETS ${tool} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endif()
endforeach()
install(FILES ${PROJECT_SOURCE_DIR}/models/tst.onnx ${PROJECT_SOURCE_DIR}/models/tst-s.onnx
              ${PROJECT_SOURCE_DIR}/models/tst_standard_480x640.onnx ${PROJECT_SOURCE_DIR}/models/tst-s_standard_480x640.onnx
              ${PROJECT_SOURCE_DIR}/models/tst_kitti.onnx ${PROJECT_SOURCE_DIR}/models/tst_kitti_standard_384x1280.onnx
              ${PROJECT_SOURCE_DIR}/models/tst-s_kitti.onnx ${PROJECT_SOURCE_DIR}/models/tst-s_kitti_standard_192x640.onnx
        DESTINATION ${TSTDEPTH_INSTALL_MODELSDIR})
if(TARGET tstdepth_python)
  # Debian's layout for a system Python: P/lib/python3/dist-packages.
  set_target_properties(tstdepth_python PROPERTIES INSTALL_RPATH "$ORIGIN/../..")
  install(TARGETS tstdepth_python LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/python3/dist-packages)
endif()

configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/tstdepthConfig.cmake.in
  ${CMAKE_BINARY_DIR}/tstdepthConfig.cmake INSTALL_DESTINATION ${TSTDEPTH_INSTALL_CMAKEDIR}
  PATH_VARS TSTDEPTH_INSTALL_MODELSDIR)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/tstdepthConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/tstdepthConfig.cmake ${CMAKE_BINARY_DIR}/tstdepthConfigVersion.cmake
        DESTINATION ${TSTDEPTH_INSTALL_CMAKEDIR})
# The .pc file names its prefix relative to itself, so `--prefix` at install time is honoured.
file(RELATIVE_PATH TSTDEPTH_PC_PREFIX "/p/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/p")
configure_file(${PROJECT_SOURCE_DIR}/cmake/tstdepth.pc.in ${CMAKE_BINARY_DIR}/tstdepth.pc @ONLY)
install(FILES ${CMAKE_BINARY_DIR}/tstdepth.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
