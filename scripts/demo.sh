#!/usr/bin/env bash
# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#
# The README's first command: install (Debian 12), build, and estimate the depth of a bundled
# image with the bundled default TST model.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
mkdir -p out
build/bin/tstdepth_estimate --model=models/tst.onnx --input=samples/data/nyu_119.png \
    --output=out/nyu_119_depth.png --color=out/nyu_119_depth_color.png
echo "demo: depth (16-bit PNG, millimetres) in out/nyu_119_depth.png, colorized in out/nyu_119_depth_color.png"
