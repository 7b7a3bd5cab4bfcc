#!/usr/bin/env bash
# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#
# Applies .clang-format (clang-format 14, Debian 12) to every tracked C++ file, or with --check
# lists the files that differ from it, and the sources without the licence line in their first
# three lines, and fails on either (ctest format_check).
#   bash scripts/format.sh [--check]
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
cd "$repo"
tool=$(command -v clang-format-14 || command -v clang-format || true)
[ -n "$tool" ] || { echo "clang-format not found: apt-get install clang-format"; exit 2; }
mapfile -t files < <(git ls-files '*.cpp' '*.hpp' '*.h' 2>/dev/null || find modules samples test tools -name '*.[ch]pp')
if [ "${1:-}" = "--check" ]; then
  bad=0
  for f in "${files[@]}"; do
    if ! "$tool" --style=file "$f" | cmp -s - "$f"; then echo "not formatted: $f"; bad=1; fi
  done
  mapfile -t sources < <(git ls-files '*.cpp' '*.hpp' '*.h' '*.py' '*.sh' '*.js' '*.cmake' 'CMakeLists.txt' \
                           '*/CMakeLists.txt' .ci/run 2>/dev/null || true)
  for f in "${sources[@]}"; do
    head -3 "$f" | grep -q -E "License: see LICENSE|license terms in the LICENSE file" || { echo "no licence line: $f"; bad=1; }
  done
  [ $bad -eq 0 ] && echo "format: ${#files[@]} C++ files as .clang-format says; ${#sources[@]} sources with the licence line"
  exit $bad
fi
"$tool" --style=file -i "${files[@]}"
