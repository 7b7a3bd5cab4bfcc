# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
"""How much of a model's size-dependent metric scale comes from its BatchNorm statistics.

  /usr/bin/python3 tools/probe_bn_scale.py --variant TST --checkpoint models/tst.pt \\
      --list data/synth_v2/val/list.txt --frames 60 \\
      --stats-list data/synth_v2/train101/list.txt --stats-frames 160 --sizes 240x320,480x640

Prints, at each size of --sizes, the mean and spread over --list's frames of log(median(gt / pred)),
first with the model's own BatchNorm running statistics, then with them re-estimated on
--stats-list's frames (training frames) at each size in turn. A mean that goes to ~0 at the size
the statistics were taken at says the bias is the train / eval mismatch of BatchNorm (then
--freeze-bn fine-tuning is the fix; doc/training.md §10). Writes nothing but --json.
"""

import argparse
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import torch  # noqa: E402

from calibrate_scale import EvenlySpaced, parse_sizes  # noqa: E402
from tstdepth.bn_statistics import reestimate_bn_statistics  # noqa: E402
from tstdepth.calibration import measure_log_scales  # noqa: E402
from tstdepth.export import build_model  # noqa: E402
from tstdepth.train.datasets import DEPTH_SCALES, ListDataset  # noqa: E402


def probe(model, frames, stats_frames, sizes, max_depth, log):
    """{"own": {size: {"mean", "std"}}, "stats_at_<size>": {...}, ...} of log(gt / pred)."""
    def measure(m):
        out = {}
        for s in sizes:
            x = measure_log_scales(m, frames, s, max_depth=max_depth)
            out["%dx%d" % tuple(s)] = {"mean": float(x.mean()), "std": float(x.std()), "frames": int(x.size)}
        return out

    def show(tag, r):
        log("%-22s %s" % (tag, "  ".join("%s %+.3f (std %.3f)" % (k, v["mean"], v["std"]) for k, v in r.items())))

    report = {"own": measure(model)}
    show("own statistics:", report["own"])
    for s in sizes:
        key = "stats_at_%dx%d" % tuple(s)
        report[key] = measure(reestimate_bn_statistics(model, stats_frames, s))
        show("statistics at %dx%d:" % tuple(s), report[key])
    return report


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--variant", choices=["TST", "TST-S"], default="TST")
    ap.add_argument("--checkpoint", required=True, help="the trained model (state_dict, or under 'model')")
    ap.add_argument("--list", required=True, help="'rgb depth' list of the frames measured (e.g. validation)")
    ap.add_argument("--stats-list", required=True, help="'rgb depth' list of the frames the statistics come from (training)")
    ap.add_argument("--depth-encoding", choices=sorted(DEPTH_SCALES), default="mm")
    ap.add_argument("--frames", type=int, default=60, help="measured frames, evenly spread (0: all)")
    ap.add_argument("--stats-frames", type=int, default=160, help="statistics frames, evenly spread (0: all)")
    ap.add_argument("--sizes", type=parse_sizes, default=parse_sizes("240x320,480x640"))
    ap.add_argument("--max-depth", type=float, default=10.0, help="ground truth beyond it is ignored (m)")
    ap.add_argument("--json", help="write the numbers here")
    ap.add_argument("--threads", type=int, default=2)
    args = ap.parse_args(argv)
    torch.set_num_threads(args.threads)
    try:
        model = build_model(args.variant, checkpoint=args.checkpoint)
        frames = EvenlySpaced(ListDataset(args.list, depth_encoding=args.depth_encoding), args.frames)
        stats = EvenlySpaced(ListDataset(args.stats_list, depth_encoding=args.depth_encoding), args.stats_frames)
        report = probe(model, frames, stats, args.sizes, args.max_depth, print)
    except (IOError, OSError, ValueError, RuntimeError) as e:
        print("probe_bn_scale: %s" % e, file=sys.stderr)
        return 1
    if args.json:
        with open(args.json, "w") as f:
            json.dump(report, f, indent=1, sort_keys=True)
            f.write("\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
