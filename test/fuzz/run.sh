#!/usr/bin/env bash
# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#
# Runs each libFuzzer target for SECONDS (one in-process job, i.e. -jobs=1) on a scratch copy of
# its committed seed corpus
# (test/fuzz/corpus/<target>/), one at a time, at nice 10. Fails on any finding
# (crash-*, leak-*, timeout-*, oom-* files are left in the scratch folder, printed below).
#   bash test/fuzz/run.sh BUILD_DIR SECONDS [target...]
set -euo pipefail
build=$1; seconds=$2; shift 2
targets=("$@"); [ ${#targets[@]} -gt 0 ] ||
  targets=(model_loading layer_params camera_file npy_file kitti_files dataset_list nyu_raw_pgm nyu_mat ac3d_model
           sgi_image)
repo=$(cd "$(dirname "$0")/../.." && pwd)
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1}
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$repo/test/fuzz/lsan.supp}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
for t in "${targets[@]}"; do
  [ -x "$repo/$build/bin/fuzz_$t" ] || { echo "fuzz_$t: not built (fuzz_nyu_mat needs OpenCV's hdf module), skipped"; continue; }
  work=$(mktemp -d "/tmp/tstdepth_fuzz_${t}.XXXXXX")
  cp -r "$repo/test/fuzz/corpus/$t" "$work/corpus"
  echo "fuzz_$t: ${seconds} s, corpus $(ls "$work/corpus" | wc -l) files, artifacts in $work"
  rc=0
  (cd "$work" && nice -n 10 "$repo/$build/bin/fuzz_$t" -max_total_time="$seconds" \
      -rss_limit_mb=2048 -timeout=10 -max_len=65536 -print_final_stats=1 -artifact_prefix="$work/" \
      corpus > "$work/fuzz.log" 2>&1) || rc=$?
  # The INITED / DONE lines carry the coverage (cov: edges, ft: features), stat:: the executions.
  grep -vE '# Uses:|dictionary' "$work/fuzz.log" |
    grep -E '^INFO: (Seed|Loaded)|^#[0-9]+[[:space:]]+(INITED|DONE)|^stat::|ERROR|SUMMARY|==[0-9]+==|^ +#[0-9]+ ' |
    tail -n 60 || true
  echo "fuzz_$t: exit $rc, final corpus $(ls "$work/corpus" | wc -l) files"
  if [ $rc -ne 0 ] || ls "$work" | grep -qE '^(crash|leak|timeout|oom|slow-unit)-'; then
    echo "fuzz_$t: FINDINGS in $work"; exit 1
  fi
  rm -rf "$work"
done
