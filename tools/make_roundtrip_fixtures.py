#!/usr/bin/python3
# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
"""Round-trip fixtures for the C++ cv::dnn tests and the ONNX Runtime check (not committed).

  /usr/bin/python3 tools/make_roundtrip_fixtures.py --out build/tstdepth_fixtures

For TST and TST-S (random weights + random BN statistics, fixed seeds) writes into DIR:
  <v>_dnn.onnx                         dnn form (custom ops, fused encoder/SFF/head ops), one file
                                       for every size
  <v>_plain_dnn.onnx                   the same without the fused ops (--no-fused-ops), for the
                                       sizes in manifest_plain.txt
  <v>_<H>x<W>.input.npy                1 x 3 x H x W normalised image-like input (float32)
  <v>_<H>x<W>.output.npy               1 x 1 x H x W depth from PyTorch, computed in float64
                                       (the float32 PyTorch model itself is ~1e-4 m away from it)
  <v>_<H>x<W>.output_f32.npy           the same from the float32 PyTorch model
  <v>_<H>x<W>.standard.onnx            standard form at that size (ONNX Runtime), unless --no-standard
  manifest.txt                         one line per case: variant size onnx input output   (dnn form)
  manifest_standard.txt                same for the standard-form files
  manifest_plain.txt                   TST / TST-S plain dnn form at 240x320 and 192x640
  manifest_calibrated.txt              TST-S with a pixel-scale calibration (gain 1.15, width
                                       exponent 0.3: the depth head's scale read off the width) at
                                       240x320, 480x640 and 384x1280
with <v> = tst / tst_s and sizes 240x320, 480x640, 192x640, 384x1280. Paths are relative to DIR.
"""

import argparse
import copy
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import numpy as np  # noqa: E402
import torch  # noqa: E402

from tstdepth.export import build_model, export_model  # noqa: E402
from tstdepth.random_init import image_like  # noqa: E402

VARIANTS = (("TST", "tst", 1), ("TST-S", "tst_s", 2))      # (variant, file prefix, seed)
# The paper's ablations (Table III): "TST w/ self-attn." and "TST w/o Trans.", exported the same way.
ABLATIONS = (("TST", "tst_self", 3, "self"), ("TST", "tst_none", 4, "none"), ("TST-S", "tst_s_self", 5, "self"))
ABLATION_SIZES = ((240, 320), (192, 640))
# A calibrated model (TST output_gain / width_exponent buffers): the scale differs at each width.
CALIBRATED = (("TST-S", "tst_s_calibrated", 6),)
CALIBRATION = {"output_gain": 1.15, "width_exponent": 0.3}
CALIBRATED_SIZES = ((240, 320), (480, 640), (384, 1280))
SIZES = ((240, 320), (480, 640), (192, 640), (384, 1280))


PLAIN_SIZES = ((240, 320), (192, 640))


def make(out, standard=True, sizes=SIZES, variants=VARIANTS, log=print, manifest="manifest.txt",
         fused=True, plain_sizes=(), calibration=None):
    os.makedirs(out, exist_ok=True)
    man, man_std, man_plain = [], [], []
    for variant, prefix, seed, *attention in variants:
        t0 = time.time()
        attention = attention[0] if attention else "cross"
        model = build_model(variant, attention=attention, seed=seed, random_bn_stats=True)
        for name, value in (calibration or {}).items():
            getattr(model, name).fill_(value)
        model64 = copy.deepcopy(model).double()
        dnn_name = "%s_dnn.onnx" % prefix
        export_model(model, os.path.join(out, dnn_name), "dnn", size=(480, 640), fused=fused)
        plain_name = "%s_plain_dnn.onnx" % prefix
        if plain_sizes:
            export_model(model, os.path.join(out, plain_name), "dnn", size=(480, 640), fused=False)
        for i, (h, w) in enumerate(sizes):
            base = "%s_%dx%d" % (prefix, h, w)
            x = image_like((1, 3, h, w), 100 * seed + i)
            with torch.no_grad():
                y64 = model64(torch.from_numpy(x).double()).numpy().astype(np.float32)
                y32 = model(torch.from_numpy(x)).numpy()
            np.save(os.path.join(out, base + ".input.npy"), np.ascontiguousarray(x, dtype=np.float32))
            np.save(os.path.join(out, base + ".output.npy"), np.ascontiguousarray(y64))
            np.save(os.path.join(out, base + ".output_f32.npy"), np.ascontiguousarray(y32))
            size = "%dx%d" % (h, w)
            label = variant if attention == "cross" else "%s/%s" % (variant, attention)
            man.append("%s %s %s %s %s" % (label, size, dnn_name, base + ".input.npy", base + ".output.npy"))
            if (h, w) in plain_sizes:
                man_plain.append("%s/plain %s %s %s %s" % (label, size, plain_name, base + ".input.npy",
                                                          base + ".output.npy"))
            if standard:
                std_name = base + ".standard.onnx"
                export_model(model, os.path.join(out, std_name), "standard", size=(h, w))
                man_std.append("%s %s %s %s %s" % (variant, size, std_name, base + ".input.npy",
                                                   base + ".output.npy"))
            log("%s %s: depth mean %.2f std %.2f m, |f32 - f64| max %.2e m"
                % (variant, size, y64.mean(), y64.std(), np.abs(y32 - y64).max()))
        log("%s done in %.1f s" % (variant, time.time() - t0))
    with open(os.path.join(out, manifest), "w") as f:
        f.write("\n".join(man) + "\n")
    if standard:
        with open(os.path.join(out, "manifest_standard.txt"), "w") as f:
            f.write("\n".join(man_std) + "\n")
    if plain_sizes:
        with open(os.path.join(out, "manifest_plain.txt"), "w") as f:
            f.write("\n".join(man_plain) + "\n")
    return man, man_std


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True)
    ap.add_argument("--no-standard", action="store_true", help="skip the standard-form (ORT) files")
    args = ap.parse_args(argv)
    torch.set_num_threads(2)
    import warnings
    warnings.filterwarnings("ignore")
    make(args.out, standard=not args.no_standard, plain_sizes=PLAIN_SIZES)
    make(args.out, standard=False, sizes=ABLATION_SIZES, variants=ABLATIONS, manifest="manifest_ablation.txt")
    make(args.out, standard=False, sizes=CALIBRATED_SIZES, variants=CALIBRATED,
         manifest="manifest_calibrated.txt", calibration=CALIBRATION)
    return 0


if __name__ == "__main__":
    sys.exit(main())
