#!/usr/bin/python3
# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
"""Export TST / TST-S to ONNX.

  /usr/bin/python3 tools/export_onnx.py --variant TST --output tst.onnx                # dnn form
  /usr/bin/python3 tools/export_onnx.py --variant TST-S --form standard --size 480x640 --output s.onnx

--form dnn       tstdepth custom ops (doc/custom_ops.md), dynamic N/H/W: one file for every size.
                 --fused-ops (default) also writes the encoder blocks, SFFs and the depth head as
                 the fused ops of doc/custom_ops.md §5-7 (fast in cv::dnn); --no-fused-ops keeps
                 them as plain Conv/BatchNormalization/Relu/... nodes.
--form standard  standard ONNX ops only (ONNX Runtime), fixed 1 x 3 x H x W given by --size.
Without --checkpoint the weights are random (--seed); --random-bn-stats additionally randomises
BN statistics/affines and spreads the output over (0, max_depth) (used by all test fixtures).
"""

import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import torch  # noqa: E402

from tstdepth.export import KITTI_FOCAL_PER_SIZE, NYU_FOCAL_PER_SIZE, build_model, export_model, op_histogram  # noqa: E402
from tstdepth.model import TRAIN_SIZE  # noqa: E402


def parse_focal(s):
    if s.lower() in ("nyu", "kitti"):
        return NYU_FOCAL_PER_SIZE if s.lower() == "nyu" else KITTI_FOCAL_PER_SIZE
    try:
        fx, fy = (float(v) for v in s.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError("expected FXW,FYH (fx / width, fy / height), e.g. 0.8107,1.0822")
    if not (fx > 0 and fy > 0):
        raise argparse.ArgumentTypeError("focal lengths must be > 0")
    return fx, fy


def parse_size(s):
    try:
        h, w = s.lower().split("x")
        return int(h), int(w)
    except ValueError:
        raise argparse.ArgumentTypeError("size must be HxW, e.g. 480x640")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--variant", choices=["TST", "TST-S"], default="TST")
    ap.add_argument("--output", required=True)
    ap.add_argument("--checkpoint", help="PyTorch state_dict of tstdepth.model.TST (optionally under 'state_dict'/'model')")
    ap.add_argument("--form", choices=["dnn", "standard"], default="dnn")
    ap.add_argument("--size", type=parse_size, default=(480, 640),
                    help="HxW: fixed input size of the standard form; tracing size of the dnn form")
    ap.add_argument("--default-size", type=parse_size, default=None,
                    help="HxW recorded as tstdepth.input_size, DepthEstimator's default input size "
                         "(default: 480x640; use the training resolution)")
    ap.add_argument("--attention", choices=["cross", "self", "none"], default="cross")
    ap.add_argument("--attn-scale", type=float, default=None,
                    help="multiplier of q^T k (default 1.0 = TopFormer; 0.25 = 1/sqrt(key_dim))")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--random-bn-stats", action="store_true")
    ap.add_argument("--max-depth", type=float, default=10.0)
    ap.add_argument("--opset", type=int, default=11, choices=[11, 13])
    ap.add_argument("--camera-focal", type=parse_focal, default=NYU_FOCAL_PER_SIZE, metavar="FXW,FYH",
                    help="the training camera's fx / width and fy / height, recorded for DepthEstimator's "
                         "intrinsics mapping, or nyu / kitti (default: NYU Depth V2's Kinect, %.4f,%.4f; "
                         "kitti: KITTI's P2, %.4f,%.4f, the street models')" % (NYU_FOCAL_PER_SIZE + KITTI_FOCAL_PER_SIZE))
    ap.add_argument("--fused-ops", dest="fused", action="store_true", default=True,
                    help="dnn form: fused InvertedResidual / SelectiveFeatureFusion / DepthHead ops (default)")
    ap.add_argument("--no-fused-ops", dest="fused", action="store_false",
                    help="dnn form: plain ops for the encoder blocks, SFFs and head")
    args = ap.parse_args(argv)
    torch.set_num_threads(2)

    model = build_model(args.variant, args.attention, args.max_depth, args.attn_scale, args.checkpoint,
                        args.seed, args.random_bn_stats)
    m = export_model(model, args.output, args.form, args.size, args.opset,
                     train_size=args.default_size or TRAIN_SIZE, fused=args.fused, focal_per_size=args.camera_focal)
    print("wrote %s (%s, form %s, attention %s, opset %d, %d initializers)"
          % (args.output, args.variant, args.form, args.attention, args.opset, len(m.graph.initializer)))
    print("ops: " + ", ".join("%s x%d" % kv for kv in op_histogram(m).items()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
