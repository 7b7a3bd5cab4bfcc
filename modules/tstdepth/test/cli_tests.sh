#!/usr/bin/env bash
# The sample binaries as a user runs them: success writes what --help promises, and every bad
# input is a message on stderr plus a non-zero exit (never a crash: exit codes >= 128 fail).
#   cli_tests.sh BIN_DIR REPO_DIR
set -u
bin=$1; repo=$2
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
model=$repo/models/tst.onnx
image=$repo/data/demo/nyu_119.png
failures=0; passed=0

expect() {  # expect NAME WANT_RC STDERR_FRAGMENT -- command...
  local name=$1 want=$2 fragment=$3; shift 4
  "$@" >"$tmp/out" 2>"$tmp/err"; local rc=$?
  if { [ "$want" = 0 ] && [ $rc -ne 0 ]; } || { [ "$want" != 0 ] && { [ $rc -eq 0 ] || [ $rc -ge 128 ]; }; } ||
     ! grep -q -- "$fragment" "$tmp/out" "$tmp/err"; then
    echo "FAIL $name: exit $rc (wanted $want), output:"; cat "$tmp/out" "$tmp/err"; failures=$((failures+1))
  else
    echo "ok   $name"; passed=$((passed+1))
  fi
}

expect estimate_help 0 "Usage" -- "$bin/tstdepth_estimate" --help
expect estimate_writes_depth 0 "depth (16-bit PNG" -- "$bin/tstdepth_estimate" --model="$model" --input="$image" \
  --output="$tmp/d.png" --color="$tmp/c.png" --size=240x320
/usr/bin/python3 - "$tmp/d.png" "$tmp/c.png" "$image" <<'PY' && passed=$((passed+1)) || { echo "FAIL outputs"; failures=$((failures+1)); }
import sys, cv2
d = cv2.imread(sys.argv[1], cv2.IMREAD_UNCHANGED); c = cv2.imread(sys.argv[2]); i = cv2.imread(sys.argv[3])
assert d.dtype.name == "uint16" and d.shape == i.shape[:2], (d.dtype, d.shape)
assert c.shape == i.shape, c.shape
assert 0 < d.min() and d.max() <= 10000, (d.min(), d.max())   # millimetres of a 10 m model
print("ok   outputs: 16-bit depth and colour at the input size")
PY
expect estimate_ply 0 "point cloud" -- "$bin/tstdepth_estimate" --model="$model" --input="$image" \
  --output="$tmp/d2.png" --ply="$tmp/p.ply" --fx=518.86 --fy=519.47 --size=240x320
expect estimate_folder 0 "wrote 1 depth maps" -- "$bin/tstdepth_estimate" --model="$model" \
  --input="$repo/data/demo" --output="$tmp/folder" --size=240x320
expect estimate_no_args 2 "model" -- "$bin/tstdepth_estimate"
expect estimate_missing_model 1 "does not exist" -- "$bin/tstdepth_estimate" --model="$tmp/none.onnx" --input="$image" --output="$tmp/x.png"
expect estimate_model_is_dir 1 "not a regular file" -- "$bin/tstdepth_estimate" --model="$tmp" --input="$image" --output="$tmp/x.png"
head -c 1000 "$model" > "$tmp/truncated.onnx"
expect estimate_truncated_model 1 "not a valid ONNX model" -- "$bin/tstdepth_estimate" --model="$tmp/truncated.onnx" --input="$image" --output="$tmp/x.png"
expect estimate_missing_image 1 "cannot" -- "$bin/tstdepth_estimate" --model="$model" --input="$tmp/none.png" --output="$tmp/x.png"
expect estimate_unwritable_output 1 "cannot write" -- "$bin/tstdepth_estimate" --model="$model" --input="$image" --output=/nonexistent/dir/d.png --size=240x320
expect estimate_bad_size 1 "size" -- "$bin/tstdepth_estimate" --model="$model" --input="$image" --output="$tmp/x.png" --size=0x320
expect estimate_ply_without_focal 1 "fx" -- "$bin/tstdepth_estimate" --model="$model" --input="$image" --output="$tmp/x.png" --ply="$tmp/p2.ply" --size=240x320
expect info_counts 0 "params: 1795847" -- "$bin/tstdepth_info" --model="$model" --size=480x640
expect info_missing_model 1 "error" -- "$bin/tstdepth_info" --model="$tmp/none.onnx"
expect info_bad_size 1 "HxW" -- "$bin/tstdepth_info" --model="$model" --size=big

echo "$passed passed, $failures failed"
[ $failures -eq 0 ]
