#!/usr/bin/python3
# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
"""Fit a trained TST's pixel-scale calibration (tstdepth/calibration.py) and save the checkpoint.

  /usr/bin/python3 tools/calibrate_scale.py --variant TST --checkpoint models/tst.pt \\
      --list data/synth_v2/train101/list.txt --frames 300 --sizes 240x320,480x640 \\
      --output models/tst.pt --report models/training/tst_calibration.json

The frames are resized whole to each size (the estimator's field of view); the ground truth stays
at its own resolution. Use training frames, never the validation (it chooses models), test or real
frames. The output is the model's state_dict with the fitted output_gain / width_exponent; export
it with tools/export_onnx.py as usual.
"""

import argparse
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import torch  # noqa: E402

from tstdepth.calibration import calibrate  # noqa: E402
from tstdepth.export import build_model  # noqa: E402
from tstdepth.train.datasets import DEPTH_SCALES, ListDataset  # noqa: E402
from tstdepth.train.trainer import parse_hw  # noqa: E402


class EvenlySpaced:
    """``count`` frames spread evenly over ``source`` (all of them when count <= 0 or >= its length)."""

    def __init__(self, source, count):
        n = len(source)
        step = 1.0 if count <= 0 or count >= n else n / float(count)
        self.source = source
        self.indices = sorted({int(i * step) for i in range(n if step == 1.0 else count)})

    def __len__(self):
        return len(self.indices)

    def __getitem__(self, i):
        return self.source[self.indices[i]]


def parse_sizes(s):
    try:
        sizes = [parse_hw(p) for p in s.split(",")]
        if all(h > 0 and w > 0 for h, w in sizes):
            return sizes
    except (TypeError, ValueError):
        pass
    raise argparse.ArgumentTypeError("sizes must be positive HxW[,HxW...], e.g. 240x320,480x640; got %r" % s)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--variant", choices=["TST", "TST-S"], default="TST")
    ap.add_argument("--checkpoint", required=True, help="the trained model (state_dict, or under 'model')")
    ap.add_argument("--list", required=True, help="'rgb depth' list of training frames")
    ap.add_argument("--depth-encoding", choices=sorted(DEPTH_SCALES), default="mm")
    ap.add_argument("--frames", type=int, default=300, help="frames used, evenly spread (0: all)")
    ap.add_argument("--sizes", type=parse_sizes, default=parse_sizes("240x320,480x640"))
    ap.add_argument("--max-depth", type=float, default=10.0, help="ground truth beyond it is ignored (m)")
    ap.add_argument("--output", required=True, help="where the calibrated state_dict goes")
    ap.add_argument("--report", help="JSON of the fit and the per-size scales before / after")
    ap.add_argument("--threads", type=int, default=2)
    args = ap.parse_args(argv)
    torch.set_num_threads(args.threads)
    try:
        model = build_model(args.variant, checkpoint=args.checkpoint)
        source = EvenlySpaced(ListDataset(args.list, depth_encoding=args.depth_encoding), args.frames)
        report = calibrate(model, source, args.sizes, max_depth=args.max_depth, log=print)
    except (IOError, OSError, ValueError, RuntimeError) as e:
        print("calibrate_scale: %s" % e, file=sys.stderr)
        return 1
    print("calibration: gain %.4f, width exponent %+.4f (reference width %g)"
          % (report["gain"], report["exponent"], float(model.scale_reference_width)))
    torch.save(model.state_dict(), args.output)
    if args.report:
        report.update({"variant": args.variant, "list": os.path.relpath(args.list), "frames": len(source),
                       "checkpoint": os.path.relpath(args.checkpoint)})
        with open(args.report, "w") as f:
            json.dump(report, f, indent=1, sort_keys=True)
            f.write("\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
