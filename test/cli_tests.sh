#!/usr/bin/env bash
# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#
# The sample binaries as a user runs them: success writes what --help promises, and every bad
# input is a message on stderr plus a non-zero exit (never a crash: exit codes >= 128 fail).
#   cli_tests.sh BIN_DIR REPO_DIR
set -u
bin=$1; repo=$2
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
model=$repo/models/tst.onnx
image=$repo/samples/data/nyu_119.png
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
# The outdoor model on a KITTI frame, one command to a depth PNG (KITTI's 1/256 m: its range passes
# 65.535 m) and a point cloud with KITTI's intrinsics; the unit can be forced, and a wrong one is refused
kitti_image=$repo/test/data/eval/kitti_object/image_2/000000.png
expect estimate_kitti_frame 0 "depth (16-bit PNG, 1/256 m, as KITTI's)" -- "$bin/tstdepth_estimate" \
  --model="$repo/models/tst_kitti.onnx" --input="$kitti_image" --output="$tmp/kitti.png" --ply="$tmp/kitti.ply" \
  --fx=721.5377 --cx=609.5593 --cy=172.854
expect estimate_kitti_point_cloud 0 "element vertex 452880" -- head -c 200 "$tmp/kitti.ply"
expect estimate_kitti_frame_tst_s 0 "depth (16-bit PNG, 1/256 m, as KITTI's)" -- "$bin/tstdepth_estimate" \
  --model="$repo/models/tst-s_kitti.onnx" --input="$kitti_image" --output="$tmp/kitti_s.png" \
  --ply="$tmp/kitti_s.ply" --fx=721.5377 --cx=609.5593 --cy=172.854
expect estimate_depth_unit_mm 0 "depth (16-bit PNG, millimetres)" -- "$bin/tstdepth_estimate" \
  --model="$repo/models/tst_kitti.onnx" --input="$kitti_image" --output="$tmp/kitti_mm.png" --depth-unit=mm
expect estimate_bad_depth_unit 1 "expected auto, mm or kitti" -- "$bin/tstdepth_estimate" --model="$model" \
  --input="$image" --output="$tmp/x.png" --depth-unit=cm
expect estimate_folder 0 "wrote 1 depth maps" -- "$bin/tstdepth_estimate" --model="$model" \
  --input="$repo/samples/data" --output="$tmp/folder" --size=240x320
expect estimate_flip 0 "averaged with the mirrored image" -- "$bin/tstdepth_estimate" --model="$model" \
  --input="$image" --output="$tmp/flip.png" --size=240x320 --flip
/usr/bin/python3 - "$tmp/d.png" "$tmp/flip.png" <<'PY' && passed=$((passed+1)) || { echo "FAIL flip differs"; failures=$((failures+1)); }
import sys, cv2, numpy as np
a, b = (cv2.imread(p, cv2.IMREAD_UNCHANGED).astype(np.float64) for p in sys.argv[1:3])
assert a.shape == b.shape and 0 < np.abs(a - b).mean() < 0.2 * a.mean(), "the flip average must differ a little"
PY
expect estimate_no_args 2 "model" -- "$bin/tstdepth_estimate"
expect estimate_missing_model 1 "does not exist" -- "$bin/tstdepth_estimate" --model="$tmp/none.onnx" --input="$image" --output="$tmp/x.png"
expect estimate_model_is_dir 1 "not a regular file" -- "$bin/tstdepth_estimate" --model="$tmp" --input="$image" --output="$tmp/x.png"
head -c 1000 "$model" > "$tmp/truncated.onnx"
expect estimate_truncated_model 1 "not a valid ONNX model" -- "$bin/tstdepth_estimate" --model="$tmp/truncated.onnx" --input="$image" --output="$tmp/x.png"
expect estimate_missing_image 1 "cannot" -- "$bin/tstdepth_estimate" --model="$model" --input="$tmp/none.png" --output="$tmp/x.png"
expect estimate_unwritable_output 1 "cannot write" -- "$bin/tstdepth_estimate" --model="$model" --input="$image" --output=/nonexistent/dir/d.png --size=240x320
expect estimate_bad_size 1 "size" -- "$bin/tstdepth_estimate" --model="$model" --input="$image" --output="$tmp/x.png" --size=0x320
expect estimate_ply_without_focal 1 "fx" -- "$bin/tstdepth_estimate" --model="$model" --input="$image" --output="$tmp/x.png" --ply="$tmp/p2.ply" --size=240x320
# A camera file as OpenCV's calibration sample writes it: the intrinsics give the network input size.
cat > "$tmp/camera.yml" <<'YML'
%YAML:1.0
---
image_width: 640
image_height: 480
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1037.7158, 0., 319.5, 0., 1038.9392, 239.5, 0., 0., 1. ]
YML
expect estimate_camera_file 0 "camera fx 1037.72" -- "$bin/tstdepth_estimate" --model="$model" --input="$image" \
  --output="$tmp/cam.png" --camera="$tmp/camera.yml" --ply="$tmp/cam.ply"
expect estimate_fx 0 "at the model's focal length" -- "$bin/tstdepth_estimate" --model="$model" --input="$image" --output="$tmp/fx.png" --fx=518.86
expect estimate_camera_and_fx 1 "not both" -- "$bin/tstdepth_estimate" --model="$model" --input="$image" --output="$tmp/x.png" --camera="$tmp/camera.yml" --fx=500
expect estimate_negative_fx 1 "focal lengths in pixels" -- "$bin/tstdepth_estimate" --model="$model" --input="$image" --output="$tmp/x.png" --fx=-5
expect estimate_missing_camera 1 "cannot open camera file" -- "$bin/tstdepth_estimate" --model="$model" --input="$image" --output="$tmp/x.png" --camera="$tmp/none.yml"
printf '%%YAML:1.0\n---\ncamera_matrix: [1, 2\n' > "$tmp/broken.yml"
expect estimate_broken_camera 1 "camera file" -- "$bin/tstdepth_estimate" --model="$model" --input="$image" --output="$tmp/x.png" --camera="$tmp/broken.yml"
sed 's/image_width: 640/image_width: 1280/' "$tmp/camera.yml" > "$tmp/other_size.yml"
expect estimate_camera_size_mismatch 1 "calibrated size" -- "$bin/tstdepth_estimate" --model="$model" --input="$image" --output="$tmp/x.png" --camera="$tmp/other_size.yml"
expect estimate_bad_precision 1 "expected fp32, bf16 or int8" -- "$bin/tstdepth_estimate" --model="$model" --input="$image" --output="$tmp/x.png" --precision=fp16
if grep -q avx512_bf16 /proc/cpuinfo && [ "${TSTDEPTH_DISABLE_AVX512:-0}" = 0 ]; then
  expect estimate_bf16 0 "depth (16-bit PNG" -- "$bin/tstdepth_estimate" --model="$model" --input="$image" \
    --output="$tmp/bf16.png" --size=240x320 --precision=bf16
else
  expect estimate_bf16_unsupported 1 "AVX512-BF16" -- "$bin/tstdepth_estimate" --model="$model" --input="$image" \
    --output="$tmp/bf16.png" --size=240x320 --precision=bf16
fi
if grep -q avx512_bf16 /proc/cpuinfo && [ "${TSTDEPTH_DISABLE_AVX512:-0}" = 0 ]; then bf16_state=supported; else bf16_state=unsupported; fi
expect info_bf16 0 "precision_bf16: $bf16_state" -- "$bin/tstdepth_info" --model="$model"
# INT8 needs AVX512-VNNI (and the AVX-512 kernels): estimated where the CPU has it, refused clearly where not
if grep -q avx512_vnni /proc/cpuinfo && [ "${TSTDEPTH_DISABLE_AVX512:-0}" = 0 ]; then
  expect estimate_int8 0 "depth (16-bit PNG" -- "$bin/tstdepth_estimate" --model="$model" --input="$image" \
    --output="$tmp/int8.png" --size=240x320 --precision=int8
  int8_state=supported; int8_rc=0; int8_fragment="precision: int8"
else
  expect estimate_int8_unsupported 1 "AVX512-VNNI" -- "$bin/tstdepth_estimate" --model="$model" --input="$image" \
    --output="$tmp/int8.png" --size=240x320 --precision=int8
  int8_state=unsupported; int8_rc=1; int8_fragment="AVX512-VNNI"
fi
expect info_int8 0 "precision_int8: $int8_state" -- "$bin/tstdepth_info" --model="$model"
expect info_counts 0 "params: 1795847" -- "$bin/tstdepth_info" --model="$model" --size=480x640
# cv::CommandLineParser takes values after '=' only: a space-separated value is refused with the fix
expect eval_space_separated_value 2 "write --list=$tmp/l.txt, not --list $tmp/l.txt" -- "$bin/tstdepth_eval" \
  --model="$model" --list "$tmp/l.txt"
expect estimate_space_separated_value 2 "write -m=$model" -- "$bin/tstdepth_estimate" -m "$model" --input="$image"
expect info_stray_word 2 "unexpected argument 'extra'" -- "$bin/tstdepth_info" --model="$model" extra
expect info_missing_model 1 "error" -- "$bin/tstdepth_info" --model="$tmp/none.onnx"
expect info_bad_size 1 "HxW" -- "$bin/tstdepth_info" --model="$model" --size=big
expect profile_help 0 "Usage" -- "$bin/tstdepth_profile" --help
expect profile_table 0 "| onnx_node!/DepthHead | tstdepth.DepthHead |" -- "$bin/tstdepth_profile" --model="$model" \
  --size=64x96 --runs=2 --warmup=0
expect profile_int8 "$int8_rc" "$int8_fragment" -- "$bin/tstdepth_profile" --model="$model" \
  --size=64x96 --runs=1 --precision=int8
expect profile_bad_precision 1 "expected fp32, bf16 or int8" -- "$bin/tstdepth_profile" --model="$model" --precision=fp16
expect profile_bad_size 1 "HxW" -- "$bin/tstdepth_profile" --model="$model" --size=64
expect profile_zero_runs 1 "must be >= 1" -- "$bin/tstdepth_profile" --model="$model" --runs=0
expect profile_missing_model 1 "does not exist" -- "$bin/tstdepth_profile" --model="$tmp/none.onnx"
expect soak_no_model 1 "--model is required" -- "$bin/tstdepth_soak" --frames=10
expect soak_missing_model 1 "does not exist" -- "$bin/tstdepth_soak" --model="$tmp/none.onnx" --frames=10
expect soak_zero_frames 1 "must be >= 1" -- "$bin/tstdepth_soak" --model="$model" --frames=0
expect soak_bad_size 1 "HxW" -- "$bin/tstdepth_soak" --model="$model" --size=big
expect info_crashing_importer_input 1 "no graph input, initializer" -- "$bin/tstdepth_info" --model="$repo/test/data/bad/fuzz_conv_inputs_name_nothing.onnx"

# ---- reliability (doc/reliability.md): bad models, odd images, bad datasets ----
bad=$repo/test/data/bad
: > "$tmp/empty.onnx"
head -c 4096 /dev/urandom > "$tmp/random.onnx"
expect estimate_empty_model 1 "is empty" -- "$bin/tstdepth_estimate" --model="$tmp/empty.onnx" --input="$image" --output="$tmp/x.png"
expect estimate_random_model 1 "ONNX" -- "$bin/tstdepth_estimate" --model="$tmp/random.onnx" --input="$image" --output="$tmp/x.png"
expect estimate_other_network 1 "TST depth model" -- "$bin/tstdepth_estimate" --model="$bad/classifier.onnx" --input="$image" --output="$tmp/x.png" --size=64x64
expect estimate_bad_attribute 1 "key_dim" -- "$bin/tstdepth_estimate" --model="$bad/attn_zero_key_dim.onnx" --input="$image" --output="$tmp/x.png" --size=64x64
expect estimate_bad_weight_shape 1 "k*k = 9" -- "$bin/tstdepth_estimate" --model="$bad/ffn_5x5_depthwise.onnx" --input="$image" --output="$tmp/x.png" --size=64x64
/usr/bin/python3 - "$tmp" <<'PY'
import sys, numpy as np, cv2
t = sys.argv[1]
img = np.zeros((30, 40, 3), np.uint8); img[:, :, 2] = np.arange(40, dtype=np.uint8)[None, :] * 6
cv2.imwrite(t + "/one.png", img[:1, :1])
cv2.imwrite(t + "/two.png", img[:2, :2])
cv2.imwrite(t + "/img16.png", img.astype(np.uint16) * 257)
cv2.imwrite(t + "/gray.png", img[:, :, 2])
cv2.imwrite(t + "/bgra.png", cv2.cvtColor(img, cv2.COLOR_BGR2BGRA))
cv2.imwrite(t + "/gt_zero.png", np.zeros((30, 40), np.uint16))
open(t + "/list_zero_gt.txt", "w").write("two_rows.png gt_zero.png\n")
cv2.imwrite(t + "/two_rows.png", img)
cv2.imwrite(t + "/gt_ramp.png", (np.arange(30 * 40, dtype=np.uint16).reshape(30, 40) + 500))
open(t + "/list_ramp.txt", "w").write("two_rows.png gt_ramp.png\n")
open(t + "/list_missing.txt", "w").write("two_rows.png gt_zero.png\nno_such_image.png no_such_depth.png\n")
PY
expect estimate_1x1_image 1 "at least 2x2" -- "$bin/tstdepth_estimate" --model="$model" --input="$tmp/one.png" --output="$tmp/x.png" --size=64x64
expect estimate_2x2_image 0 "depth (16-bit PNG" -- "$bin/tstdepth_estimate" --model="$model" --input="$tmp/two.png" --output="$tmp/x2.png" --size=64x64
expect estimate_16bit_image 0 "depth (16-bit PNG" -- "$bin/tstdepth_estimate" --model="$model" --input="$tmp/img16.png" --output="$tmp/x16.png" --size=64x64
expect estimate_gray_image 0 "depth (16-bit PNG" -- "$bin/tstdepth_estimate" --model="$model" --input="$tmp/gray.png" --output="$tmp/xg.png" --size=64x64
expect estimate_bgra_image 0 "depth (16-bit PNG" -- "$bin/tstdepth_estimate" --model="$model" --input="$tmp/bgra.png" --output="$tmp/xa.png" --size=64x64
expect estimate_unwritable_color 1 "cannot write" -- "$bin/tstdepth_estimate" --model="$model" --input="$image" --output="$tmp/ok.png" --color=/proc/no/c.png --size=64x64
expect estimate_output_is_a_dir 1 "cannot write" -- "$bin/tstdepth_estimate" --model="$model" --input="$image" --output="$tmp" --size=64x64
expect eval_list_missing_files 1 "no_such_image.png" -- "$bin/tstdepth_eval" --model="$model" --list="$tmp/list_missing.txt" --size=64x64 --progress=false
expect eval_gt_without_valid_pixels 1 "valid" -- "$bin/tstdepth_eval" --model="$model" --list="$tmp/list_zero_gt.txt" --depth-encoding=mm --size=64x64 --progress=false
expect eval_saves_prediction_and_gt 0 "images: 1" -- "$bin/tstdepth_eval" --model="$model" --list="$tmp/list_ramp.txt" \
  --depth-encoding=mm --size=64x64 --progress=false --save-predictions="$tmp/pred" --save-ground-truth="$tmp/gt"
/usr/bin/python3 - "$tmp" <<'PY' && passed=$((passed+1)) || { echo "FAIL saved prediction / ground truth"; failures=$((failures+1)); }
import sys, numpy as np, cv2
t = sys.argv[1]
gt, pred = np.load(t + "/gt/two_rows.npy"), np.load(t + "/pred/two_rows.npy")
want = cv2.imread(t + "/gt_ramp.png", cv2.IMREAD_UNCHANGED).astype(np.float64) / 1000
assert gt.dtype == np.float32 and np.abs(gt - want).max() < 1e-6, "ground truth is not the decoded mm PNG"
assert pred.shape == (30, 40) and pred.dtype == np.float32 and (pred > 0).all(), (pred.shape, pred.dtype)
print("ok   saved: decoded ground truth and prediction at the frame size")
PY

# tstdepth_eval --resume: stopped (SIGTERM, then SIGKILL) part-way and resumed, the final metrics
# are those of an uninterrupted run; a damaged saved prediction is estimated again.
heldout="$repo/test/data/heldout_synth_v2/list.txt"
eval_args=(--model="$model" --list="$heldout" --size=480x640 --progress=false)
expect eval_uninterrupted 0 "images: 10" -- "$bin/tstdepth_eval" "${eval_args[@]}" --json="$tmp/whole.json"
# --json is JSON that Python reads, with the run's numbers
expect eval_json_is_json 0 "json ok" -- /usr/bin/python3 -c 'import json, sys
d = json.load(open(sys.argv[1]))
assert d["images"] == 10 and d["protocol"] == "none" and d["medianScaling"] is False, d
assert 0 < d["delta1"] <= 1 and d["rmse"] > 0, d
print("json ok")' "$tmp/whole.json"
# --fx / --fy / --camera: told the training camera itself (NYU's Kinect at these 320x240 frames'
# scale) it runs exactly as untold; told a longer lens it runs another network input
expect eval_told_the_training_camera 0 "camera fx 259.429 fy 259.735 px" -- "$bin/tstdepth_eval" "${eval_args[@]}" \
  --fx=259.42895 --fy=259.7348 --json="$tmp/told_nyu.json"
expect eval_told_the_training_camera_same_metrics 0 "identical" -- sh -c 'cmp "$1" "$2" && echo identical' _ \
  "$tmp/whole.json" "$tmp/told_nyu.json"
expect eval_told_a_longer_lens 0 "camera fx 518.858" -- "$bin/tstdepth_eval" "${eval_args[@]}" --fx=518.8579 \
  --json="$tmp/told_long.json"
expect eval_told_a_longer_lens_other_metrics 1 "differ" -- cmp "$tmp/whole.json" "$tmp/told_long.json"
expect eval_camera_and_fx 1 "not both" -- "$bin/tstdepth_eval" "${eval_args[@]}" --camera="$tmp/camera.yml" --fx=500
expect eval_negative_fx 1 "focal lengths in pixels" -- "$bin/tstdepth_eval" "${eval_args[@]}" --fx=-5
expect eval_fy_without_fx 1 "give --fx" -- "$bin/tstdepth_eval" "${eval_args[@]}" --fy=300
expect eval_camera_size_mismatch 1 "is for 640x480 images" -- "$bin/tstdepth_eval" "${eval_args[@]}" --camera="$tmp/camera.yml"
expect eval_camera_needs_model 2 "need --model" -- "$bin/tstdepth_eval" --predictions="$tmp" --list="$heldout" --fx=500
for sig in TERM KILL; do
  "$bin/tstdepth_eval" "${eval_args[@]}" --save-predictions="$tmp/resume_$sig" >/dev/null 2>&1 &
  pid=$!   # stopped once three predictions are saved (0.1-0.3 s a frame at 480x640)
  for _ in $(seq 500); do [ "$(find "$tmp/resume_$sig" -name '*.npy' 2>/dev/null | wc -l)" -ge 3 ] && break; sleep 0.01; done
  kill -$sig $pid 2>/dev/null; wait $pid 2>/dev/null
  echo "     eval stopped by SIG$sig with $(find "$tmp/resume_$sig" -name '*.npy' | wc -l) of 10 predictions saved"
  expect eval_resume_after_$sig 0 "images: 10" -- "$bin/tstdepth_eval" "${eval_args[@]}" --save-predictions="$tmp/resume_$sig" \
    --resume --json="$tmp/resumed_$sig.json"
  if cmp -s "$tmp/whole.json" "$tmp/resumed_$sig.json"; then echo "ok   eval_resume_same_metrics_$sig"; passed=$((passed+1));
  else echo "FAIL eval_resume_same_metrics_$sig"; diff "$tmp/whole.json" "$tmp/resumed_$sig.json"; failures=$((failures+1)); fi
done
printf '\x93NUMPY truncated' > "$tmp/resume_TERM/living_room_0000/rgb_00000.npy"
expect eval_resume_damaged_prediction 0 "images: 10" -- "$bin/tstdepth_eval" "${eval_args[@]}" --save-predictions="$tmp/resume_TERM" \
  --resume --json="$tmp/damaged.json"
if cmp -s "$tmp/whole.json" "$tmp/damaged.json"; then echo "ok   eval_resume_damaged_same_metrics"; passed=$((passed+1));
else echo "FAIL eval_resume_damaged_same_metrics"; failures=$((failures+1)); fi
expect eval_resume_other_options 1 "other options" -- "$bin/tstdepth_eval" --model="$model" --list="$heldout" --size=64x64 \
  --progress=false --save-predictions="$tmp/resume_TERM" --resume
expect eval_resume_needs_folder 2 "needs --save-predictions" -- "$bin/tstdepth_eval" "${eval_args[@]}" --resume

echo "$passed passed, $failures failed"
[ $failures -eq 0 ]
