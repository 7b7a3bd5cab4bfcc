#!/usr/bin/env bash
# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#
# Fine-tunes a bundled model on the v2 synthetic frames at both NYU sizes (doc/training.md §10):
# multi-scale batches (whole frames at 240x320 with 224x288 crops, or 480x640 with 384x512 crops,
# half each), the sim-to-real camera effects, validation at both sizes (the mean d1 chooses the
# model), a compressed cosine cycle from the bundled weights. Resumable: run it again and it
# continues from OUT/last.pt; one SIGTERM to its pid (it execs Python) stops it with a checkpoint
# (not to its process group: that also kills the data loader worker, and the run ends in an error).
#   bash scripts/train_v2.sh VARIANT(TST|TST-S) TRAIN_LIST [OUT=runs/<variant>_v2]
# Environment: EPOCHS (8), LR (1e-4), VAL (data/synth_v2/val/list.txt), INIT (models/<variant>.pt),
# BACKGROUND (below), FREEZE_BN (1: --freeze-bn, BatchNorm trained with its running statistics, as
# deployed: each batch has one pixel scale, the running statistics are both scales' mixture),
# PRECISION (bf16 where the CPU has AVX512-BF16, else fp32: the forward in bfloat16 autocast, 1.6x
# the images per second here, doc/training.md §7.1), RAND_CONV (default 0, off: the probability of
# --rand-conv, random convolutions of the frames' texture, doc/training.md §3), REGISTRATION (default
# 0, off: the probability of --registration, the black pixels of a colour image registered to a
# depth camera, doc/training.md §3), EXPOSURE (LO,HI
# stops: --exposure-stops, every frame re-exposed in linear light; unset: off), SEED (0: --seed,
# the crops, augmentations and batch order; another value for a second cycle that sees the frames
# anew), WORLD (indoor; street: the KITTI-like street frames of
# `WORLD=street scripts/render_synth_v2.sh`, read as KITTI (1/256 m, 80 m range): whole frames at
# 192x640 and 352x704 crops of 384x1280 frames, half each, validation at both sizes with the Garg
# crop; OUT=runs/<variant>_street, VAL=data/street_v1/val/list.txt by default).
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
# BACKGROUND=1: yield the CPU to everything else. nice alone does not, against other sessions:
# the kernel shares the CPU between session groups first (autogroup; doc/training.md §10).
if [ -n "${BACKGROUND:-}" ] && [ -w /proc/self/autogroup ]; then echo 19 > /proc/self/autogroup; fi
variant=$1; list=$2
name=$(echo "$variant" | tr 'A-Z' 'a-z')
case ${WORLD:-indoor} in
  indoor) out=${3:-$repo/runs/${name}_v2}; val=${VAL:-$repo/data/synth_v2/val/list.txt}
          world_args=(--dataset synth --scales 240x320:224x288,480x640:384x512 --val-size 240x320,480x640
                      --export-size 480x640) ;;
  street) out=${3:-$repo/runs/${name}_street}; val=${VAL:-$repo/data/street_v1/val/list.txt}
          world_args=(--dataset kitti --resize none --scales 192x640:192x640,384x1280:352x704
                      --val-size 192x640,384x1280 --eval-protocol kitti_garg --export-size 384x1280) ;;
  *) echo "train_v2: WORLD must be indoor or street, not '$WORLD'" >&2; exit 2 ;;
esac
precision=${PRECISION:-$(grep -qw avx512_bf16 /proc/cpuinfo 2>/dev/null && echo bf16 || echo fp32)}
case $precision in
  bf16) precision_args=(--bf16) ;;
  fp32) precision_args=() ;;
  *) echo "train_v2: PRECISION must be bf16 or fp32, not '$precision'" >&2; exit 2 ;;
esac
exposure_args=()
[ -z "${EXPOSURE:-}" ] || exposure_args=("--exposure-stops=$EXPOSURE")  # '=': a value may start with '-'
case ${FREEZE_BN:-0} in
  1) freeze_args=(--freeze-bn) ;;
  0) freeze_args=() ;;
  *) echo "train_v2: FREEZE_BN must be 0 or 1, not '$FREEZE_BN'" >&2; exit 2 ;;
esac
exec /usr/bin/python3 "$repo/tools/train.py" "${world_args[@]}" --variant "$variant" \
  --train-list "$list" --data-root "$(dirname "$list")" --val-list "$val" --val-data-root "$(dirname "$val")" \
  --scale-weights 0.5,0.5 --sim2real-augment --batch-size 8 --workers 1 --threads 2 \
  --epochs "${EPOCHS:-8}" --constant-epochs 0 --t0 "${EPOCHS:-8}" --lr "${LR:-1e-4}" --min-lr 1e-6 \
  --channels-last --keep-every 1 --init-weights "${INIT:-$repo/models/$name.pt}" \
  --resume auto --no-progress --log-every 250 --output "$out" "--rand-conv=${RAND_CONV:-0}" \
  "--registration=${REGISTRATION:-0}" \
  "--seed=${SEED:-0}" \
  "${precision_args[@]}" "${freeze_args[@]}" "${exposure_args[@]}"
