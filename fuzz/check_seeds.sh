#!/usr/bin/env bash
# Every seed of fuzz/corpus/layer_params/ must build a valid layer that reaches the end of
# forward(): a seed that stops at a check (a corpus encoding bug) would leave that layer's
# arithmetic unfuzzed. fuzz/make_seeds.py writes the seeds.
#   bash fuzz/check_seeds.sh BUILD_DIR
set -euo pipefail
build=$1
repo=$(cd "$(dirname "$0")/.." && pwd)
bad=0
for seed in "$repo"/fuzz/corpus/layer_params/*; do
  trace=$(TSTDEPTH_FUZZ_TRACE=1 ASAN_OPTIONS=detect_leaks=0 "$build/bin/fuzz_layer_params" "$seed" 2>&1 |
          grep '^fuzz_layer_params: ' | head -n 1)
  if [[ "$trace" == *"reached the end of forward"* ]]; then
    echo "ok   $(basename "$seed"): ${trace#fuzz_layer_params: }"
  else
    echo "FAIL $(basename "$seed"): ${trace:-no trace}"; bad=1
  fi
done
exit $bad
