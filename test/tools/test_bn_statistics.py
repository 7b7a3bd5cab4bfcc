# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
"""BatchNorm statistics re-estimated at one size (tools/tstdepth/bn_statistics.py,
tools/probe_bn_scale.py).

  /usr/bin/python3 -m unittest discover -s test/tools -p test_bn_statistics.py
"""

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
sys.path.insert(0, HERE)

import numpy as np  # noqa: E402
import torch  # noqa: E402
import torch.nn.functional as F  # noqa: E402

import probe_bn_scale  # noqa: E402
from test_calibration import Frames, random_rgbs, run_main, write_cli_fixture  # noqa: E402
from tstdepth.bn_statistics import batchnorm_layers, reestimate_bn_statistics  # noqa: E402
from tstdepth.export import build_model  # noqa: E402
from tstdepth.train.augment import EvalTransform  # noqa: E402
from tstdepth.train.datasets import FrameDataset  # noqa: E402

torch.set_num_threads(2)
warnings.filterwarnings("ignore")


def blank_depths(n, h, w):
    return [np.zeros((h, w), np.float32)] * n


class TestReestimate(unittest.TestCase):
    def test_statistics_are_those_of_the_frames_at_that_size(self):
        # one batch of all frames: the first BatchNorm's running mean / variance are then the mean
        # and the unbiased variance of its input over (N, H, W), computed here in float64
        model = build_model("TST-S", seed=4, random_bn_stats=True)
        rgbs = random_rgbs(3, 96, 128, 7)
        seen = []
        first = batchnorm_layers(model)[0]
        hook = first.register_forward_hook(lambda m, inp, out: seen.append(inp[0].double()))
        data = FrameDataset(Frames(rgbs, blank_depths(3, 96, 128)), EvalTransform((48, 64)))
        with torch.no_grad():
            model(torch.stack([data[i][0] for i in range(3)]))
        hook.remove()
        x = seen[0].transpose(0, 1).reshape(seen[0].shape[1], -1)
        own_mean = first.running_mean.clone()

        out = reestimate_bn_statistics(model, Frames(rgbs, blank_depths(3, 96, 128)), (48, 64), batch_size=8)
        got = batchnorm_layers(out)[0]
        np.testing.assert_allclose(got.running_mean.double().numpy(), x.mean(1).numpy(), rtol=1e-5, atol=1e-6)
        np.testing.assert_allclose(got.running_var.double().numpy(), x.var(1, unbiased=True).numpy(),
                                   rtol=1e-4, atol=1e-6)
        self.assertFalse(out.training)
        self.assertTrue(torch.equal(first.running_mean, own_mean))   # the model itself is left alone

    def test_no_frames_is_an_error(self):
        with self.assertRaisesRegex(ValueError, "no frames"):
            reestimate_bn_statistics(build_model("TST-S", seed=4), Frames([], []), (32, 32))


class TestProbe(unittest.TestCase):
    def test_each_row_is_the_model_with_statistics_at_that_size(self):
        # ground truth = half the prediction of the model re-estimated at 64x80: the probe's row
        # for statistics at 64x80 reads log 0.5 there; the model's own (random) statistics and
        # those at 128x160 read something else
        model = build_model("TST-S", seed=3, random_bn_stats=True)
        rgbs = random_rgbs(3, 128, 160, 1)
        blank = Frames(rgbs, blank_depths(3, 128, 160))
        at64 = reestimate_bn_statistics(model, blank, (64, 80))
        data = FrameDataset(blank, EvalTransform((64, 80)))
        with torch.no_grad():
            depths = [0.5 * F.interpolate(at64(data[i][0][None]), size=(128, 160), mode="bilinear",
                                          align_corners=False)[0, 0].numpy() for i in range(3)]
        frames = Frames(rgbs, depths)
        r = probe_bn_scale.probe(model, frames, blank, [(64, 80), (128, 160)], 10.0, lambda *a: None)
        self.assertEqual(sorted(r), ["own", "stats_at_128x160", "stats_at_64x80"])
        self.assertAlmostEqual(r["stats_at_64x80"]["64x80"]["mean"], math.log(0.5), places=5)
        self.assertGreater(abs(r["own"]["64x80"]["mean"] - math.log(0.5)), 0.05)
        self.assertGreater(abs(r["stats_at_128x160"]["64x80"]["mean"] - math.log(0.5)), 0.05)


class TestCli(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="tstdepth_bnprobe_")
        cls.list, cls.checkpoint = write_cli_fixture(cls.tmp)

    def run_cli(self, *args):
        return run_main(probe_bn_scale.main, args)

    def test_writes_the_numbers(self):
        out = os.path.join(self.tmp, "probe.json")
        rc, err = self.run_cli("--variant", "TST-S", "--checkpoint", self.checkpoint, "--list", self.list,
                               "--stats-list", self.list, "--sizes", "64x96,128x192", "--json", out)
        self.assertEqual(rc, 0, err)
        with open(out) as f:
            r = json.load(f)
        self.assertEqual(sorted(r), ["own", "stats_at_128x192", "stats_at_64x96"])
        self.assertEqual(r["own"]["64x96"]["frames"], 2)

    def test_bad_inputs_are_clear_errors(self):
        rc, err = self.run_cli("--checkpoint", self.checkpoint, "--list", self.list, "--variant", "TST-S",
                               "--stats-list", os.path.join(self.tmp, "none.txt"))
        self.assertEqual(rc, 1)
        self.assertIn("none.txt", err)
        rc, err = self.run_cli("--checkpoint", self.checkpoint, "--list", self.list, "--variant", "TST-S",
                               "--stats-list", self.list, "--sizes", "64x")
        self.assertEqual(rc, 2)
        self.assertIn("sizes must be", err)
        rc, err = self.run_cli("--checkpoint", os.path.join(self.tmp, "no.pt"), "--list", self.list,
                               "--stats-list", self.list)
        self.assertEqual(rc, 1)
        self.assertIn("no.pt", err)


if __name__ == "__main__":
    unittest.main()
