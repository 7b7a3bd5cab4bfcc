#!/usr/bin/python3
# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
"""The int8 forms of a standard-op export for ONNX Runtime (the peers of PRECISION_INT8).

  /usr/bin/python3 tools/quantize_onnx.py --model models/tst_standard_480x640.onnx \\
      --calibration data/synth_v2/train101 [--frames 8] --output tst_qdq_480x640.onnx
  /usr/bin/python3 tools/quantize_onnx.py --model M.onnx --mode dynamic --output M_int8.onnx

--mode static (default): QuantizeLinear/DequantizeLinear pairs with activation ranges calibrated
                 on --frames images (tools/tstdepth/onnx_qdq.py); ONNX Runtime runs it as
                 QLinearConv. The calibration is stored in the model itself (the Q/DQ scales),
                 and its source in the metadata (tstdepth.int8_calibration).
--mode dynamic:  ConvInteger with activations quantised at run time (tools/tstdepth/onnx_int8.py).
--calibration: a folder searched recursively for rgb_*.png / rgb_*.jpg (tstdepth_synth's
output), or a list file ('rgb_path [depth_path]' per line, relative to the list's folder). Use
synthetic frames; the real frames are for evaluation only. Each image is resized (area) to the
model's fixed input size and normalised with the mean / std of its metadata.
Needs node and tools/ort/node_modules (cd tools/ort && ONNXRUNTIME_NODE_INSTALL=skip npm ci) for
--mode static. Exit status 0: written, 2: bad arguments or inputs (the message says which).
"""

import argparse
import glob
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

import numpy as np  # noqa: E402
import onnx  # noqa: E402


def fail(msg):
    print("quantize_onnx: " + msg, file=sys.stderr)
    sys.exit(2)


def calibration_images(source, frames):
    if os.path.isdir(source):
        paths = sorted(p for ext in ("png", "jpg") for p in glob.glob(os.path.join(source, "**", "rgb_*." + ext),
                                                                       recursive=True))
    elif os.path.isfile(source):
        base = os.path.dirname(os.path.abspath(source))
        with open(source) as f:
            paths = [os.path.join(base, line.split()[0]) for line in f if line.strip() and not line.startswith("#")]
    else:
        fail("--calibration %s: no such folder or list file" % source)
    if not paths:
        fail("--calibration %s: no rgb_*.png / rgb_*.jpg images in it" % source)
    # spread the picks over the whole set (frames of one scene are alike)
    idx = np.unique(np.linspace(0, len(paths) - 1, min(frames, len(paths))).round().astype(int))
    return [paths[i] for i in idx]


def model_input(model):
    """(H, W, mean, std) of a standard-form export."""
    if len(model.graph.input) != 1:
        fail("the model has %d inputs; a tstdepth standard-form export has one" % len(model.graph.input))
    dims = [d.dim_value for d in model.graph.input[0].type.tensor_type.shape.dim]
    if len(dims) != 4 or dims[1] != 3 or dims[2] <= 0 or dims[3] <= 0:
        fail("the model's input is %s; need a fixed 1 x 3 x H x W (export with --form standard --size HxW)" % dims)
    meta = {p.key: p.value for p in model.metadata_props}
    try:
        mean = np.array([float(v) for v in meta["tstdepth.mean"].split(",")])
        std = np.array([float(v) for v in meta["tstdepth.std"].split(",")])
    except (KeyError, ValueError):
        fail("the model has no tstdepth.mean / tstdepth.std metadata (not a tools/export_onnx.py export?)")
    return dims[2], dims[3], mean, std


def load_frame(path, h, w, mean, std):
    import cv2
    im = cv2.imread(path, cv2.IMREAD_COLOR)
    if im is None:
        fail("cannot read calibration image %s" % path)
    im = cv2.resize(cv2.cvtColor(im, cv2.COLOR_BGR2RGB), (w, h), interpolation=cv2.INTER_AREA)
    x = (im.astype(np.float64) / 255.0 - mean) / std
    return x.transpose(2, 0, 1)[None].astype(np.float32)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--model", required=True, help="standard-form export (fixed input size)")
    ap.add_argument("--output", required=True)
    ap.add_argument("--mode", choices=("static", "dynamic"), default="static")
    ap.add_argument("--calibration", help="folder or list of synthetic frames (--mode static)")
    ap.add_argument("--frames", type=int, default=8, help="calibration images, spread over the set")
    args = ap.parse_args(argv)
    if not os.path.isfile(args.model):
        fail("--model %s: no such file" % args.model)
    try:
        model = onnx.load(args.model)
    except Exception as e:   # protobuf's DecodeError and friends
        fail("--model %s: not an ONNX file (%s)" % (args.model, e))
    if any(n.domain not in ("", "ai.onnx") for n in model.graph.node):
        fail("--model %s has custom-domain ops (the dnn form); quantise a --form standard export" % args.model)
    h, w, mean, std = model_input(model)

    if args.mode == "dynamic":
        from tstdepth.onnx_int8 import quantize_convs
        q, n = quantize_convs(model)
        source = "dynamic (DynamicQuantizeLinear, no calibration)"
    else:
        if not args.calibration:
            fail("--mode static needs --calibration FOLDER|LIST (synthetic frames)")
        if args.frames < 1:
            fail("--frames must be >= 1")
        from tstdepth.ort_runner import INSTALL_HINT, onnx_runtime_available
        if not onnx_runtime_available():
            fail("--mode static calibrates in ONNX Runtime: install node and (%s)" % INSTALL_HINT)
        from tstdepth.onnx_qdq import calibrate, fold_batchnorms, quantize_static, tensors_to_quantise
        paths = calibration_images(args.calibration, args.frames)
        folded = fold_batchnorms(model)
        tensors = tensors_to_quantise(folded)
        try:
            ranges = calibrate(folded, tensors, [load_frame(p, h, w, mean, std) for p in paths])
            q, n = quantize_static(folded, ranges)
        except (ValueError, RuntimeError) as e:
            fail(str(e))
        source = "static min/max over %d frames of %s" % (len(paths), args.calibration)
    meta = {p.key: p.value for p in q.metadata_props}
    meta["tstdepth.int8_calibration"] = source
    del q.metadata_props[:]
    for k, v in meta.items():
        q.metadata_props.add(key=k, value=v)
    onnx.save(q, args.output)
    print("%s: %d Conv nodes in int8 (%s)" % (args.output, n, source))
    return 0


if __name__ == "__main__":
    sys.exit(main())
