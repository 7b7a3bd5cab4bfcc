#!/usr/bin/env bash
# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#
# Renders the v2 synthetic indoor training data (tstdepth_synth's default NYU camera, 640x480, JPEG
# colour): training seeds 101.. (SEEDS, COUNT frames each), the validation split (seed 900001) and
# the held-out test split (seed 900002, never trained on or used to choose a model), into
# OUT/train<seed>, OUT/val, OUT/test, and the combined training list OUT/train.txt (the seed
# folders of this run and of every earlier run that completed into OUT).
# Resumable: run it again after an interruption and it continues each split where it stopped
# (tstdepth_synth --resume); one SIGTERM to this script's process group stops it cleanly.
#   bash scripts/render_synth_v2.sh [BUILD_DIR=build] [OUT=data/synth_v2]
# Environment: SEEDS ("101 102 103 104"), COUNT (3000), VAL_COUNT (300), THREADS (2), BACKGROUND
# (below), WORLD (indoor; street: the KITTI-like street world at 384x1280 with its LiDAR-like depth
# too, into OUT=data/street_v1 by default, training seeds 201.., validation 910001, test 910002;
# doc/synthetic_street.md), APPEARANCE (indoor: 2, the v2 look; 3: bounce light and plainer paint,
# into OUT=data/synth_v3 by default, training seeds 301..; 4: appearance 3 with uneven lamps and a
# camera metering to mid-grey, into OUT=data/synth_v4, training seeds 401..; the same validation
# and test seeds, so those splits hold the v2 rooms and views in the new look).
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
# BACKGROUND=1: yield the CPU to everything else. nice alone does not, against other sessions:
# the kernel shares the CPU between session groups first (autogroup; doc/training.md §10).
if [ -n "${BACKGROUND:-}" ] && [ -w /proc/self/autogroup ]; then echo 19 > /proc/self/autogroup; fi
build=$(cd "${1:-$repo/build}" && pwd)
world=${WORLD:-indoor}
case $world in
  indoor) appearance=${APPEARANCE:-2}; val_seed=900001; test_seed=900002
          case $appearance in
            2) out=${2:-$repo/data/synth_v2}; seeds=${SEEDS:-101 102 103 104}; world_args=() ;;
            3) out=${2:-$repo/data/synth_v3}; seeds=${SEEDS:-301 302}; world_args=(--appearance=3) ;;
            4) out=${2:-$repo/data/synth_v4}; seeds=${SEEDS:-401 402}; world_args=(--appearance=4) ;;
            *) echo "render_synth_v2: APPEARANCE must be 2, 3 or 4, not '$appearance'" >&2; exit 2 ;;
          esac ;;
  street) out=${2:-$repo/data/street_v1}; seeds=${SEEDS:-201 202 203 204}; val_seed=910001; test_seed=910002
          world_args=(--world=street --size=384x1280 --lidar) ;;
  *) echo "render_synth_v2: WORLD must be indoor or street, not '$world'" >&2; exit 2 ;;
esac
count=${COUNT:-3000}
val_count=${VAL_COUNT:-300}
threads=${THREADS:-2}
synth=$build/bin/tstdepth_synth
mkdir -p "$out"
render() {  # render FOLDER SEED COUNT
  "$synth" "${world_args[@]}" --output="$out/$1" --seed="$2" --count="$3" --jpeg --threads="$threads" --resume --quiet
}
render val "$val_seed" "$val_count"
render test "$test_seed" "$val_count"
for s in $seeds; do render "train$s" "$s" "$count"; done
# train.txt accumulates: the seed folders an earlier run completed stay listed beside this run's, so
# that rendering one more seed adds its frames instead of replacing the list with that seed alone.
folders=$(for s in $seeds; do echo "train$s"; done
          if [ -f "$out/train.txt" ]; then cut -d/ -f1 "$out/train.txt" | grep -v '^$' || true; fi)
folders=$(echo "$folders" | sort -u -V)
: > "$out/train.txt.tmp"
for f in $folders; do
  if [ ! -f "$out/$f/list.txt" ]; then
    echo "render_synth_v2: $out/$f/list.txt is gone; its frames are dropped from train.txt" >&2; continue
  fi
  sed "s#^\([^ ]*\) \([^ ]*\)#$f/\1 $f/\2#" "$out/$f/list.txt" >> "$out/train.txt.tmp"
done
mv "$out/train.txt.tmp" "$out/train.txt"
echo "render_synth_v2: $(wc -l < "$out/train.txt") training frames from" $folders "in $out/train.txt"
