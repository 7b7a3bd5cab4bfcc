#!/usr/bin/env bash
# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#
# Times cv::tstdepth against ONNX Runtime, PyTorch (eager, TorchScript) and plain cv::dnn on the
# same TST / TST-S weights, interleaved in one run; prints the table and writes
# BUILD/peers/{peers.md,peers.json,peers_fps.png,complexity.txt}. After `bash scripts/demo.sh`:
#   bash perf/compare_peers.sh                     # all engines, the paper's four sizes
#   BUILD=build-perf bash perf/compare_peers.sh --rounds 5 --sizes 480x640
# Extra arguments go to perf/compare_peers.py (--help lists them).
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${BUILD:-build}
if [ ! -x "$BUILD/bin/tstdepth_bench" ]; then
  cmake --build "$BUILD" -j"$(nproc)" --target tstdepth_bench tstdepth_info
fi
exec /usr/bin/python3 perf/compare_peers.py --build "$BUILD" "$@"
