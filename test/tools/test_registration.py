# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
"""The registration augmentation (tools/tstdepth/train/registration.py): the black pixels of a
colour image warped into a depth camera's view, against hand-computed masks.

  /usr/bin/python3 -m unittest discover -s test/tools
"""

import os
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
TOOLS = os.path.join(os.path.dirname(os.path.dirname(HERE)), "tools")
sys.path.insert(0, TOOLS)

import cv2  # noqa: E402
import numpy as np  # noqa: E402

from tstdepth.train import augment as A  # noqa: E402
from tstdepth.train import registration as R  # noqa: E402
from tstdepth.train.config import parse  # noqa: E402


class TestOcclusionShadows(unittest.TestCase):
    def test_background_beside_a_near_object_is_hidden(self):
        # shift 4 px.m: disparities 2 (z = 2) and 4 (z = 1); the second camera's columns
        # x + d = 2 3 | 6 7 | 6 7 8 9: column 4 lands at 6, behind the near object's 7
        row = np.array([[2, 2, 1, 1, 2, 2, 2, 2]], np.float32)
        np.testing.assert_array_equal(R.occlusion_shadows(row, 4.0)[0], [0, 0, 0, 0, 1, 0, 0, 0])
        # twice the baseline: 4 5 | 10 11 | 8 9 10 11 hides columns 4-6 (6 lands on the 10 of 2)
        np.testing.assert_array_equal(R.occlusion_shadows(row, 8.0)[0], [0, 0, 0, 0, 1, 1, 1, 0])

    def test_a_far_object_left_of_a_near_one_hides_nothing(self):
        row = np.array([[2, 2, 2, 1, 1, 1]], np.float32)  # the colour camera sees round the near side
        self.assertFalse(R.occlusion_shadows(row, 8.0).any())

    def test_invalid_depth_occludes_nothing(self):
        row = np.array([[0, 0, 3, 3, 3]], np.float32)
        self.assertFalse(R.occlusion_shadows(row, 30.0).any())

    def test_rows_are_independent(self):
        depth = np.array([[2, 1, 2, 2], [2, 2, 2, 2]], np.float32)
        # row 0, shift 2: x + d = 1 3 3 4, column 2 ties with the near 3 (not hidden)
        np.testing.assert_array_equal(R.occlusion_shadows(depth, 2.0), np.zeros((2, 4)))
        # shift 4: 2 5 4 5, column 2 lands 1 px behind the near 5; row 1 is a flat wall
        np.testing.assert_array_equal(R.occlusion_shadows(depth, 4.0), [[0, 0, 1, 0], [0, 0, 0, 0]])


class TestBandsAndHoles(unittest.TestCase):
    def test_bands_hand_mask(self):
        zero = (np.zeros(8, int), np.zeros(6, int))
        m = R.border_bands((6, 8), 1, 2, 1, True, zero)
        want = np.zeros((6, 8), bool)
        want[0], want[4:], want[:, 0] = True, True, True
        np.testing.assert_array_equal(m, want)
        right = R.border_bands((6, 8), 0, 0, 2, False, zero)
        want = np.zeros((6, 8), bool)
        want[:, 6:] = True
        np.testing.assert_array_equal(right, want)

    def test_band_edges_follow_the_jitter(self):
        jc = np.array([0, 1, -1, 0])
        m = R.border_bands((5, 4), 2, 0, 0, True, (jc, np.zeros(5, int)))
        np.testing.assert_array_equal(m.sum(axis=0), [2, 3, 1, 2])
        self.assertFalse(R.border_bands((5, 4), 0, 0, 0, True, (jc, np.zeros(5, int))).any())  # no band, no jitter

    def test_holes_take_the_fraction_from_the_dark_side(self):
        rgb = np.full((40, 60, 3), 0.9, np.float32)
        rgb[:, :30] = 0.05
        m = R.dark_holes(rgb, 0.1, np.random.default_rng(0))
        self.assertAlmostEqual(m.mean(), 0.1, delta=0.005)
        self.assertFalse(m[:, 30:].any())
        self.assertFalse(R.dark_holes(rgb, 0.0, np.random.default_rng(0)).any())


class TestRegister(unittest.TestCase):
    def frame(self):
        rng = np.random.default_rng(1)
        rgb = rng.random((48, 64, 3)).astype(np.float32) * 0.8 + 0.1
        depth = np.full((48, 64), 3.0, np.float32)
        depth[10:30, 20:40] = 1.0  # a near box in front of a wall
        return rgb, depth

    def test_black_pixels_are_zero_and_the_rest_untouched(self):
        rgb, depth = self.frame()
        cfg = R.RegistrationConfig(p=1.0, band=(0.1, 0.1), side=(0.05, 0.05), holes=(0.02, 0.02))
        out, d = R.register(rgb, depth, cfg, np.random.default_rng(2))
        black = out.max(axis=2) == 0
        np.testing.assert_array_equal(out[~black], rgb[~black])
        self.assertTrue(black[:4].all() and black[-4:].all())  # 0.1 x 48 = 5 rows, -+1 jitter
        invalid = d == 0
        self.assertAlmostEqual(invalid.mean(), 0.02, delta=0.003)
        self.assertTrue(black[invalid].all())           # no depth, no colour
        np.testing.assert_array_equal(d[~invalid], depth[~invalid])  # the bands' depth stays valid
        self.assertGreater((black & ~invalid)[:4].mean(), 0.9)  # black, depth valid (but for holes)
        # the shadow strip beside the box (disparity >= 0.02 x 64 x (1 - 1/3) = 0.85 px) is somewhere
        beside = black[12:28, 40:46] | black[12:28, 14:20]
        self.assertTrue(beside.any())

    def test_same_draws_whether_applied_or_not(self):
        rgb, depth = self.frame()
        for p in (0.0, 1.0):
            rng = np.random.default_rng(3)
            R.register(rgb, depth, R.RegistrationConfig(p=p), rng)
            if p == 0.0:
                after_skip = rng.random()
            else:
                self.assertEqual(rng.random(), after_skip)

    def test_never_applied_returns_the_inputs(self):
        rgb, depth = self.frame()
        out, d = R.register(rgb, depth, R.RegistrationConfig(p=0.0), np.random.default_rng(4))
        self.assertIs(out, rgb)
        self.assertIs(d, depth)

    def test_pipeline_applies_it_last_and_repeats(self):
        rgb, depth = self.frame()
        tf = A.TrainTransform(10.0, config=A.AugmentConfig.none(),
                              sim2real=A.Sim2RealConfig(p_wb=1, p_noise=1, p_blur=0, p_vignette=0, p_jpeg=0),
                              registration=R.RegistrationConfig(p=1.0, band=(0.1, 0.1)))
        r1, d1 = tf(rgb, depth, np.random.default_rng(5))
        r2, d2 = tf(rgb, depth, np.random.default_rng(5))
        np.testing.assert_array_equal(r1, r2)
        np.testing.assert_array_equal(d1, d2)
        self.assertEqual(float(r1[:4].max()), 0.0)  # exactly black after the sensor noise

    def test_option_is_a_probability(self):
        self.assertEqual(parse(["--registration", "0.3"]).registration, 0.3)
        self.assertEqual(parse([]).registration, 0.0)
        for bad in ("2", "-1", "x"):
            with self.assertRaises(SystemExit, msg=bad):
                parse(["--registration", bad])


class TestRegisterFramesTool(unittest.TestCase):
    """tools/register_frames.py: a registered copy of a list, and its refusals."""

    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = self.tmp.name
        rng = np.random.default_rng(0)
        with open(os.path.join(self.dir, "list.txt"), "w") as f:
            for i in range(2):
                colour = (rng.random((40, 50, 3)) * 200 + 30).astype(np.uint8)  # nothing black
                cv2.imwrite(os.path.join(self.dir, "c%d.png" % i), colour)
                depth = np.full((40, 50), 2500, np.uint16)
                depth[10:30, 15:30] = 1200
                cv2.imwrite(os.path.join(self.dir, "d%d.png" % i), depth)
                f.write("c%d.png d%d.png\n" % (i, i))

    def tearDown(self):
        self.tmp.cleanup()

    def run_tool(self, *args):
        return subprocess.run([sys.executable, os.path.join(TOOLS, "register_frames.py")] + list(args),
                              capture_output=True, text=True, timeout=120)

    def test_writes_registered_frames_in_the_lists_encoding(self):
        out = os.path.join(self.dir, "reg")
        r = self.run_tool("--list", os.path.join(self.dir, "list.txt"), "--output", out, "--seed", "1")
        self.assertEqual(r.returncode, 0, r.stderr)
        lines = open(os.path.join(out, "list.txt")).read().split("\n")
        self.assertEqual(lines[:2], ["rgb_00000.png depth_00000.png", "rgb_00001.png depth_00001.png"])
        rgb = cv2.imread(os.path.join(out, "rgb_00000.png"))
        depth = cv2.imread(os.path.join(out, "depth_00000.png"), cv2.IMREAD_UNCHANGED)
        self.assertEqual(depth.dtype, np.uint16)
        black = rgb.max(axis=2) == 0
        self.assertTrue(black.any())  # the source has no black pixel
        self.assertTrue(set(np.unique(depth)) <= {0, 1200, 2500})
        source = cv2.imread(os.path.join(self.dir, "c0.png"))
        np.testing.assert_array_equal(rgb[~black], source[~black])

    def test_refuses_a_missing_list_and_an_existing_output(self):
        r = self.run_tool("--list", os.path.join(self.dir, "none.txt"), "--output", os.path.join(self.dir, "o"))
        self.assertEqual(r.returncode, 2)
        self.assertIn("none.txt", r.stderr)
        self.assertFalse(os.path.exists(os.path.join(self.dir, "o")))
        r = self.run_tool("--list", os.path.join(self.dir, "list.txt"), "--output", self.dir)
        self.assertEqual(r.returncode, 2)
        self.assertIn("exists: give a new folder", r.stderr)

    def test_a_frame_it_cannot_read_partway_leaves_no_output(self):
        # the second frame's files exist (the list passes its check) but do not decode
        with open(os.path.join(self.dir, "c1.png"), "wb") as f:
            f.write(b"not a png")
        out = os.path.join(self.dir, "reg")
        r = self.run_tool("--list", os.path.join(self.dir, "list.txt"), "--output", out)
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("cannot read image", r.stderr)
        self.assertIn("c1.png", r.stderr)
        self.assertNotIn("Traceback", r.stderr)
        self.assertFalse(os.path.exists(out))

    def test_refuses_an_image_and_depth_of_different_sizes(self):
        cv2.imwrite(os.path.join(self.dir, "d1.png"), np.full((20, 50), 2500, np.uint16))
        out = os.path.join(self.dir, "reg")
        r = self.run_tool("--list", os.path.join(self.dir, "list.txt"), "--output", out)
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("frame 2 of the list: image 50x40 but depth 50x20", r.stderr)
        self.assertNotIn("Traceback", r.stderr)
        self.assertFalse(os.path.exists(out))


if __name__ == "__main__":
    unittest.main()
