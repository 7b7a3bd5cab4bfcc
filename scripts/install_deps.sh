#!/usr/bin/env bash
# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#
# Installs everything cv::tstdepth needs on Debian 12 (bookworm) from Debian's own packages:
# the C++ toolchain and libraries, the Python tooling that defines and exports the model
# (python3-torch, python3-onnx: PyPI is not needed), and Node.js for the ONNX Runtime peer check.
set -euo pipefail
cd "$(dirname "$0")/.."
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive

packages=(
  build-essential cmake pkg-config git
  libopencv-dev libopencv-contrib-dev libeigen3-dev libgtest-dev
  libopenblas0-pthread
  python3 python3-numpy python3-torch python3-onnx python3-opencv python3-h5py
  pybind11-dev python3-pytest  # the Python module tstdepth and its tests (doc/python.md)
  # Reliability (doc/reliability.md): clang + compiler-rt for the libFuzzer targets.
  clang libclang-rt-14-dev
  # The C++ style check (.clang-format, ctest format_check).
  clang-format
  # The synthetic RGB-D generator (tools/synth): real furniture models, mesh loading, headless
  # OpenGL on Mesa's llvmpipe through EGL.
  sweethome3d-furniture sweethome3d blender-data libassimp-dev libzip-dev
  # ... its real photographs (posters, prints) and photo-derived floor / wall / ceiling textures.
  lomiri-wallpapers-16.04 lomiri-wallpapers-20.04 mate-backgrounds ufoai-textures
  # ... and its street world (--world=street): the TORCS race tracks and cars.
  torcs-data
  libegl-dev libopengl-dev libgl-dev libegl-mesa0 libgl1-mesa-dri
)
# Node.js runs ONNX Runtime (npm onnxruntime-node) for the standard-op export check; keep a newer
# node if the machine already has one.
if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
  packages+=(nodejs npm)
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
echo "install_deps: all packages present"

# ONNX Runtime for Node.js (the peer engine the standard-op export is checked against). Its CPU
# library ships inside the npm package; the postinstall download is skipped on purpose.
if command -v npm >/dev/null 2>&1 && [ ! -d tools/ort/node_modules/onnxruntime-node ]; then
  (cd tools/ort && ONNXRUNTIME_NODE_INSTALL=skip npm ci --no-audit --no-fund --loglevel=error) \
    || echo "install_deps: npm could not install onnxruntime-node; the ONNX Runtime check will be skipped"
fi
