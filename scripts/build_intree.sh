#!/usr/bin/env bash
# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#
# The in-tree build (doc/platforms.md): OpenCV 4.6.0 from Debian's source package, built with
# this repository's modules/ as OPENCV_EXTRA_MODULES_PATH, so that opencv_tstdepth,
# opencv_test_tstdepth and opencv_perf_tstdepth are made by OpenCV's own CMake and linked with
# OpenCV's real opencv_ts; then both test binaries run.
#   bash scripts/build_intree.sh [WORK_DIR]        (default: build-intree)
# Needs apt's deb-src entry for bookworm main (added here if missing) and ~2 GB of disk. OpenCV
# is built with Debian's system libraries only: the +dfsg tarball has no 3rdparty/ and nothing
# may be downloaded.
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
source "$repo/scripts/apt_missing.sh"  # SUDO, apt_install_missing
work=$(mkdir -p "${1:-$repo/build-intree}" && cd "${1:-$repo/build-intree}" && pwd)
export DEBIAN_FRONTEND=noninteractive

# 1. OpenCV's source (Debian's 4.6.0+dfsg, the version the standalone build links) and the
#    libraries its dnn module needs to build.
if [ ! -d "$work/opencv-4.6.0" ]; then
  if ! apt-get source --download-only --print-uris opencv >/dev/null 2>&1; then
    $SUDO tee /etc/apt/sources.list.d/tstdepth-opencv-src.sources >/dev/null <<'EOF'
Types: deb-src
URIs: http://deb.debian.org/debian
Suites: bookworm
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg
EOF
    $SUDO apt-get update -qq
  fi
  (cd "$work" && apt-get source --download-only -qq opencv && tar xJf opencv_4.6.0+dfsg.orig.tar.xz)
fi
apt_install_missing libprotobuf-dev protobuf-compiler

# 2. Configure: only the modules tstdepth needs (highgui and videoio come with ts), C++17, no
#    optional backend that would look for a bundled 3rdparty/ library.
cmake -S "$work/opencv-4.6.0" -B "$work/build" -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_STANDARD=17 \
  -DBUILD_LIST=core,imgproc,imgcodecs,dnn,ts,tstdepth -DOPENCV_EXTRA_MODULES_PATH="$repo/modules" \
  -DWITH_EIGEN=ON -DBUILD_TESTS=ON -DBUILD_PERF_TESTS=ON -DBUILD_EXAMPLES=OFF -DBUILD_DOCS=OFF \
  -DBUILD_PROTOBUF=OFF -DPROTOBUF_UPDATE_FILES=ON -DWITH_PROTOBUF=ON \
  -DBUILD_ZLIB=OFF -DBUILD_PNG=OFF -DBUILD_JPEG=OFF -DBUILD_TIFF=OFF -DBUILD_WEBP=OFF -DBUILD_OPENJPEG=OFF \
  -DWITH_OPENJPEG=OFF -DWITH_JASPER=OFF -DWITH_OPENEXR=OFF -DWITH_IPP=OFF -DWITH_ADE=OFF -DWITH_ITT=OFF \
  -DWITH_LAPACK=OFF -DWITH_OPENCL=OFF -DWITH_GTK=OFF -DWITH_QT=OFF -DWITH_FFMPEG=OFF -DWITH_GSTREAMER=OFF \
  -DWITH_V4L=OFF -DWITH_QUIRC=OFF -DWITH_VTK=OFF -DWITH_1394=OFF -DWITH_VA=OFF -DBUILD_JAVA=OFF \
  -DBUILD_opencv_python3=OFF -DBUILD_opencv_python2=OFF -DOPENCV_DOWNLOAD_TRIES_LIST= >"$work/configure.log"

# 3. Build the module's binaries (and what they link), not every module's tests.
cmake --build "$work/build" -j"$(nproc)" --target opencv_test_tstdepth opencv_perf_tstdepth

# 4. Run them with OpenCV's ts: the unit tests (but the round trip, whose fixtures the standalone
#    ctest run makes with PyTorch) and one short perf pass.
#    OpenCV's ts looks for a module's data in $OPENCV_TEST_DATA_PATH/<module>/ (opencv_extra's
#    layout): a link to test/data stands in for it.
mkdir -p "$work/testdata"
ln -sfn "$repo/test/data" "$work/testdata/tstdepth"
export OPENCV_TEST_DATA_PATH="$work/testdata"
"$work/build/bin/opencv_test_tstdepth" --gtest_filter='-TstRoundtrip.*'
#    The kernels and layers again with the AVX-512 kernels off: the universal-intrinsics kernels
#    then run OpenCV's dispatched AVX2 build (its baseline here is SSE3), which the test prints.
TSTDEPTH_DISABLE_AVX512=1 "$work/build/bin/opencv_test_tstdepth" \
  --gtest_filter='*Kernels_*:*InvertedResidual*:*SelectiveFeatureFusion*:*DepthHead*'
"$work/build/bin/opencv_perf_tstdepth" --perf_min_samples=1 --perf_time_limit=0.01 --perf_force_samples=1 \
  --gtest_filter='TstKernel_*:TstModel_Size_network_forward.*/0'
echo "build_intree: opencv_test_tstdepth and opencv_perf_tstdepth, built in-tree with OpenCV's ts, passed"
