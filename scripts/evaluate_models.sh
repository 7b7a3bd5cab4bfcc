#!/usr/bin/env bash
# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#
# Measures the accuracy of the bundled models (the numbers in the README's "Accuracy" section):
#  1. a held-out synthetic test split, rendered from its seed (900002: never a training or
#     validation seed) at 240x320 and at 480x640 (the same scenes), evaluated at its own size;
#  2. the real RGB-D frames of ../shared/data/real (NYU, TUM, SUN RGB-D, KITTI), with and without
#     median scaling;
# then tools/eval_report.py writes OUT/report.md (tables) and OUT/real_frames.png (input /
# prediction / ground truth).
#   bash scripts/evaluate_models.sh [BUILD_DIR=build] [OUT=BUILD_DIR/evaluation]
#  3. the outdoor models (STREET_MODELS: the models/*_kitti.onnx there are): a held-out split of
#     the street world (seed 910002) at 192x640 and 384x1280, and the real KITTI frames at both
#     sizes, with and without median scaling (Garg crop, 80 m).
# Environment: MODELS ("tst tst-s"), MODELS_DIR (models/: MODEL.onnx for each), REAL_DIR (../shared/data/real), SYNTH_DIR (OUT/synth),
# TEST_SEED (900002), TEST_COUNT (200), TEST_APPEARANCE (2; 3 or 4: the held-out scenes in the
# generator's appearance 3 or 4, doc/synthetic_data.md), STREET_MODELS, STREET_SEED (910002), EVAL_ARGS
# (extra tstdepth_eval options for every run, e.g. --flip=true for the mirror-averaged prediction).
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "${1:-$repo/build}" && pwd)
out=${2:-$build/evaluation}
mkdir -p "$out"; out=$(cd "$out" && pwd)
models=${MODELS:-tst tst-s}
models_dir=${MODELS_DIR:-$repo/models}
real=${REAL_DIR:-$repo/../shared/data/real}
synth=${SYNTH_DIR:-$out/synth}
seed=${TEST_SEED:-900002}
count=${TEST_COUNT:-200}
case ${TEST_APPEARANCE:-2} in
  2) look=""; look_args=() ;;  # the split's folder name as before appearances existed
  3|4) look=_a$TEST_APPEARANCE; look_args=(--appearance=$TEST_APPEARANCE) ;;
  *) echo "evaluate_models: TEST_APPEARANCE must be 2, 3 or 4, not '$TEST_APPEARANCE'" >&2; exit 2 ;;
esac
eval_bin=$build/bin/tstdepth_eval

# 1. Held-out synthetic frames, rendered once (deterministic for the seed).
for size in 240x320 480x640; do
  split=$synth/test_${seed}${look}_$size
  if [ ! -f "$split/list.txt" ] || [ "$(wc -l < "$split/list.txt")" -ne "$count" ]; then
    echo "rendering $count held-out frames (seed $seed) at $size into $split"
    "$build/bin/tstdepth_synth" "${look_args[@]}" --output="$split" --count="$count" --seed="$seed" \
        --size="$size" --resume --quiet
  fi
done

run_eval() {  # run_eval JSON_NAME MODEL LIST SIZE DATASET ENCODING [extra args...]
  local json=$1 model=$2 list=$3 size=$4 dataset=$5 encoding=$6; shift 6
  mkdir -p "$(dirname "$out/$json")"
  "$eval_bin" --model="$models_dir/$model.onnx" --list="$list" --size="$size" --dataset="$dataset" \
      --depth-encoding="$encoding" --json="$out/$json" --progress=false ${EVAL_ARGS:-} "$@" > "$out/${json%.json}.txt"
  echo "$json: $(tail -n 1 "$out/${json%.json}.txt")"
}

for m in $models; do
  for size in 240x320 480x640; do
    run_eval "$m/synth_$size.json" "$m" "$synth/test_${seed}${look}_$size/list.txt" "$size" none mm
  done
done

# 2. Real frames: one list per encoding, over symlinks so frame names stay short and KITTI finds
# calib/ next to velodyne/. Columns: name, folder, image, depth, encoding, protocol, network size,
# camera ("-": not given, the model's training camera assumed; else tstdepth_eval's --fx / --fy).
# FastDepth's frame is NYU's 640x480 image shrunk by 250/480 (to 333x250), centre-cropped to 304x228
# and resized to 224x224 (dwofk/fast-depth, dataloaders/nyu.py, val_transform), so NYU's Kinect
# (fx 518.86, fy 519.47 px at 640x480) became fx 518.86 x 333/640 x 224/304 = 198.93 and fy
# 519.47 x 250/480 x 224/228 = 265.81 px: a lens other than the training camera's, told as a user
# tells the estimator theirs (doc/evaluation.md §7); nyu_fastdepth_nocam runs it without.
lists=$out/real_lists
rm -rf "$lists"; mkdir -p "$lists"
fastdepth_camera=fx=198.93,fy=265.81
real_sets=(
  "nyu_fastdepth    nyu_fastdepth        rgb.png                depth.npy           metres   none       240x320 $fastdepth_camera"
  "nyu_raw          open3d_other_formats NYU_color.ppm          NYU_depth.pgm       nyu_raw  nyu        240x320 -"
  "tum              open3d_other_formats TUM_color.png          TUM_depth.png       tum      none       240x320 -"
  "sun_open3d       open3d_other_formats SUN_color.jpg          SUN_depth.png       sun      none       240x320 -"
  "sun_esanet       sunrgbd_esanet       sample_rgb.png         sample_depth.png    tenth_mm none       256x320 -"
  "kitti            kitti_object         image_2/%s.png         velodyne/%s.bin     velodyne kitti_garg 192x640 -"
  # the indoor frames again at twice the pixel scale (480x640 for 640x480 frames: NYU's full size)
  "nyu_fastdepth_2x nyu_fastdepth        rgb.png                depth.npy           metres   none       480x640 $fastdepth_camera"
  "nyu_raw_2x       open3d_other_formats NYU_color.ppm          NYU_depth.pgm       nyu_raw  nyu        480x640 -"
  "tum_2x           open3d_other_formats TUM_color.png          TUM_depth.png       tum      none       480x640 -"
  "sun_open3d_2x    open3d_other_formats SUN_color.jpg          SUN_depth.png       sun      none       480x640 -"
  "sun_esanet_2x    sunrgbd_esanet       sample_rgb.png         sample_depth.png    tenth_mm none       512x640 -"
  # FastDepth's frame as before 2026-12-25: its camera not given, the network at the frame's size
  "nyu_fastdepth_nocam    nyu_fastdepth  rgb.png                depth.npy           metres   none       224x224 -"
  "nyu_fastdepth_nocam_2x nyu_fastdepth  rgb.png                depth.npy           metres   none       448x448 -"
)
for line in "${real_sets[@]}"; do
  read -r name folder image depth encoding protocol size camera <<< "$line"
  camera_args=()
  if [ "$camera" != - ]; then IFS=, read -r -a parts <<< "$camera"; camera_args=("${parts[@]/#/--}"); fi
  [ -d "$real/$folder" ] || { echo "missing $real/$folder (set REAL_DIR)"; exit 1; }
  mkdir -p "$lists/$name"; ln -s "$real/$folder" "$lists/$name/data"
  if [ "$name" = kitti ]; then
    for f in "$real/$folder"/image_2/*.png; do
      s=$(basename "$f" .png); printf "data/$image data/$depth\n" "$s" "$s"
    done > "$lists/$name/list.txt"
  else
    echo "data/$image data/$depth" > "$lists/$name/list.txt"
  fi
  echo "$name $protocol $size $camera" >> "$lists/sets.txt"
  for m in $models; do
    run_eval "$m/real_$name.json" "$m" "$lists/$name/list.txt" "$size" "$protocol" "$encoding" \
        --save-predictions="$out/$m/pred_$name" --save-ground-truth="$out/gt_$name" ${camera_args[@]+"${camera_args[@]}"}
    run_eval "$m/real_${name}_median.json" "$m" "$lists/$name/list.txt" "$size" "$protocol" "$encoding" \
        --median-scaling ${camera_args[@]+"${camera_args[@]}"}
  done
done

# 3. Outdoor models: the street world's held-out split and the real KITTI frames, at both KITTI sizes.
street_models=${STREET_MODELS-$(cd "$models_dir" && ls *_kitti.onnx 2>/dev/null | sed 's/\.onnx$//' | tr '\n' ' ')}
street_seed=${STREET_SEED:-910002}
for size in 192x640 384x1280; do
  [ -n "$street_models" ] || break
  split=$synth/street_test_${street_seed}_$size
  if [ ! -f "$split/list.txt" ] || [ "$(wc -l < "$split/list.txt")" -ne "$count" ]; then
    echo "rendering $count held-out street frames (seed $street_seed) at $size into $split"
    "$build/bin/tstdepth_synth" --world=street --output="$split" --count="$count" --seed="$street_seed" \
        --size="$size" --resume --quiet
  fi
  for m in $street_models; do
    run_eval "$m/street_$size.json" "$m" "$split/list.txt" "$size" kitti_garg kitti
    run_eval "$m/real_kitti_$size.json" "$m" "$lists/kitti/list.txt" "$size" kitti_garg velodyne \
        --save-predictions="$out/$m/pred_kitti_$size"
    run_eval "$m/real_kitti_${size}_median.json" "$m" "$lists/kitti/list.txt" "$size" kitti_garg velodyne \
        --median-scaling
  done
done

/usr/bin/python3 "$repo/tools/eval_report.py" "$out" --models $models ${street_models:+--street-models $street_models}
echo "report: $out/report.md, figure: $out/real_frames.png"
