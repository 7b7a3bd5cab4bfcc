#!/usr/bin/env python3
# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
"""Estimates metric depth for one image or every image of a folder with the Python bindings.

For each image NAME.ext it writes NAME_depth.png (16-bit PNG, millimetres, 0 = invalid, the
image's size: the format tstdepth_estimate writes) and NAME_color.png (colour-coded, near = warm).

    PYTHONPATH=build/python /usr/bin/python3 samples/python/estimate_folder.py \\
        --model models/tst.onnx --input samples/data --output out/

Exit status: 0 on success, 1 when an image or the model cannot be read or an output cannot be
written, 2 for bad arguments.
"""
import argparse
import os
import sys

import cv2
import numpy as np

import tstdepth

IMAGE_EXTENSIONS = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".ppm", ".pgm", ".webp")


def parse_size_hxw(text):
    """'240x320' (height first, as tstdepth_estimate's --size) -> (width, height)."""
    try:
        h, w = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected HxW with positive integers (e.g. 240x320), got '{text}'")
    if h <= 0 or w <= 0:
        raise argparse.ArgumentTypeError(f"expected HxW with positive integers (e.g. 240x320), got '{text}'")
    return (w, h)


def list_images(path):
    if os.path.isdir(path):
        names = sorted(n for n in os.listdir(path) if n.lower().endswith(IMAGE_EXTENSIONS))
        if not names:
            raise FileNotFoundError(f"no images ({', '.join(IMAGE_EXTENSIONS)}) in folder '{path}'")
        return [os.path.join(path, n) for n in names]
    if os.path.isfile(path):
        return [path]
    raise FileNotFoundError(f"input '{path}' is neither an image file nor a folder")


def to_millimetres(depth):
    # As tstdepth_estimate: rounded, saturated at 65.535 m, NaN -> 0.
    mm = np.rint(np.nan_to_num(depth, nan=0.0) * 1000.0)
    return np.clip(mm, 0, 65535).astype(np.uint16)


def write_or_fail(path, image):
    if not cv2.imwrite(path, image):
        raise OSError(f"cannot write '{path}' (does the folder exist and is it writable?)")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--model", required=True, help="TST model (cv::dnn form ONNX), e.g. models/tst.onnx")
    parser.add_argument("--input", required=True, help="an image file or a folder of images")
    parser.add_argument("--output", required=True, help="output folder (created if missing)")
    parser.add_argument("--size", type=parse_size_hxw, default=None,
                        help="network input size HxW, e.g. 240x320 (default: the model's)")
    args = parser.parse_args(argv)

    try:
        images = list_images(args.input)
        params = tstdepth.Params(input_size=args.size) if args.size else tstdepth.Params()
        estimator = tstdepth.DepthEstimator(args.model, params)
        os.makedirs(args.output, exist_ok=True)
        for path in images:
            # Unchanged: 16-bit and 4-channel images go to the estimator as they are.
            image = cv2.imread(path, cv2.IMREAD_UNCHANGED)
            if image is None:
                raise OSError(f"cannot read image '{path}'")
            depth = estimator.estimate(image)
            stem = os.path.splitext(os.path.basename(path))[0]
            write_or_fail(os.path.join(args.output, stem + "_depth.png"), to_millimetres(depth))
            write_or_fail(os.path.join(args.output, stem + "_color.png"), tstdepth.colorize_depth(depth))
            forward_ms, total_ms = estimator.get_last_timings()
            print(f"{path}: {image.shape[1]}x{image.shape[0]}, depth {np.nanmin(depth):.2f}-{np.nanmax(depth):.2f} m, "
                  f"{total_ms:.1f} ms (network {forward_ms:.1f} ms)")
    except (tstdepth.Error, OSError, ValueError, TypeError) as e:
        print(f"estimate_folder: {e}", file=sys.stderr)
        return 1
    print(f"wrote {len(images)} depth maps to {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
