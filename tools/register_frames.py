#!/usr/bin/python3
# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
"""Write a copy of a frame list with the registration augmentation applied to every frame
(tools/tstdepth/train/registration.py): the black bands, occlusion shadows and invalid holes of a
colour image registered to a depth camera, drawn from one seed. For measuring, on synthetic
frames, what those black pixels cost a model and whether training with them helps:

  /usr/bin/python3 tools/register_frames.py --list data/synth_v3/val/list.txt \\
      --output data/synth_v3/val_registered --seed 1
  build/bin/tstdepth_eval --model=M.onnx --list=data/synth_v3/val_registered/list.txt --size=480x640

Images are written as PNG (JPEG would smear the exact black), depth as 16-bit PNG in the list's
encoding.
"""

import argparse
import os
import shutil
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import cv2  # noqa: E402
import numpy as np  # noqa: E402

from tstdepth.train.augment import to_float  # noqa: E402
from tstdepth.train.datasets import DEPTH_SCALES, ListDataset  # noqa: E402
from tstdepth.train.registration import RegistrationConfig, register  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--list", required=True, help="'rgb depth' lines, relative to the list's folder")
    ap.add_argument("--output", required=True, help="folder for the frames and its list.txt (must not exist)")
    ap.add_argument("--seed", type=int, default=0, help="one draw per frame from this seed")
    ap.add_argument("--depth-encoding", choices=sorted(DEPTH_SCALES), default="mm")
    args = ap.parse_args(argv)
    if os.path.exists(args.output):
        ap.error("--output %s exists: give a new folder" % args.output)
    try:
        frames = ListDataset(args.list, depth_encoding=args.depth_encoding)
    except (IOError, OSError, ValueError) as e:
        ap.error(str(e))
    os.makedirs(args.output)
    try:
        count = write_registered(frames, args.output, args.seed, DEPTH_SCALES[args.depth_encoding])
    except (IOError, OSError, ValueError) as e:
        # a half-written copy would pass for a whole one in a later evaluation: leave nothing
        shutil.rmtree(args.output, ignore_errors=True)
        ap.exit(2, "register_frames: %s; nothing written\n" % e)
    print("%d frames into %s" % (count, args.output))


def write_registered(frames, output, seed, depth_scale):
    """Registers every frame of the list into output (images rgb_N.png, depths depth_N.png, and
    list.txt last) and returns how many; raises IOError / ValueError on a frame it cannot use."""
    rng = np.random.default_rng(seed)
    cfg = RegistrationConfig(p=1.0)
    lines = []
    for i in range(len(frames)):
        rgb, depth = frames[i]
        if rgb.shape[:2] != depth.shape:
            raise ValueError("frame %d of the list: image %dx%d but depth %dx%d (they must be registered "
                             "to the same pixels)" % (i + 1, rgb.shape[1], rgb.shape[0], depth.shape[1], depth.shape[0]))
        out_rgb, out_depth = register(to_float(rgb), depth, cfg, rng)
        name_rgb, name_depth = "rgb_%05d.png" % i, "depth_%05d.png" % i
        bgr = cv2.cvtColor(np.round(out_rgb * 255.0).astype(np.uint8), cv2.COLOR_RGB2BGR)
        coded = np.clip(np.round(out_depth * depth_scale), 0, 65535).astype(np.uint16)
        if not (cv2.imwrite(os.path.join(output, name_rgb), bgr) and cv2.imwrite(os.path.join(output, name_depth), coded)):
            raise IOError("cannot write into %s" % output)
        lines.append("%s %s\n" % (name_rgb, name_depth))
    with open(os.path.join(output, "list.txt"), "w") as f:
        f.writelines(lines)
    return len(lines)


if __name__ == "__main__":
    main()
