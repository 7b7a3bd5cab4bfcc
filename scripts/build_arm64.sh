#!/usr/bin/env bash
# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#
# The ARM64 build (doc/platforms.md): cross-compiles the module, its tests and samples with Debian's
# aarch64 cross compiler against Debian 12's own arm64 OpenCV, and runs them under qemu-user.
#   bash scripts/build_arm64.sh [BUILD_DIR]        (default: build-arm64)
# Debian's arm64 libopencv-dev cannot be installed beside the amd64 one (the two conflict through
# their dependencies), so the arm64 packages are only downloaded and unpacked into
# a sysroot, $TSTDEPTH_ARM64_SYSROOT or ~/.cache/tstdepth/arm64-sysroot (~170 MB of packages,
# kept for the next run; outside the source and build trees, which CMake's exports may not
# point into); the host installs nothing but
# the cross compiler and qemu. The unit tests print which kernels ran ("[ KERNELS  ]").
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
source "$repo/scripts/apt_missing.sh"  # SUDO, apt_install_missing
out=$(mkdir -p "${1:-$repo/build-arm64}" && cd "${1:-$repo/build-arm64}" && pwd)
export DEBIAN_FRONTEND=noninteractive

# 1. The cross compiler and qemu (amd64 packages), and apt's arm64 package lists.
if ! dpkg --print-foreign-architectures | grep -qx arm64; then $SUDO dpkg --add-architecture arm64; fi
if ! apt-cache show libopencv-core406:arm64 >/dev/null 2>&1; then $SUDO apt-get update -qq; fi
apt_install_missing crossbuild-essential-arm64 qemu-user-static

# 2. The sysroot: the OpenCV modules the project links, GoogleTest and Eigen, with every
#    dependency, unpacked (not installed).
sysroot=${TSTDEPTH_ARM64_SYSROOT:-${XDG_CACHE_HOME:-$HOME/.cache}/tstdepth/arm64-sysroot}
debs=$sysroot.debs
roots=(libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev libopencv-dnn-dev
       libopencv-videoio-dev libgtest-dev libstdc++-12-dev)
if [ ! -f "$sysroot/.complete" ]; then
  rm -rf "$sysroot" "$debs"
  mkdir -p "$sysroot" "$debs"
  mapfile -t pkgs < <(apt-cache depends --recurse --no-recommends --no-suggests --no-conflicts --no-breaks \
                        --no-replaces --no-enhances "${roots[@]/%/:arm64}" |
                      grep -E '^[a-z0-9].*:arm64$' | sort -u)
  echo "build_arm64: downloading ${#pkgs[@]} arm64 packages into $debs"
  (cd "$debs" && apt-get download -qq "${pkgs[@]}" libeigen3-dev)
  for deb in "$debs"/*.deb; do dpkg-deb -x "$deb" "$sysroot"; done
  # update-alternatives does not run for unpacked packages: point BLAS / LAPACK at the reference
  # implementations, as a fresh install would.
  libdir=$sysroot/usr/lib/aarch64-linux-gnu
  ln -sf blas/libblas.so.3 "$libdir/libblas.so.3"
  ln -sf lapack/liblapack.so.3 "$libdir/liblapack.so.3"
  touch "$sysroot/.complete"
fi

# 3. Configure and build (no synthetic generator: it needs EGL; no Python module).
cmake -S "$repo" -B "$out" -DCMAKE_BUILD_TYPE=Release \
      -DCMAKE_TOOLCHAIN_FILE="$repo/cmake/toolchains/aarch64-linux-gnu.cmake" -DTSTDEPTH_ARM64_SYSROOT="$sysroot" \
      -DTSTDEPTH_BUILD_SYNTH=OFF -DTSTDEPTH_BUILD_PYTHON=OFF
cmake --build "$out" -j"$(nproc)"

# 4. Run under qemu: the unit tests (the memory-growth test, 5 minutes under emulation, runs in
#    the native suite), the layers and kernels again on the universal-intrinsics GEMM, the perf
#    binary once, and the depth of the bundled image end to end.
run() { qemu-aarch64-static -L "$sysroot" "$@"; }
run "$out/bin/opencv_test_tstdepth" --gtest_filter='-TstRoundtrip.*:Reliability_Memory.*'
TSTDEPTH_GEMM=universal run "$out/bin/opencv_test_tstdepth" \
  --gtest_filter='*Kernels_*:*InvertedResidual*:*SelectiveFeatureFusion*:*DepthHead*:*UniversalIntrinsics*'
run "$out/bin/opencv_perf_tstdepth" --perf_min_samples=1 --perf_time_limit=0.01 --perf_warmup=0 \
  --gtest_filter='TstKernel_*:TstModel_Size_network_forward.*/0' >/dev/null
mkdir -p "$out/demo"
run "$out/bin/tstdepth_estimate" --model="$repo/models/tst.onnx" --input="$repo/samples/data/nyu_119.png" \
  --output="$out/demo/nyu_119_depth.png"
echo "build_arm64: the ARM64 build passed its tests under qemu; depth of the bundled image in $out/demo/"
