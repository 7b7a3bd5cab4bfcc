#!/usr/bin/python3
# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
"""Runs the standard-form ONNX files through ONNX Runtime (tools/ort/run_ort.js) and compares
the depth with PyTorch.

  /usr/bin/python3 tools/check_ort.py [--dir DIR] [--tol 1e-4] [--mean-tol 2e-5]

DIR is a tools/make_roundtrip_fixtures.py output (manifest_standard.txt); without --dir the
fixtures are generated into a temporary directory first. The reference is the float64 PyTorch
forward of the same float32 weights; the float32 PyTorch model itself is 1e-4..5e-4 m (max) away
from it on these random nets, so the default max tolerance is 1e-3 m (1e-4 of max_depth) and the
mean absolute error must stay below 2e-5 m. Exit status 0: all passed or skipped (node or
onnxruntime-node missing: message "SKIP"), 1: a comparison failed, 2: an error.
"""

import argparse
import os
import shutil
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

import numpy as np  # noqa: E402

from tstdepth.ort_runner import INSTALL_HINT, onnx_runtime_available, run_in_onnx_runtime  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--dir")
    ap.add_argument("--tol", type=float, default=1e-4, help="max abs error [m]")
    ap.add_argument("--mean-tol", type=float, default=2e-5, help="mean abs error [m]")
    ap.add_argument("--threads", type=int, default=2)
    args = ap.parse_args(argv)

    if not onnx_runtime_available():
        print("SKIP: node or onnxruntime-node missing; install nodejs, then: " + INSTALL_HINT)
        return 0

    tmp = None
    d = args.dir
    if d is None or not os.path.exists(os.path.join(d, "manifest_standard.txt")):
        import warnings
        warnings.filterwarnings("ignore")
        import torch
        torch.set_num_threads(2)
        from make_roundtrip_fixtures import make
        if d is None:
            tmp = d = tempfile.mkdtemp(prefix="tstdepth_ort_")
        make(d, standard=True)
    failed = 0
    try:
        with open(os.path.join(d, "manifest_standard.txt")) as f:
            cases = [ln.split() for ln in f if ln.strip()]
        for variant, size, model, inp, ref in cases:
            try:
                y = run_in_onnx_runtime(os.path.join(d, model), [np.load(os.path.join(d, inp))],
                                        threads=args.threads)[0]
            except RuntimeError as e:
                print("FAIL %s %s: %s" % (variant, size, e))
                failed += 1
                continue
            yref = np.load(os.path.join(d, ref))
            if y.shape != yref.shape:
                print("FAIL %s %s: shape %s, expected %s" % (variant, size, y.shape, yref.shape))
                failed += 1
                continue
            err = np.abs(y.astype(np.float64) - yref)
            # Same bound as the C++ round trip: --tol (1e-4 m), or 1.5x PyTorch's own float32 error
            # against the float64 reference where that is larger (no float32 engine does better).
            f32 = os.path.join(d, ref.replace(".npy", "_f32.npy"))
            torch_err = np.abs(np.load(f32).astype(np.float64) - yref).max() if os.path.exists(f32) else 0.0
            ok = err.max() <= max(args.tol, 1.5 * torch_err) and err.mean() <= args.mean_tol
            failed += not ok
            print("%s %-5s %-8s max abs err %.2e m (torch32 %.2e m), mean %.2e m"
                  % ("ok  " if ok else "FAIL", variant, size, err.max(), torch_err, err.mean()))
    finally:
        if tmp:
            shutil.rmtree(tmp, ignore_errors=True)
    print("%d of %d ONNX Runtime comparisons failed" % (failed, len(cases)))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
