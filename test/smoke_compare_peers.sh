#!/usr/bin/env bash
# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#
# ctest's check that perf/compare_peers.py still runs end to end (export, every cv::tstdepth
# engine, ONNX Runtime where installed, table, JSON, plot): TST-S at one tiny size, one round.
# Timings are not checked; this is not a benchmark.
#   test/smoke_compare_peers.sh BUILD_DIR
set -euo pipefail
build=$1
out=$build/peers_smoke
rm -rf "$out"
/usr/bin/python3 "$(dirname "$0")/../perf/compare_peers.py" --build "$build" --out "$out" --variants TST-S \
  --sizes 64x96 --rounds 1 --iters 1 --gap-ms 0 --engines tstdepth,tstdepth_fwd,tstdepth_fwd_bf16,ort,ort_qdq
for f in peers.md peers.json peers_fps.png complexity.txt; do
  [ -s "$out/$f" ] || { echo "compare_peers wrote no $out/$f"; exit 1; }
done
expect_row() { grep -q "^| $1 | [0-9.]* ms" "$out/peers.md" || { echo "no '$1' row in $out/peers.md"; cat "$out/peers.md"; exit 1; }; }
expect_row "cv::tstdepth estimate()"
expect_row "cv::tstdepth forward"
if grep -q avx512_bf16 /proc/cpuinfo; then expect_row "cv::tstdepth forward, BF16"; fi
if [ -d "$(dirname "$0")/../tools/ort/node_modules/onnxruntime-node" ] && command -v node > /dev/null; then
  expect_row "ONNX Runtime 1.31"
  expect_row "ONNX Runtime 1.31, INT8 (static QDQ)"
  grep -q "^| cv::tstdepth forward | [0-9.]* ms ([0-9]*) [0-9.]*x |" "$out/peers.md" || { echo "no ratio to ONNX Runtime"; exit 1; }
fi
echo "compare_peers smoke: ok"
