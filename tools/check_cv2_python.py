#!/usr/bin/python3
# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
"""Dev check: import the tstdepth ONNX files into OpenCV (python3-opencv, cv2.dnn) with the
numpy custom layers of tools/tstdepth/cv2_python_layers.py and compare with the expected outputs.

  /usr/bin/python3 tools/check_cv2_python.py [--layers test/data/layers] [--roundtrip DIR]
                                             [--model-check] [--tol-layers 1e-5] [--tol 1e-3]

--layers     every case of a make_layer_fixtures.py directory (max abs error <= --tol-layers)
--roundtrip  every line of DIR/manifest.txt of make_roundtrip_fixtures.py (max <= --tol [m]),
             and of DIR/manifest_standard.txt if present (standard form, plain cv2.dnn)
--model-check  exports TST and TST-S (dnn form, random BN stats) here and compares cv2.dnn with
             the float32 and float64 PyTorch model at 240x320 and 480x640, batch 1 and 2.
This checks the exporter and the contract, not the C++ layers (those have their own tests).
"""

import argparse
import copy
import os
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

import numpy as np  # noqa: E402
import cv2  # noqa: E402
import onnx  # noqa: E402

from tstdepth import cv2_python_layers  # noqa: E402


def run_net(path, inputs):
    cv2_python_layers.register()
    net = cv2.dnn.readNetFromONNX(path)
    names = [i.name for i in onnx.load(path).graph.input]
    for n, x in zip(names, inputs):
        net.setInput(np.ascontiguousarray(x, dtype=np.float32), n)
    return net.forward()


def check_layers(d, tol):
    bad = 0
    names = sorted(f[:-5] for f in os.listdir(d) if f.endswith(".onnx"))
    for name in names:
        ins = []
        while os.path.exists(os.path.join(d, "%s.input%d.npy" % (name, len(ins)))):
            ins.append(np.load(os.path.join(d, "%s.input%d.npy" % (name, len(ins)))))
        ref = np.load(os.path.join(d, name + ".output.npy"))
        y = run_net(os.path.join(d, name + ".onnx"), ins)
        err = np.abs(y - ref).max() if y.shape == ref.shape else np.inf
        ok = err <= tol
        bad += not ok
        print("%s layers/%-18s %-14s max abs err %.2e" % ("ok  " if ok else "FAIL", name, "x".join(map(str, y.shape)), err))
    return bad, len(names)


def check_roundtrip(d, tol, manifest="manifest.txt"):
    bad = n = 0
    for line in open(os.path.join(d, manifest)):
        if not line.strip():
            continue
        variant, size, model, inp, out = line.split()
        y = run_net(os.path.join(d, model), [np.load(os.path.join(d, inp))])
        ref = np.load(os.path.join(d, out))
        err = np.abs(y - ref) if y.shape == ref.shape else np.array([np.inf])
        ok = err.max() <= tol
        bad += not ok
        n += 1
        print("%s %-5s %-8s %-24s max abs err %.2e m, mean %.2e m"
              % ("ok  " if ok else "FAIL", variant, size, model, err.max(), err.mean()))
    return bad, n


def model_check(tol):
    import warnings
    warnings.filterwarnings("ignore")
    import torch
    torch.set_num_threads(2)
    from tstdepth.export import build_model, export_model
    from tstdepth.random_init import image_like
    bad = n = 0
    tmp = tempfile.mkdtemp(prefix="tstdepth_cv2_")
    for variant in ("TST", "TST-S"):
        for attention in ("cross", "self", "none"):
            model = build_model(variant, attention, seed=3, random_bn_stats=True)
            m64 = copy.deepcopy(model).double()
            path = os.path.join(tmp, "%s_%s.onnx" % (variant, attention))
            export_model(model, path, "dnn", size=(480, 640))
            cases = [((240, 320), 1), ((480, 640), 1)] if attention == "cross" else [((240, 320), 1)]
            if attention == "cross":
                cases.append(((240, 320), 2))
            for (h, w), nb in cases:
                x = image_like((nb, 3, h, w), 11)
                with torch.no_grad():
                    y32 = model(torch.from_numpy(x)).numpy()
                    y64 = m64(torch.from_numpy(x).double()).numpy()
                y = run_net(path, [x])
                e32, e64 = np.abs(y - y32).max(), np.abs(y - y64).max()
                ok = e64 <= tol and y.shape == y32.shape
                bad += not ok
                n += 1
                print("%s %-5s %-5s N=%d %dx%d  cv2-torch32 %.2e m  cv2-torch64 %.2e m  torch32-torch64 %.2e m"
                      % ("ok  " if ok else "FAIL", variant, attention, nb, h, w, e32, e64, np.abs(y32 - y64).max()))
    return bad, n


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--layers", default=os.path.join(HERE, "..", "test", "data", "layers"))
    ap.add_argument("--roundtrip")
    ap.add_argument("--model-check", action="store_true")
    ap.add_argument("--tol-layers", type=float, default=1e-5)
    ap.add_argument("--tol", type=float, default=1e-3)
    args = ap.parse_args(argv)
    cv2.setLogLevel(2) if hasattr(cv2, "setLogLevel") else None
    bad = total = 0
    if args.layers and os.path.isdir(args.layers):
        b, n = check_layers(args.layers, args.tol_layers)
        bad, total = bad + b, total + n
    if args.roundtrip:
        b, n = check_roundtrip(args.roundtrip, args.tol)
        bad, total = bad + b, total + n
        if os.path.exists(os.path.join(args.roundtrip, "manifest_standard.txt")):
            # the standard form needs no custom layer: plain cv2.dnn
            b, n = check_roundtrip(args.roundtrip, args.tol, "manifest_standard.txt")
            bad, total = bad + b, total + n
    if args.model_check:
        b, n = model_check(args.tol)
        bad, total = bad + b, total + n
    print("cv2 %s: %d of %d checks failed" % (cv2.__version__, bad, total))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
