# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
"""The pixel-scale calibration (tools/tstdepth/calibration.py, tools/calibrate_scale.py).

  /usr/bin/python3 -m unittest discover -s test/tools -p test_calibration.py
"""

import contextlib
import io
import json
import math
import os
import sys
import tempfile
import unittest
import warnings

HERE = os.path.dirname(os.path.abspath(__file__))
TOOLS = os.path.join(os.path.dirname(os.path.dirname(HERE)), "tools")
sys.path.insert(0, TOOLS)

import cv2  # noqa: E402
import numpy as np  # noqa: E402
import torch  # noqa: E402
import torch.nn.functional as F  # noqa: E402

import calibrate_scale  # noqa: E402
from tstdepth.calibration import calibrate, fit, frame_log_scale  # noqa: E402
from tstdepth.export import build_model  # noqa: E402
from tstdepth.train.augment import EvalTransform  # noqa: E402
from tstdepth.train.datasets import FrameDataset  # noqa: E402

torch.set_num_threads(2)
warnings.filterwarnings("ignore")


class Frames:
    """An in-memory source: (rgb uint8 H x W x 3, depth float32 metres)."""

    def __init__(self, rgbs, depths):
        self.rgbs, self.depths = rgbs, depths

    def __len__(self):
        return len(self.rgbs)

    def __getitem__(self, i):
        return self.rgbs[i], self.depths[i]


def random_rgbs(n, h, w, seed):
    rng = np.random.default_rng(seed)
    # smooth images (upsampled noise), as a network sees structure rather than pixel noise
    small = rng.integers(0, 256, size=(n, h // 8, w // 8, 3)).astype(np.uint8)
    return [cv2.resize(s, (w, h), interpolation=cv2.INTER_LINEAR) for s in small]


class TestFit(unittest.TestCase):
    def test_two_widths_give_the_line_through_both(self):
        gain, exponent = fit([320, 640], [math.log(0.88), math.log(1.09)], 320)
        self.assertAlmostEqual(gain, 0.88, places=12)
        self.assertAlmostEqual(exponent, math.log(1.09 / 0.88) / math.log(2.0), places=12)

    def test_one_width_gives_the_gain_alone(self):
        self.assertEqual(fit([640, 640], [math.log(2.0), math.log(2.0)], 320), (2.0, 0.0))

    def test_three_widths_least_squares(self):
        # log s = 0.1 + 0.5 log(W / 320) exactly at 160, 320, 1280
        widths = [160, 320, 1280]
        gain, exponent = fit(widths, [0.1 + 0.5 * math.log(w / 320.0) for w in widths], 320)
        self.assertAlmostEqual(math.log(gain), 0.1, places=12)
        self.assertAlmostEqual(exponent, 0.5, places=12)

    def test_mismatched_inputs_are_errors(self):
        with self.assertRaises(ValueError):
            fit([320, 640], [0.0], 320)
        with self.assertRaises(ValueError):
            fit([], [], 320)


class TestFrameLogScale(unittest.TestCase):
    def test_median_ratio_over_valid_pixels(self):
        gt = torch.full((4, 6), 3.0)
        gt[0, :] = 0.0                       # invalid: ignored
        gt[1, 0] = 30.0                      # beyond max_depth: ignored
        pred = torch.full((2, 3), 2.0)       # upsampled to gt's size
        self.assertAlmostEqual(frame_log_scale(pred, gt), math.log(1.5), places=12)

    def test_no_valid_pixel_is_none(self):
        self.assertIsNone(frame_log_scale(torch.ones(2, 2), torch.zeros(2, 2)))


class TestCalibrate(unittest.TestCase):
    def test_fitted_model_has_no_mean_scale_error_at_either_size(self):
        # ground truth = 2 x the network's own prediction at 64x80: the scale there is exactly 2;
        # at 128x160 it is whatever the random network does. After the fit, both are 1 (log 0).
        model = build_model("TST-S", seed=3, random_bn_stats=True)
        rgbs = random_rgbs(3, 128, 160, 1)
        probe = FrameDataset(Frames(rgbs, [np.zeros((128, 160), np.float32)] * 3), EvalTransform((64, 80)))
        depths = []
        with torch.no_grad():
            for i in range(3):
                pred = model(probe[i][0][None])
                depths.append(2.0 * F.interpolate(pred, size=(128, 160), mode="bilinear",
                                                  align_corners=False)[0, 0].numpy())
        report = calibrate(model, Frames(rgbs, depths), [(64, 80), (128, 160)])
        by = report["by_size"]
        self.assertAlmostEqual(by["64x80"]["before"], math.log(2.0), places=5)
        self.assertNotAlmostEqual(by["128x160"]["before"], math.log(2.0), places=2)
        for size in ("64x80", "128x160"):
            self.assertLess(abs(by[size]["after"]), 1e-4, size)
        self.assertAlmostEqual(float(model.output_gain), report["gain"], places=5)
        self.assertAlmostEqual(float(model.width_exponent), report["exponent"], places=5)

    def test_no_valid_depth_is_an_error(self):
        model = build_model("TST-S", seed=3)
        frames = Frames(random_rgbs(1, 64, 64, 2), [np.zeros((64, 64), np.float32)])
        with self.assertRaisesRegex(ValueError, "no frame has valid depth"):
            calibrate(model, frames, [(64, 64)])


def write_cli_fixture(tmp):
    """Two frames (2 m and 2.5 m, millimetre PNGs) with their list, and a TST-S checkpoint, in
    ``tmp``; returns (list path, checkpoint path)."""
    lines = []
    for i, rgb in enumerate(random_rgbs(2, 64, 96, 5)):
        cv2.imwrite(os.path.join(tmp, "%d.png" % i), rgb)
        cv2.imwrite(os.path.join(tmp, "%d_depth.png" % i), np.full((64, 96), 2000 + 500 * i, np.uint16))
        lines.append("%d.png %d_depth.png" % (i, i))
    path = os.path.join(tmp, "list.txt")
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")
    checkpoint = os.path.join(tmp, "in.pt")
    torch.save(build_model("TST-S", seed=2).state_dict(), checkpoint)
    return path, checkpoint


def run_main(main, args):
    """(exit code, stderr) of a tool's main(args), its stdout swallowed."""
    err = io.StringIO()
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(err):
        try:
            rc = main(list(args))
        except SystemExit as e:
            rc = e.code
    return rc, err.getvalue()


class TestCli(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="tstdepth_calib_")
        cls.list, cls.checkpoint = write_cli_fixture(cls.tmp)

    def run_cli(self, *args):
        return run_main(calibrate_scale.main, args)

    def test_writes_a_calibrated_checkpoint_and_report(self):
        out, report = os.path.join(self.tmp, "out.pt"), os.path.join(self.tmp, "r.json")
        rc, err = self.run_cli("--variant", "TST-S", "--checkpoint", self.checkpoint, "--list", self.list,
                               "--sizes", "64x96,128x192", "--output", out, "--report", report)
        self.assertEqual(rc, 0, err)
        model = build_model("TST-S", checkpoint=out)
        with open(report) as f:
            r = json.load(f)
        self.assertAlmostEqual(float(model.output_gain), r["gain"], places=5)
        self.assertAlmostEqual(float(model.width_exponent), r["exponent"], places=5)
        self.assertNotEqual(r["gain"], 1.0)
        self.assertEqual((r["frames"], sorted(r["by_size"])), (2, ["128x192", "64x96"]))

    def test_bad_inputs_are_clear_errors(self):
        out = os.path.join(self.tmp, "never.pt")
        rc, err = self.run_cli("--checkpoint", self.checkpoint, "--list", os.path.join(self.tmp, "none.txt"),
                               "--variant", "TST-S", "--output", out)
        self.assertEqual(rc, 1)
        self.assertIn("none.txt", err)
        rc, err = self.run_cli("--checkpoint", self.checkpoint, "--list", self.list, "--variant", "TST-S",
                               "--sizes", "240by320", "--output", out)
        self.assertEqual(rc, 2)
        self.assertIn("sizes must be", err)
        rc, err = self.run_cli("--checkpoint", self.checkpoint, "--list", self.list, "--variant", "TST",
                               "--output", out)   # a TST-S checkpoint given as TST
        self.assertEqual(rc, 1)
        self.assertFalse(os.path.exists(out))


if __name__ == "__main__":
    unittest.main()
