#!/usr/bin/env bash
# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#
# Installs the build into a temporary prefix, then builds and runs the downstream C++ sample
# (samples/downstream_cpp) against it with find_package, checks the pkg-config file, and runs the
# Python sample (samples/python) on the installed module: what a user's project does with an
# installed cv::tstdepth.
#   test/install_downstream.sh BUILD_DIR
set -euo pipefail
build=$(cd "$1" && pwd)
repo=$(cd "$(dirname "$0")/.." && pwd)
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
prefix=$tmp/prefix
cmake --install "$build" --prefix "$prefix" > "$tmp/install.log"
for f in include/opencv4/opencv2/tstdepth.hpp include/opencv4/opencv2/tstdepth/depth_estimator.hpp \
         share/tstdepth/models/tst.onnx share/tstdepth/models/tst_kitti.onnx \
         share/tstdepth/models/tst-s_kitti.onnx bin/tstdepth_estimate; do
  [ -e "$prefix/$f" ] || { echo "FAIL: $f not installed"; exit 1; }
done
# The installed tool runs from the prefix alone (its RPATH finds the installed library).
info=$("$prefix/bin/tstdepth_info" --model="$prefix/share/tstdepth/models/tst.onnx")
[[ "$info" == *"params: 1795847"* ]] || { echo "FAIL: installed tstdepth_info: $info"; exit 1; }
cmake -S "$repo/samples/downstream_cpp" -B "$tmp/app" -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release > "$tmp/app.log"
cmake --build "$tmp/app" -j2 >> "$tmp/app.log" || { cat "$tmp/app.log"; exit 1; }
out=$("$tmp/app/depth_of_image" "$repo/samples/data/nyu_119.png" "$tmp/depth.png")
echo "$out"
[[ "$out" == *"640x480, depth "*" m"* ]] || { echo "FAIL: downstream app output"; exit 1; }
[ -s "$tmp/depth.png" ] || { echo "FAIL: no depth PNG"; exit 1; }
# pkg-config: the flags of the relocated prefix.
cflags=$(PKG_CONFIG_PATH="$(dirname "$(find "$prefix" -name tstdepth.pc)")" pkg-config --cflags --libs tstdepth)
[[ "$cflags" == *"$prefix"*"opencv4"* && "$cflags" == *"-lopencv_tstdepth"* ]] ||
  { echo "FAIL: pkg-config gives '$cflags'"; exit 1; }
# The Python sample, where the module is built, runs on the module and model of the prefix.
py=$(find "$prefix" -name 'tstdepth*.so' -path '*dist-packages*' | head -n 1)
if [ -n "$py" ]; then
  PYTHONPATH=$(dirname "$py") /usr/bin/python3 "$repo/samples/python/estimate_folder.py" \
    --model "$prefix/share/tstdepth/models/tst.onnx" --input "$repo/samples/data" --output "$tmp/py_out" > "$tmp/py.log" 2>&1 ||
    { cat "$tmp/py.log"; echo "FAIL: the Python sample against the prefix"; exit 1; }
  [ -s "$tmp/py_out/nyu_119_depth.png" ] || { cat "$tmp/py.log"; echo "FAIL: the Python sample wrote no depth"; exit 1; }
  PYTHONPATH=$(dirname "$py") /usr/bin/python3 -c "import tstdepth, sys; assert tstdepth.__file__.startswith(sys.argv[1])" "$prefix" ||
    { echo "FAIL: python imported tstdepth from outside the prefix"; exit 1; }
  echo "ok   the Python sample with the module from the prefix"
fi
echo "ok   install + find_package app + pkg-config from $prefix"
