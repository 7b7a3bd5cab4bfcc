#!/usr/bin/env bash
# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#
# Every seed of test/fuzz/corpus/layer_params/ must build a valid layer that reaches the end of
# forward(), and every seed of the file readers' corpora must be accepted by its reader: a seed
# that stops at a check (a corpus encoding bug) would leave what follows the check unfuzzed.
# test/fuzz/make_seeds.py writes the seeds.
#   bash test/fuzz/check_seeds.sh BUILD_DIR
set -euo pipefail
build=$1
repo=$(cd "$(dirname "$0")/../.." && pwd)
bad=0
for seed in "$repo"/test/fuzz/corpus/layer_params/*; do
  trace=$(TSTDEPTH_FUZZ_TRACE=1 ASAN_OPTIONS=detect_leaks=0 "$build/bin/fuzz_layer_params" "$seed" 2>&1 |
          grep '^fuzz_layer_params: ' | head -n 1)
  if [[ "$trace" == *"reached the end of forward"* ]]; then
    echo "ok   $(basename "$seed"): ${trace#fuzz_layer_params: }"
  else
    echo "FAIL $(basename "$seed"): ${trace:-no trace}"; bad=1
  fi
done
for t in camera_file npy_file kitti_files dataset_list nyu_raw_pgm nyu_mat ac3d_model sgi_image; do
  [ -x "$build/bin/fuzz_$t" ] || { echo "skip $t (not built: no OpenCV hdf module)"; continue; }
  for seed in "$repo"/test/fuzz/corpus/$t/*; do
    trace=$(TSTDEPTH_FUZZ_TRACE=1 ASAN_OPTIONS=detect_leaks=0 "$build/bin/fuzz_$t" "$seed" 2>&1 |
            grep "^fuzz_$t: " | head -n 1)
    if [[ "$trace" == "fuzz_$t: accepted" ]]; then
      echo "ok   $t/$(basename "$seed")"
    else
      echo "FAIL $t/$(basename "$seed"): ${trace:-no trace}"; bad=1
    fi
  done
done
exit $bad
