# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
"""Command-line options of tools/train.py and the per-dataset defaults they fall back to."""

import argparse
import os

from .datasets import PRESETS
from .metrics import PROTOCOLS


def _hw(s):
    if s is None or s.lower() in ("", "none", "off"):
        return "none"
    try:
        h, w = s.lower().split("x")
        int(h), int(w)
    except ValueError:
        raise argparse.ArgumentTypeError("expected HxW, e.g. 240x320 (or 'none')")
    return s.lower()


def _hw_list(s):
    parts = [_hw(p) for p in str(s).split(",")]
    if len(parts) > 1 and "none" in parts:
        raise argparse.ArgumentTypeError("'none' cannot be one of several sizes")
    return ",".join(parts)


def _scales(s):
    out = []
    bad = argparse.ArgumentTypeError("expected HxW[:CHxCW],..., e.g. 240x320:224x288,480x640:448x576")
    for part in str(s).split(","):
        size, _, crop = part.partition(":")
        try:
            if _hw(size) == "none" or (crop and _hw(crop) == "none"):
                raise bad
        except argparse.ArgumentTypeError:
            raise bad
        out.append(part.lower())
    return ",".join(out)


def _stop_range(s):
    try:
        lo, hi = (float(x) for x in str(s).split(","))
    except ValueError:
        raise argparse.ArgumentTypeError("expected LO,HI in stops, e.g. -1.5,0.5, not '%s'" % s)
    if not (-4.0 <= lo <= hi <= 4.0):
        raise argparse.ArgumentTypeError("expected -4 <= LO <= HI <= 4 stops, not '%s'" % s)
    return (lo, hi)


def _probability(s):
    try:
        p = float(s)
    except ValueError:
        p = float("nan")
    if not 0.0 <= p <= 1.0:
        raise argparse.ArgumentTypeError("expected a probability in [0, 1], e.g. 0.5, not '%s'" % s)
    return p


def _seed(s):
    # numpy's generators take no negative seed: refused here, before any work, not mid-run
    try:
        v = int(s)
    except ValueError:
        v = -1
    if v < 0:
        raise argparse.ArgumentTypeError("expected a whole number >= 0, not '%s'" % s)
    return v


def _floats(s):
    try:
        v = [float(x) for x in str(s).split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError("expected numbers separated by commas, e.g. 0.7,0.3")
    if any(x < 0 for x in v) or sum(v) <= 0:
        raise argparse.ArgumentTypeError("weights must be >= 0 and not all 0")
    return v


def build_parser():
    ap = argparse.ArgumentParser(
        prog="tools/train.py", formatter_class=argparse.ArgumentDefaultsHelpFormatter,
        description="Train TST / TST-S with the paper's recipe (doc/training.md). "
                    "Multi-process: torchrun --nproc_per_node=N tools/train.py ...")
    g = ap.add_argument_group("data")
    g.add_argument("--dataset", choices=sorted(PRESETS), default="synth",
                   help="sets the defaults of --depth-encoding --max-depth --crop --resize --eval-protocol")
    g.add_argument("--train-list", help="list.txt ('rgb depth [focal]' lines) or NYU labeled .mat")
    g.add_argument("--val-list", help="validation list or .mat")
    g.add_argument("--data-root", help="root of the RGB paths (default: the list's folder)")
    g.add_argument("--gt-root", help="root of the depth paths (default: --data-root)")
    g.add_argument("--val-data-root")
    g.add_argument("--val-gt-root")
    g.add_argument("--train-indices", help="1-based frame indices file, for a .mat")
    g.add_argument("--val-indices", help="1-based frame indices file, for a .mat (e.g. the 654 Eigen test frames)")
    g.add_argument("--depth-encoding", choices=["mm", "kitti"], help="16-bit depth / 1000 or / 256")
    g.add_argument("--resize", type=_hw, help="resize the whole frame (and depth) to HxW first (KITTI: 384x1280)")
    g.add_argument("--crop", type=_hw, help="random crop HxW (NYU style 448x576)")
    g.add_argument("--train-size", type=_hw, help="resize the crop to this network input size, e.g. 240x320")
    g.add_argument("--val-size", type=_hw_list, help="network input size(s) for validation, e.g. 240x320,480x640: a model is chosen by the mean d1 over them (default: train size, else the frame)")
    g.add_argument("--scales", type=_scales, metavar="HxW[:CHxCW],...",
                   help="multi-scale training: each batch resizes whole frames to one of these sizes and crops "
                        "CHxCW there, e.g. 240x320:224x288,480x640:448x576 (replaces --resize / --crop / --train-size)")
    g.add_argument("--scale-weights", type=_floats, help="how often each of --scales is drawn, e.g. 0.7,0.3 (default: equal)")
    g.add_argument("--sim2real-augment", action="store_true",
                   help="also add camera effects to the frames (white balance, noise, blur, vignetting, JPEG)")
    g.add_argument("--exposure-stops", type=_stop_range, metavar="LO,HI",
                   help="with --sim2real-augment: every frame re-exposed by U(LO, HI) stops in linear light, "
                        "e.g. --exposure-stops=-1.5,0.5 (with '=', as the value starts with '-'; the renderer "
                        "meters about a stop brighter than a camera's 18 %% grey)")
    g.add_argument("--rand-conv", type=_probability, default=0.0, metavar="P",
                   help="with probability P per frame, blend it with a random convolution of itself "
                        "(RandConv: kernel 1-7 px, the result matched to the frame's channel means and "
                        "deviations; texture and colour mapping change, shapes stay); default 0 (off)")
    g.add_argument("--registration", type=_probability, default=0.0, metavar="P",
                   help="with probability P per frame, black it out where a colour camera registered to a "
                        "depth camera sees nothing (Kinect v2 style: top, bottom and side bands, occlusion "
                        "shadows beside depth edges; dark holes with invalid depth); default 0 (off)")
    g.add_argument("--no-augment", action="store_true", help="no flip / colour / CutDepth (crops stay)")
    g.add_argument("--cutdepth-p", type=float, default=0.25)
    g.add_argument("--workers", type=int, default=2, help="DataLoader worker processes per training process")

    g = ap.add_argument_group("model")
    g.add_argument("--variant", choices=["TST", "TST-S"], default="TST")
    g.add_argument("--max-depth", type=float, help="output range (sigmoid * max depth); 10 NYU, 80 KITTI")
    g.add_argument("--attention", choices=["cross", "self", "none"], default="cross")
    g.add_argument("--attn-scale", type=float, default=None)
    g.add_argument("--init-weights", help="start from these weights (a checkpoint or state_dict)")

    g = ap.add_argument_group("optimisation (paper: Adam 0.9/0.99, lr 3e-4, T0 10, T_mult 2, gamma 0.5)")
    g.add_argument("--epochs", type=int, default=200, help="total epochs (constant phase + scheduled phase)")
    g.add_argument("--constant-epochs", type=int, default=100, help="epochs at the constant lr before the schedule")
    g.add_argument("--batch-size", type=int, default=8, help="per process")
    g.add_argument("--lr", type=float, default=3e-4)
    g.add_argument("--beta1", type=float, default=0.9)
    g.add_argument("--beta2", type=float, default=0.99)
    g.add_argument("--adam-eps", type=float, default=1e-8)
    g.add_argument("--weight-decay", type=float, default=0.0)
    g.add_argument("--t0", type=float, default=10)
    g.add_argument("--t-mult", type=float, default=2)
    g.add_argument("--gamma", type=float, default=0.5, help="peak lr factor at each restart")
    g.add_argument("--min-lr", type=float, default=0.0)
    g.add_argument("--warmup-epochs", type=float, default=0.0, help="linear warm-up at the start of each cycle")
    g.add_argument("--lr-step", choices=["iter", "epoch"], default="iter")
    g.add_argument("--loss", choices=["glpdepth", "bts"], default="glpdepth",
                   help="SILog preset: glpdepth lambda 0.5 scale 1; bts lambda 0.85 scale 10")
    g.add_argument("--loss-lambda", type=float)
    g.add_argument("--loss-scale", type=float)
    g.add_argument("--loss-min-depth", type=float, default=0.0, help="valid training pixels: gt > this")
    g.add_argument("--clip-grad", type=float, default=0.0, help="gradient-norm clipping (0 = off)")
    g.add_argument("--freeze-bn", action="store_true",
                   help="BatchNorm normalises with its running statistics during training too and does not "
                        "update them (its scale and shift still learn): the network is trained as it is "
                        "deployed. For multi-scale fine-tuning, where each batch has one pixel scale and the "
                        "running statistics are the mixture of all (doc/training.md §10)")

    g = ap.add_argument_group("validation")
    g.add_argument("--eval-protocol", choices=PROTOCOLS, help="crop: range (none), nyu (Eigen), kitti_garg, kitti_eigen")
    g.add_argument("--eval-min-depth", type=float, default=1e-3)
    g.add_argument("--eval-max-depth", type=float, help="default --max-depth")
    g.add_argument("--val-every", type=int, default=1, help="validate every N epochs (and after the last)")
    g.add_argument("--val-batch-size", type=int, default=4)

    g = ap.add_argument_group("run")
    g.add_argument("--output", default="runs/train", help="checkpoints, history.json, curves.png, exports")
    g.add_argument("--resume", help="checkpoint to continue from; 'auto' = OUTPUT/last.pt if it exists")
    g.add_argument("--seed", type=_seed, default=0,
                   help="the crops, augmentations and batch order (>= 0; the weights' init too when not --init-weights)")
    g.add_argument("--threads", type=int, help="torch threads per process (default: cores / processes)")
    g.add_argument("--channels-last", action="store_true",
                   help="NHWC tensors for oneDNN's convolutions (same numbers; on this loaded 2-core machine "
                        "A/B runs were within noise, so it is off by default)")
    g.add_argument("--bf16", action="store_true",
                   help="run the training forward (and so the backward) in bfloat16 autocast; weights, loss "
                        "and Adam stay float32, validation runs in float32 (doc/training.md §7.1: 1.6x the "
                        "images/s of the v2 loop on an AVX512-BF16 CPU; for fine-tuning trained weights)")
    g.add_argument("--device", choices=["auto", "cpu", "cuda"], default="auto")
    g.add_argument("--time-budget-minutes", type=float, help="stop cleanly (checkpoint) after this much time")
    g.add_argument("--max-steps", type=int, help="stop (checkpoint) after this many steps in this invocation")
    g.add_argument("--keep-every", type=int, default=0, help="also keep epoch_NNNN.pt every N epochs")
    g.add_argument("--no-export", action="store_true", help="no ONNX export at the end")
    g.add_argument("--export-name", help="file stem of the exports (default: tst / tst-s)")
    g.add_argument("--export-size", type=_hw, help="HxW of the standard-form export (default: val/train size)")
    g.add_argument("--no-progress", dest="progress", action="store_false")
    g.add_argument("--log-every", type=int, default=0, metavar="BATCHES",
                   help="also log the running loss, lr and images/s every N batches (0 = off; for runs in "
                        "the background, whose log otherwise has a line per epoch only)")
    g.add_argument("--benchmark", type=int, metavar="STEPS",
                   help="time STEPS training steps on random tensors of --train-size (no data) and exit")
    return ap


def finalize(args):
    """Fills the dataset defaults and normalises 'none' sizes to None."""
    p = PRESETS[args.dataset]
    for key in ("depth_encoding", "max_depth", "crop", "resize", "train_size", "eval_protocol"):
        if getattr(args, key) is None:
            v = p[key]
            setattr(args, key, "%dx%d" % v if isinstance(v, tuple) else v)
    for key in ("crop", "resize", "train_size", "val_size", "export_size"):
        if getattr(args, key) == "none":
            setattr(args, key, None)
    if args.scales:
        n = len(args.scales.split(","))
        if args.scale_weights is not None and len(args.scale_weights) != n:
            raise SystemExit("--scale-weights needs %d numbers, one per --scales entry" % n)
        args.resize = args.crop = args.train_size = None
    elif args.scale_weights is not None:
        raise SystemExit("--scale-weights needs --scales")
    if getattr(args, "exposure_stops", None) is not None and not args.sim2real_augment:
        raise SystemExit("--exposure-stops is one of the camera effects: give --sim2real-augment too")
    if args.epochs < 0 or args.constant_epochs < 0:
        raise SystemExit("epochs must be >= 0")
    if args.log_every < 0:
        raise SystemExit("--log-every must be >= 0 (0 = off), not %d" % args.log_every)
    if args.resume == "auto":
        path = os.path.join(args.output, "last.pt")
        args.resume = path if os.path.exists(path) else None
    return args


def parse(argv=None):
    return finalize(build_parser().parse_args(argv))
