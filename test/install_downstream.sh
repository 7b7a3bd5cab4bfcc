#!/usr/bin/env bash
# Installs the build into a temporary prefix, then builds and runs the downstream C++ sample
# (samples/downstream_cpp) against it with find_package, and checks the pkg-config file: what a
# user's project does with an installed cv::tstdepth.
#   test/install_downstream.sh BUILD_DIR
set -euo pipefail
build=$(cd "$1" && pwd)
repo=$(cd "$(dirname "$0")/.." && pwd)
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
prefix=$tmp/prefix
cmake --install "$build" --prefix "$prefix" > "$tmp/install.log"
for f in include/opencv4/opencv2/tstdepth.hpp include/opencv4/opencv2/tstdepth/depth_estimator.hpp \
         share/tstdepth/models/tst.onnx bin/tstdepth_estimate; do
  [ -e "$prefix/$f" ] || { echo "FAIL: $f not installed"; exit 1; }
done
# The installed tool runs from the prefix alone (its RPATH finds the installed library).
info=$("$prefix/bin/tstdepth_info" --model="$prefix/share/tstdepth/models/tst.onnx")
[[ "$info" == *"params: 1795847"* ]] || { echo "FAIL: installed tstdepth_info: $info"; exit 1; }
cmake -S "$repo/samples/downstream_cpp" -B "$tmp/app" -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release > "$tmp/app.log"
cmake --build "$tmp/app" -j2 >> "$tmp/app.log" || { cat "$tmp/app.log"; exit 1; }
out=$("$tmp/app/depth_of_image" "$repo/data/demo/nyu_119.png" "$tmp/depth.png")
echo "$out"
[[ "$out" == *"640x480, depth "*" m"* ]] || { echo "FAIL: downstream app output"; exit 1; }
[ -s "$tmp/depth.png" ] || { echo "FAIL: no depth PNG"; exit 1; }
# pkg-config: the flags of the relocated prefix.
cflags=$(PKG_CONFIG_PATH="$(dirname "$(find "$prefix" -name tstdepth.pc)")" pkg-config --cflags --libs tstdepth)
[[ "$cflags" == *"$prefix"*"opencv4"* && "$cflags" == *"-lopencv_tstdepth"* ]] ||
  { echo "FAIL: pkg-config gives '$cflags'"; exit 1; }
# The Python module, where it is built, imports from the prefix and runs the installed model.
py=$(find "$prefix" -name 'tstdepth*.so' -path '*dist-packages*' | head -n 1)
if [ -n "$py" ]; then
  PYTHONPATH=$(dirname "$py") /usr/bin/python3 -c "
import sys, cv2, tstdepth
e = tstdepth.DepthEstimator('$prefix/share/tstdepth/models/tst.onnx')
d = e.estimate(cv2.imread('$repo/data/demo/nyu_119.png'))
assert d.shape == (480, 640) and d.min() > 0, d.shape
print('ok   python module from the prefix:', tstdepth.__file__)" || { echo "FAIL: installed python module"; exit 1; }
fi
echo "ok   install + find_package app + pkg-config from $prefix"
