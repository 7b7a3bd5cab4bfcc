#!/usr/bin/python3
# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
"""What ONNX Runtime's int8 forms of a model cost in accuracy: d1 / AbsRel of the float32
standard export, its static QDQ form (calibrated on training frames) and its dynamic int8 form,
all run in ONNX Runtime on the same held-out synthetic frames (the peer check of PRECISION_INT8,
whose own numbers come from tstdepth_eval --precision=int8).

  /usr/bin/python3 tools/eval_ort_int8.py --model models/tst_standard_480x640.onnx \\
      --calibration data/synth_v2/train101 --test data/synth_v2/test/list.txt [--frames 300]

--test: a list file ('rgb_path depth_path', relative to its folder; depth PNGs in millimetres, or
1/256 m with --depth-scale 256); the prediction is compared at the ground truth's size (bilinear)
on pixels with depth in (0, the model's max depth]. Synthetic frames only: this project has no
NYU or KITTI test set.
"""

import argparse
import os
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

import numpy as np  # noqa: E402
import onnx  # noqa: E402

import quantize_onnx  # noqa: E402
from eval_reference import metrics  # noqa: E402
from tstdepth.ort_runner import INSTALL_HINT, onnx_runtime_available, run_in_onnx_runtime  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--model", required=True, help="standard-form export")
    ap.add_argument("--calibration", required=True, help="training frames (folder or list) for the QDQ form")
    ap.add_argument("--calibration-frames", type=int, default=8)
    ap.add_argument("--test", required=True, help="held-out list file")
    ap.add_argument("--frames", type=int, default=300)
    ap.add_argument("--depth-scale", type=float, default=1000.0, help="depth PNG units per metre")
    args = ap.parse_args(argv)
    import cv2
    if not onnx_runtime_available():
        sys.exit("eval_ort_int8: needs node and onnxruntime-node (%s)" % INSTALL_HINT)
    model = onnx.load(args.model)
    h, w, mean, std = quantize_onnx.model_input(model)
    max_depth = float({p.key: p.value for p in model.metadata_props}["tstdepth.max_depth"])
    base = os.path.dirname(os.path.abspath(args.test))
    with open(args.test) as f:
        pairs = [line.split()[:2] for line in f if line.strip()][:args.frames]
    if not pairs or any(len(p) != 2 for p in pairs):
        sys.exit("eval_ort_int8: %s needs 'rgb_path depth_path' on every line" % args.test)
    with tempfile.TemporaryDirectory() as tmp:
        forms = {"float32": args.model}
        for mode in ("static", "dynamic"):
            forms[mode] = os.path.join(tmp, mode + ".onnx")
            extra = ["--calibration", args.calibration, "--frames", str(args.calibration_frames)] \
                if mode == "static" else []
            quantize_onnx.main(["--model", args.model, "--mode", mode, "--output", forms[mode]] + extra)
        inputs = [quantize_onnx.load_frame(os.path.join(base, rgb), h, w, mean, std) for rgb, _ in pairs]
        try:
            preds = {name: [y[0, 0] for y in run_in_onnx_runtime(path, inputs)]
                     for name, path in forms.items()}
        except RuntimeError as e:
            sys.exit("eval_ort_int8: %s" % e)
    print("%s on %d frames of %s (network %dx%d):" % (os.path.basename(args.model), len(pairs), args.test, h, w))
    for name, ps in preds.items():
        d1, rel, dev = [], [], []
        for (rgb, dep), p, p32 in zip(pairs, ps, preds["float32"]):
            gt = cv2.imread(os.path.join(base, dep), cv2.IMREAD_UNCHANGED)
            if gt is None or gt.ndim != 2:
                sys.exit("eval_ort_int8: %s is not a one-channel depth PNG" % os.path.join(base, dep))
            gt = gt.astype(np.float64) / args.depth_scale
            up = cv2.resize(p, (gt.shape[1], gt.shape[0]), interpolation=cv2.INTER_LINEAR)
            m = metrics(up, gt, (gt > 0) & (gt <= max_depth), 1e-3, max_depth)
            d1.append(m["delta1"])
            rel.append(m["absRel"])
            dev.append(np.abs(p - p32).mean() / p32.mean())
        print("  %-8s d1 %.4f  AbsRel %.4f  mean |depth - float32's| %.2f %% of the mean depth"
              % (name, np.mean(d1), np.mean(rel), 100 * np.mean(dev)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
