#!/usr/bin/env bash
# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#
# Measures a training checkpoint as scripts/evaluate_models.sh measures the bundled models, to
# decide whether it may replace the bundled one (doc/training.md §10): exports CHECKPOINT
# (tools/train.py's epoch_*.pt / best.pt, or a bare state_dict) to OUT/models/<variant>.onnx in
# the bundled dnn form (default size 240x320), then runs scripts/evaluate_models.sh on it alone into
# OUT (OUT/report.md: the held-out synthetic split at both sizes, the real frames raw and
# median-scaled). The held-out split is rendered once into BUILD_DIR/evaluation/synth and shared.
#   bash scripts/evaluate_checkpoint.sh VARIANT(TST|TST-S) CHECKPOINT OUT [BUILD_DIR=build]
# Environment: as scripts/evaluate_models.sh (TEST_APPEARANCE, TEST_COUNT, ...).
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
if [ $# -lt 3 ]; then
  echo "usage: bash scripts/evaluate_checkpoint.sh VARIANT(TST|TST-S) CHECKPOINT OUT [BUILD_DIR]" >&2
  exit 2
fi
variant=$1; checkpoint=$2; out=$3; build=${4:-$repo/build}
case $variant in
  TST) name=tst ;;
  TST-S) name=tst-s ;;
  *) echo "evaluate_checkpoint: VARIANT must be TST or TST-S, not '$variant'" >&2; exit 2 ;;
esac
[ -f "$checkpoint" ] || { echo "evaluate_checkpoint: no checkpoint file '$checkpoint'" >&2; exit 2; }
mkdir -p "$out/models"
/usr/bin/python3 "$repo/tools/export_onnx.py" --variant "$variant" --checkpoint "$checkpoint" \
    --default-size 240x320 --output "$out/models/$name.onnx"
MODELS=$name MODELS_DIR=$out/models STREET_MODELS="" SYNTH_DIR=${SYNTH_DIR:-$build/evaluation/synth} \
    bash "$repo/scripts/evaluate_models.sh" "$build" "$out"
