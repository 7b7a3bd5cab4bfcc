# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#
# Cross-compiling for 64-bit ARM with Debian's cross compiler (crossbuild-essential-arm64) against
# a sysroot of Debian's arm64 packages (scripts/build_arm64.sh unpacks one; nothing arm64 is
# installed on the host). The tests run under qemu-user: ctest calls CMAKE_CROSSCOMPILING_EMULATOR.
#   cmake -S . -B build-arm64 -DCMAKE_TOOLCHAIN_FILE=cmake/toolchains/aarch64-linux-gnu.cmake \
#         -DTSTDEPTH_ARM64_SYSROOT=<sysroot>
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)

# try_compile projects see the variable too
list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES TSTDEPTH_ARM64_SYSROOT)
if(NOT TSTDEPTH_ARM64_SYSROOT)
  message(FATAL_ERROR "set -DTSTDEPTH_ARM64_SYSROOT=<dir> (scripts/build_arm64.sh makes one)")
endif()
set(CMAKE_SYSROOT ${TSTDEPTH_ARM64_SYSROOT})
set(CMAKE_FIND_ROOT_PATH ${TSTDEPTH_ARM64_SYSROOT})
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
# Debian's arm64 OpenCV packages, read through a small config of their own (cmake/arm64/): the
# full OpenCVConfig.cmake lists every contrib module, whose libraries the sysroot leaves out.
set(OpenCV_DIR ${CMAKE_CURRENT_LIST_DIR}/../arm64)
# The shared libraries' own dependencies, found at link time inside the sysroot.
set(CMAKE_EXE_LINKER_FLAGS_INIT "-Wl,-rpath-link,${TSTDEPTH_ARM64_SYSROOT}/usr/lib/aarch64-linux-gnu")
set(CMAKE_SHARED_LINKER_FLAGS_INIT "-Wl,-rpath-link,${TSTDEPTH_ARM64_SYSROOT}/usr/lib/aarch64-linux-gnu")
find_program(TSTDEPTH_QEMU_AARCH64 NAMES qemu-aarch64-static qemu-aarch64 REQUIRED)
set(CMAKE_CROSSCOMPILING_EMULATOR ${TSTDEPTH_QEMU_AARCH64};-L;${TSTDEPTH_ARM64_SYSROOT})
