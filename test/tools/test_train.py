# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
"""Unit tests of the trainer (tools/train.py, tools/tstdepth/train).

  /usr/bin/python3 -m unittest discover -s test/tools
"""

import json
import math
import os
import shutil
import signal
import subprocess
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

from tstdepth.bn_statistics import batchnorm_layers  # noqa: E402
from tstdepth.train import augment as A  # noqa: E402
from tstdepth.train import checkpoint as ckpt  # noqa: E402
from tstdepth.train.config import parse  # noqa: E402
from tstdepth.train.datasets import ListDataset, NyuMatDataset, read_depth  # noqa: E402
from tstdepth.train.loss import SiLogLoss, make_loss  # noqa: E402
from tstdepth.train.metrics import MetricsAccumulator, crop_mask, image_metrics  # noqa: E402
from tstdepth.train.schedule import WarmRestartSchedule  # noqa: E402
from tstdepth.train.trainer import Trainer  # noqa: E402

torch.set_num_threads(2)
warnings.filterwarnings("ignore")

# Colour palette (mid-range, well apart) and the depth (m) each colour stands for.
PALETTE = np.array([[0.35, 0.45, 0.60], [0.60, 0.35, 0.40], [0.40, 0.62, 0.38], [0.55, 0.55, 0.30],
                    [0.30, 0.40, 0.45], [0.65, 0.50, 0.62]], np.float32)
PALETTE_DEPTH = np.array([1.0, 2.0, 3.0, 4.5, 6.0, 8.0], np.float32)


def block_scene(h, w, block, rng):
    """RGB float image of block x block squares of palette colours and the matching depth."""
    lab = rng.integers(0, len(PALETTE), size=(-(-h // block), -(-w // block)))
    lab = np.kron(lab, np.ones((block, block), np.int64))[:h, :w]
    return PALETTE[lab].copy(), PALETTE_DEPTH[lab].copy(), lab


def depth_of_colour(rgb):
    """Depth of every pixel whose colour is a palette colour (else NaN)."""
    out = np.full(rgb.shape[:2], np.nan, np.float32)
    for c, d in zip(PALETTE, PALETTE_DEPTH):
        out[np.all(np.abs(rgb - c) < 1e-5, axis=2)] = d
    return out


def write_dataset(root, n, h=64, w=64, seed=0, name="list.txt"):
    """n frames of block scenes as 8-bit PNG + 16-bit millimetre PNG, with a list file."""
    rng = np.random.default_rng(seed)
    os.makedirs(os.path.join(root, "scene"), exist_ok=True)
    lines = []
    for i in range(n):
        rgb, depth, _ = block_scene(h, w, 8, rng)
        depth[:2, :3] = 0                  # a few invalid pixels
        rp, dp = "scene/rgb_%05d.png" % i, "scene/sync_depth_%05d.png" % i
        cv2.imwrite(os.path.join(root, rp), cv2.cvtColor((rgb * 255).round().astype(np.uint8), cv2.COLOR_RGB2BGR))
        cv2.imwrite(os.path.join(root, dp), (depth * 1000).round().astype(np.uint16))
        lines.append("%s %s" % (rp, dp))
    path = os.path.join(root, name)
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")
    return path


def tiny_args(tmp, train_list, val_list=None, extra=()):
    argv = ["--train-list", train_list, "--output", os.path.join(tmp, "out"), "--crop", "none",
            "--batch-size", "2", "--workers", "0", "--no-progress", "--epochs", "2", "--constant-epochs", "0",
            "--t0", "1", "--seed", "3"]
    if val_list:
        argv += ["--val-list", val_list]
    return parse(argv + list(extra))


class TestSchedule(unittest.TestCase):
    def test_paper_schedule_per_epoch(self):
        s = WarmRestartSchedule(3e-4, constant_epochs=100, t0=10, t_mult=2, gamma=0.5, step_per="epoch")
        half_cos = lambda peak, f: peak * 0.5 * (1 + math.cos(math.pi * f))  # noqa: E731
        expected = {
            0: 3e-4, 57: 3e-4, 99: 3e-4,          # constant phase
            100: 3e-4,                            # cycle 0 (10 epochs), peak 3e-4
            105: 1.5e-4,                          # half-way: cos(pi/2) = 0
            109: half_cos(3e-4, 0.9),
            110: 1.5e-4,                          # restart: cycle 1 (20 epochs), peak 3e-4 * 0.5
            120: 7.5e-5,
            125: half_cos(1.5e-4, 0.75),
            130: 7.5e-5,                          # cycle 2 (40 epochs), peak 7.5e-5
            150: 3.75e-5,
            170: 3.75e-5,                         # cycle 3 (80 epochs), peak 3.75e-5
            199: half_cos(3.75e-5, 29 / 80),
        }
        for epoch, lr in expected.items():
            self.assertAlmostEqual(s.lr_at(epoch, 37, 100), lr, delta=1e-12, msg="epoch %d" % epoch)
        self.assertAlmostEqual(half_cos(3e-4, 0.9), 7.3410e-6, delta=1e-9)   # hand value 3e-4 (1 + cos .9 pi) / 2

    def test_per_iteration_and_warmup(self):
        s = WarmRestartSchedule(3e-4, constant_epochs=100, step_per="iter")
        self.assertEqual(s.lr_at(99, 99, 100), 3e-4)
        self.assertAlmostEqual(s.lr_at(100, 50, 100), 3e-4 * 0.5 * (1 + math.cos(math.pi * 0.05)), delta=1e-15)
        self.assertAlmostEqual(s.lr_at(104, 75, 100), 3e-4 * 0.5 * (1 + math.cos(math.pi * 0.475)), delta=1e-15)
        w = WarmRestartSchedule(3e-4, constant_epochs=0, min_lr=1e-5, warmup_epochs=2, step_per="epoch")
        self.assertAlmostEqual(w.lr_at(0), 1e-5)
        self.assertAlmostEqual(w.lr_at(1), 1e-5 + (3e-4 - 1e-5) / 2)
        self.assertAlmostEqual(w.lr_at(2), 3e-4)
        self.assertAlmostEqual(w.lr_at(6), 1e-5 + (3e-4 - 1e-5) * 0.5)     # (6 - 2) / (10 - 2) = 0.5
        self.assertAlmostEqual(w.lr_at(10), 1e-5)                          # cycle 1 starts with its warm-up
        self.assertAlmostEqual(w.lr_at(11), 1e-5 + (1.5e-4 - 1e-5) / 2)

    def test_matches_torch_without_decay(self):
        # gamma 1 must be torch's CosineAnnealingWarmRestarts (epoch-wise)
        p = torch.nn.Parameter(torch.zeros(1))
        opt = torch.optim.SGD([p], lr=3e-4)
        ref = torch.optim.lr_scheduler.CosineAnnealingWarmRestarts(opt, T_0=10, T_mult=2, eta_min=1e-6)
        s = WarmRestartSchedule(3e-4, constant_epochs=0, gamma=1.0, min_lr=1e-6, step_per="epoch")
        for e in range(80):
            self.assertAlmostEqual(opt.param_groups[0]["lr"], s.lr_at(e), delta=1e-12, msg="epoch %d" % e)
            opt.step()
            ref.step()


class TestAugment(unittest.TestCase):
    def setUp(self):
        self.rng = np.random.default_rng(5)
        self.rgb, self.depth, _ = block_scene(64, 96, 8, self.rng)
        np.testing.assert_array_equal(depth_of_colour(self.rgb), self.depth)

    def assertAligned(self, rgb, depth, min_fraction=0.999):
        dc = depth_of_colour(rgb)
        known = np.isfinite(dc)
        self.assertGreaterEqual(known.mean(), min_fraction)
        np.testing.assert_array_equal(dc[known], depth[known])

    def test_geometric_ops_keep_alignment(self):
        r, d = A.hflip(self.rgb, self.depth)
        self.assertAligned(r, d)
        self.assertFalse(np.array_equal(d, self.depth))
        for _ in range(5):
            r, d = A.random_crop(self.rgb, self.depth, (40, 56), self.rng)
            self.assertEqual(d.shape, (40, 56))
            self.assertAligned(r, d)
        # a factor-2 resize of 8-pixel blocks: area averaging stays inside blocks
        r, d = A.resize_image(self.rgb, (32, 48)), A.resize_depth(self.depth, (32, 48))
        self.assertAligned(r, d)
        r, d = A.resize_image(self.rgb, (128, 192)), A.resize_depth(self.depth, (128, 192))
        self.assertAligned(r, d, min_fraction=0.5)     # enlarging blends only at block edges

    def test_resize_depth_pixel_centres(self):
        d = np.arange(12, dtype=np.float32).reshape(3, 4)
        np.testing.assert_array_equal(A.resize_depth(d, (6, 8))[::2, ::2], d)
        np.testing.assert_array_equal(A.resize_depth(np.arange(8, dtype=np.float32)[None], (1, 4)), [[1, 3, 5, 7]])

    def test_cutdepth(self):
        for _ in range(20):
            out = A.cut_depth(self.rgb, self.depth, self.rng, max_depth=10.0)
            changed = np.any(np.abs(out - self.rgb) > 0, axis=(0, 2))
            cols = np.nonzero(changed)[0]
            self.assertGreater(len(cols), 0)
            self.assertEqual(cols[-1] - cols[0] + 1, len(cols))          # one contiguous vertical strip
            self.assertLessEqual(len(cols), int(0.75 * 96) + 1)
            strip = out[:, cols[0]:cols[-1] + 1]
            for ch in range(3):                                            # grey = depth / max_depth
                np.testing.assert_allclose(strip[..., ch], self.depth[:, cols[0]:cols[-1] + 1] / 10.0, rtol=1e-6)
            keep = np.ones(96, bool)
            keep[cols] = False
            self.assertAligned(out[:, keep], self.depth[:, keep])

    def test_photometric_ops_are_pixelwise(self):
        _, _, lab = block_scene(64, 96, 8, np.random.default_rng(5))
        ops = [(A.brightness, 0.15), (A.contrast, 1.2), (A.gamma, 0.8), (A.hue, 30.0), (A.saturation, 0.1),
               (A.value, -0.07)]
        for op, arg in ops:
            out = op(self.rgb.copy(), arg)
            self.assertEqual(out.shape, self.rgb.shape)
            self.assertGreater(np.abs(out - self.rgb).max(), 1e-3, op.__name__)
            for k in range(len(PALETTE)):                 # same input colour -> same output colour
                px = out[lab == k]
                if len(px):
                    self.assertLess(np.abs(px - px[0]).max(), 1e-6, op.__name__)
        # hand values
        np.testing.assert_allclose(A.gamma(np.full((1, 1, 3), 0.25, np.float32), 0.5), 0.5, rtol=1e-6)
        np.testing.assert_allclose(A.contrast(np.array([[[0.2] * 3, [0.6] * 3]], np.float32), 1.5),
                                   [[[0.1] * 3, [0.7] * 3]], rtol=1e-6)
        red = np.array([[[1.0, 0.0, 0.0]]], np.float32)
        np.testing.assert_allclose(A.hue(red, 120.0), [[[0, 1, 0]]], atol=1e-5)         # red -> green
        # S 0.5 -> 0.25 at V 1: min channel V (1 - S) = 0.75
        np.testing.assert_allclose(A.saturation(np.array([[[1.0, 0.5, 0.5]]], np.float32), -0.25),
                                   [[[1.0, 0.75, 0.75]]], atol=1e-5)
        np.testing.assert_allclose(A.value(red, -0.5), [[[0.5, 0, 0]]], atol=1e-6)

    def test_full_pipeline_alignment(self):
        # every op forced on: colour must still determine depth outside the CutDepth strip
        cfg = A.AugmentConfig(p_flip=1, p_brightness=1, p_contrast=1, p_gamma=1, p_hue=1, p_saturation=1,
                              p_value=1, p_cutdepth=0)
        tf = A.TrainTransform(10.0, crop=(48, 80), config=cfg)
        for seed in range(6):
            rgb, depth = tf((self.rgb * 255).round().astype(np.uint8), self.depth, np.random.default_rng(seed))
            self.assertEqual(rgb.shape, (48, 80, 3))
            self.assertEqual(rgb.dtype, np.float32)
            self.assertTrue(0 <= rgb.min() and rgb.max() <= 1)
            key = np.round(rgb.reshape(-1, 3) * 1e4).astype(np.int64)
            seen = {}
            for k, dv in zip(map(tuple, key), depth.ravel()):
                self.assertEqual(seen.setdefault(k, dv), dv)
            self.assertGreater(len(seen), 1)
        # geometric pipeline with a train-size resize (factor 2 of an even crop): exact alignment
        tf = A.TrainTransform(10.0, crop=(48, 80), train_size=(24, 40), config=A.AugmentConfig.none())
        for seed in range(6):
            rgb, depth = tf(self.rgb, self.depth, np.random.default_rng(seed))
            self.assertEqual(depth.shape, (24, 40))
            self.assertAligned(rgb, depth, min_fraction=0.5)

    def test_probabilities(self):
        tf = A.TrainTransform(10.0, config=A.AugmentConfig(p_brightness=0, p_contrast=0, p_gamma=0, p_hue=0,
                                                           p_saturation=0, p_value=0))
        rgb, depth, _ = block_scene(8, 16, 4, np.random.default_rng(0))
        depth[:, :8] = 1.0
        depth[:, 8:] = 2.0
        flips = cuts = 0
        n = 800
        for i in range(n):
            r, d = tf(rgb, depth, np.random.default_rng([1, i]))
            flips += d[0, 0] == 2.0
            cuts += not np.all(np.isfinite(depth_of_colour(r)))
        self.assertAlmostEqual(flips / n, 0.5, delta=0.06)
        self.assertAlmostEqual(cuts / n, 0.25, delta=0.05)


class TestLoss(unittest.TestCase):
    def test_pixels_beyond_max_depth_are_left_out(self):
        pred = torch.tensor([[[[2.0, 3.0, 5.0]]]])
        gt = torch.tensor([[[[2.5, 3.0, 14.0]]]])
        capped = SiLogLoss(max_depth=10.0)(pred, gt)
        d = torch.log(torch.tensor([2.5, 3.0])) - torch.log(torch.tensor([2.0, 3.0]))
        self.assertAlmostEqual(float(capped), math.sqrt(float((d * d).mean() - 0.5 * d.mean() ** 2)), places=6)
        self.assertGreater(float(SiLogLoss()(pred, gt)), float(capped))

    def test_hand_values(self):
        e = math.e
        pred = torch.tensor([1.0, 1.0, 1.0, 5.0]).view(1, 1, 2, 2)
        gt = torch.tensor([e, e, e * e, 0.0]).view(1, 1, 2, 2)     # last pixel invalid
        # d = log gt - log pred = (1, 1, 2): mean d^2 = 2, mean d = 4/3
        self.assertAlmostEqual(float(SiLogLoss()(pred, gt)), math.sqrt(2 - 0.5 * 16 / 9), places=5)
        self.assertAlmostEqual(float(make_loss("glpdepth")(pred, gt)), 1.0540926, places=5)
        self.assertAlmostEqual(float(make_loss("bts")(pred, gt)), 10 * math.sqrt(2 - 0.85 * 16 / 9), places=4)
        self.assertAlmostEqual(float(make_loss("bts")(pred, gt)), 6.9920590, places=4)
        # zero-mean error: lambda does not matter; min_depth excludes pixels
        p2 = torch.tensor([1.0, 2.0, 4.0]).view(1, 1, 1, 3)
        g2 = torch.tensor([2.0, 2.0, 2.0]).view(1, 1, 1, 3)
        self.assertAlmostEqual(float(SiLogLoss(0.85)(p2, g2)), math.sqrt(2 / 3) * math.log(2), places=5)
        # only gt = e^2 left: d = 2, sqrt(4 - 0.5 * 4)
        self.assertAlmostEqual(float(SiLogLoss(0.5, min_depth=3.0)(pred, gt)), math.sqrt(2), places=5)
        # batch pooled over images
        pb = torch.cat([pred, pred]).requires_grad_()
        loss = SiLogLoss()(pb, torch.cat([gt, gt]))
        self.assertAlmostEqual(float(loss), 1.0540926, places=5)
        loss.backward()
        self.assertEqual(float(pb.grad[0, 0, 1, 1]), 0.0)      # invalid pixel: no gradient
        # nothing valid: zero, still differentiable
        z = SiLogLoss()(pb, torch.zeros_like(pb))
        z.backward()
        self.assertEqual(float(z), 0.0)


class TestMetrics(unittest.TestCase):
    def test_hand_values(self):
        gt = torch.tensor([[1.0, 2.0], [4.0, 0.0]])
        m = image_metrics(gt * 1.1, gt, max_depth=10)
        self.assertAlmostEqual(m["d1"], 1.0)
        self.assertAlmostEqual(m["abs_rel"], 0.1, places=6)
        self.assertAlmostEqual(m["rmse"], 0.1 * math.sqrt((1 + 4 + 16) / 3), places=6)
        m = image_metrics(torch.tensor([[1.3, 2.0], [4.0, 7.0]]), gt, max_depth=10)
        self.assertAlmostEqual(m["d1"], 2 / 3)            # 1.3 / 1 > 1.25
        self.assertIsNone(image_metrics(gt, torch.zeros(2, 2)))
        self.assertEqual(int(crop_mask(480, 640, "nyu").sum()), 426 * 560)
        acc = MetricsAccumulator()
        acc.add({"d1": 1.0, "d2": 1, "d3": 1, "abs_rel": 0.2, "sq_rel": 0, "rmse": 1.0, "rmse_log": 0, "log10": 0,
                 "silog": 0})
        acc.add({"d1": 0.5, "d2": 1, "d3": 1, "abs_rel": 0.4, "sq_rel": 0, "rmse": 3.0, "rmse_log": 0, "log10": 0,
                 "silog": 0})
        r = acc.result()
        self.assertEqual((r["images"], r["d1"], r["rmse"]), (2, 0.75, 2.0))
        self.assertAlmostEqual(r["abs_rel"], 0.3)


class TestDatasets(unittest.TestCase):
    def test_lists_and_encodings(self):
        with tempfile.TemporaryDirectory() as tmp:
            write_dataset(tmp, 2, 16, 16)
            ds = ListDataset(os.path.join(tmp, "list.txt"))
            rgb, depth = ds[0]
            self.assertEqual((rgb.shape, rgb.dtype, depth.dtype), ((16, 16, 3), np.uint8, np.float32))
            self.assertAlmostEqual(float(depth[8, 8]), round(float(depth[8, 8]) * 1000) / 1000, places=6)
            self.assertEqual(float(depth[0, 0]), 0.0)
            # BTS style: leading '/', separate roots, focal column, 'None' depth, comments
            with open(os.path.join(tmp, "bts.txt"), "w") as f:
                f.write("# comment\n/scene/rgb_00000.png /scene/sync_depth_00000.png 518.8579\n"
                        "/scene/rgb_00001.png None 518.8579\n\n")
            ds = ListDataset(os.path.join(tmp, "bts.txt"), data_root=tmp, gt_root=tmp, depth_encoding="kitti")
            self.assertEqual((len(ds), ds.skipped), (1, 1))
            raw = cv2.imread(os.path.join(tmp, "scene/sync_depth_00000.png"), cv2.IMREAD_UNCHANGED)
            np.testing.assert_allclose(ds[0][1], raw / 256.0, rtol=1e-6)
            np.testing.assert_allclose(read_depth(os.path.join(tmp, "scene/sync_depth_00000.png"), "mm"),
                                       raw / 1000.0, rtol=1e-6)
            with open(os.path.join(tmp, "missing.txt"), "w") as f:
                f.write("a.png b.png\n")
            with self.assertRaises(IOError):
                ListDataset(os.path.join(tmp, "missing.txt"))

    def test_nyu_mat(self):
        try:
            import h5py
        except ImportError:
            self.skipTest("h5py not installed (Debian python3-h5py)")
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "nyu.mat")
            rng = np.random.default_rng(0)
            img = rng.integers(0, 256, size=(3, 480, 640, 3)).astype(np.uint8)   # N, H, W, C
            dep = rng.random((3, 480, 640)).astype(np.float32) * 9 + 0.5
            with h5py.File(path, "w") as f:       # MATLAB v7.3 column-major layout
                f["images"] = img.transpose(0, 3, 2, 1)
                f["depths"] = dep.transpose(0, 2, 1)
            ds = NyuMatDataset(path, [3, 1])
            self.assertEqual(len(ds), 2)
            rgb, depth = ds[0]
            np.testing.assert_array_equal(rgb, img[2])
            np.testing.assert_array_equal(depth, dep[2])


class TestSim2Real(unittest.TestCase):
    """The camera effects added to synthetic frames at training time (Sim2RealConfig)."""

    def img(self, seed=0, h=48, w=64):
        return np.random.default_rng(seed).random((h, w, 3)).astype(np.float32) * 0.8 + 0.1

    def test_white_balance_gains_have_mean_one(self):
        rgb = np.full((4, 4, 3), 0.5, np.float32)
        out = A.white_balance(rgb, [1.2, 1.0, 0.8])
        np.testing.assert_allclose(out[0, 0], [0.6, 0.5, 0.4], rtol=1e-6)

    def test_vignette_hand_values(self):
        out = A.vignette(np.ones((5, 7, 3), np.float32), 0.3)
        np.testing.assert_allclose(out[2, 3], 1.0, rtol=1e-6)        # centre
        np.testing.assert_allclose(out[0, 0], 0.7, rtol=1e-6)        # corner: 1 - 0.3
        np.testing.assert_allclose(out[2, 0], 1.0 - 0.3 * 9 / 13, rtol=1e-5)  # (3 / 3)^2 / (9 + 4) * 9

    def test_noise_grows_with_the_signal(self):
        rng = np.random.default_rng(1)
        dark = A.sensor_noise(np.full((200, 200, 3), 0.0, np.float32), 0.02, rng)
        bright = A.sensor_noise(np.full((200, 200, 3), 0.75, np.float32), 0.02, rng)
        self.assertAlmostEqual(float(dark.std()), 0.02 * 0.5, delta=0.001)    # sqrt(0.25)
        self.assertAlmostEqual(float(bright.std()), 0.02 * 1.0, delta=0.001)  # sqrt(1.0)

    def test_blur_and_jpeg_keep_the_image(self):
        rgb = cv2.GaussianBlur(self.img(), (0, 0), 2.0)
        self.assertAlmostEqual(float(A.blur(rgb, 1.0).mean()), float(rgb.mean()), delta=1e-3)
        q90, q30 = A.jpeg(rgb, 90), A.jpeg(rgb, 30)
        self.assertEqual(q90.dtype, np.float32)
        self.assertEqual(q90.shape, rgb.shape)
        e90, e30 = np.abs(q90 - rgb).mean(), np.abs(q30 - rgb).mean()
        self.assertLess(e90, 0.02)
        self.assertLess(e90, e30)

    def test_exposure_scales_the_light_not_the_pixel_values(self):
        # sRGB 0.5 is linear ((0.5 + 0.055) / 1.055)^2.4 = 0.21404; one stop down 0.10702, encoded
        # 1.055 x 0.10702^(1 / 2.4) - 0.055 = 0.36066 (brightness - 0.25 would give 0.25)
        grey = np.full((2, 2, 3), 0.5, np.float32)
        np.testing.assert_allclose(A.exposure(grey, -1.0), 0.36066, atol=2e-4)
        np.testing.assert_allclose(A.exposure(grey, 0.0), 0.5, atol=1e-5)
        dark = np.full((2, 2, 3), 0.02, np.float32)  # the linear toe: 0.02 / 12.92 x 2 x 12.92
        np.testing.assert_allclose(A.exposure(dark, 1.0), 0.04, atol=1e-6)
        np.testing.assert_allclose(A.exposure(np.ones((2, 2, 3), np.float32), 1.0), 1.0)  # clipped stays

    def test_exposure_needs_the_camera_effects_and_a_range(self):
        self.assertEqual(parse(["--sim2real-augment", "--exposure-stops=-1.5,0.5"]).exposure_stops, (-1.5, 0.5))
        for argv in (["--exposure-stops=-1,0"], ["--sim2real-augment", "--exposure-stops=1,-1"],
                     ["--sim2real-augment", "--exposure-stops=-9,0"], ["--sim2real-augment", "--exposure-stops=x"]):
            with self.assertRaises(SystemExit, msg=argv):
                parse(argv)

    def test_pipeline_leaves_depth_alone_and_repeats(self):
        rgb = self.img(3)
        depth = np.random.default_rng(4).random((48, 64)).astype(np.float32) * 9 + 0.5
        cfg = A.AugmentConfig.none()
        always = A.Sim2RealConfig(p_wb=1, p_noise=1, p_blur=1, p_vignette=1, p_jpeg=1)
        tf = A.TrainTransform(10.0, config=cfg, sim2real=always)
        r1, d1 = tf(rgb, depth, np.random.default_rng(9))
        r2, d2 = tf(rgb, depth, np.random.default_rng(9))
        np.testing.assert_array_equal(d1, depth)
        np.testing.assert_array_equal(r1, r2)
        self.assertGreater(float(np.abs(r1 - rgb).mean()), 0.005)
        plain, _ = A.TrainTransform(10.0, config=cfg)(rgb, depth, np.random.default_rng(9))
        np.testing.assert_allclose(plain, rgb, atol=1e-7)  # without sim2real: untouched


class TestRandConv(unittest.TestCase):
    """Random convolutions of the frames' texture (RandConvConfig): against a double-precision
    reference, the statistics they keep, and what the pipeline does with them."""

    def img(self, seed=0, h=20, w=24):
        return np.random.default_rng(seed).random((h, w, 3)).astype(np.float32)

    def test_convolution_matches_a_direct_sum(self):
        rgb = self.img(1)
        kernel = np.random.default_rng(2).normal(0, 0.3, (3, 3, 3, 3))
        padded = np.pad(rgb.astype(np.float64), ((1, 1), (1, 1), (0, 0)), mode="reflect")  # edge not repeated
        want = np.zeros(rgb.shape)
        for o in range(3):
            for i in range(3):
                for dy in range(3):
                    for dx in range(3):
                        want[..., o] += kernel[o, i, dy, dx] * padded[dy:dy + 20, dx:dx + 24, i]
        np.testing.assert_allclose(A.random_convolution(rgb, kernel), want, atol=1e-5)

    def test_one_pixel_kernel_is_a_colour_matrix(self):
        rgb = np.zeros((3, 3, 3), np.float32)
        rgb[1, 1] = [0.2, 0.4, 0.6]
        m = np.array([[1, 0, 0], [0.5, 0.5, 0], [0, -1, 2]], np.float64)
        out = A.random_convolution(rgb, m[:, :, None, None])
        np.testing.assert_allclose(out[1, 1], [0.2, 0.3, 0.8], atol=1e-6)
        np.testing.assert_allclose(out[0, 0], 0.0, atol=1e-7)

    def test_mix_keeps_each_channels_mean_and_deviation(self):
        rgb = self.img(3)
        kernel = np.random.default_rng(4).normal(0, 0.2, (3, 3, 5, 5))
        np.testing.assert_allclose(A.random_convolution_mix(rgb, kernel, 1.0), rgb, atol=1e-7)
        out = A.random_convolution_mix(rgb, kernel, 0.0)
        np.testing.assert_allclose(out.mean(axis=(0, 1)), rgb.mean(axis=(0, 1)), atol=1e-5)
        np.testing.assert_allclose(out.std(axis=(0, 1)), rgb.std(axis=(0, 1)), rtol=1e-4)
        self.assertGreater(float(np.abs(out - rgb).mean()), 0.05)  # but another image
        grey = np.full((8, 8, 3), 0.3, np.float32)  # no texture to scale: stays itself, no NaN
        np.testing.assert_allclose(A.random_convolution_mix(grey, kernel, 0.0), grey, atol=1e-6)

    def test_pipeline_changes_the_image_only_and_repeats(self):
        rgb = self.img(5, 48, 64)
        depth = np.random.default_rng(6).random((48, 64)).astype(np.float32) * 9 + 0.5
        cfg = A.AugmentConfig.none()
        tf = A.TrainTransform(10.0, config=cfg, rand_conv=A.RandConvConfig(p=1.0, mix=(0.0, 0.0)))
        r1, d1 = tf(rgb, depth, np.random.default_rng(7))
        r2, _ = tf(rgb, depth, np.random.default_rng(7))
        np.testing.assert_array_equal(d1, depth)
        np.testing.assert_array_equal(r1, r2)
        self.assertGreater(float(np.abs(r1 - rgb).mean()), 0.02)
        never = A.TrainTransform(10.0, config=cfg, rand_conv=A.RandConvConfig(p=0.0))
        np.testing.assert_allclose(never(rgb, depth, np.random.default_rng(7))[0], rgb, atol=1e-7)

    def test_probability_is_checked(self):
        self.assertEqual(parse(["--rand-conv", "0.5"]).rand_conv, 0.5)
        self.assertEqual(parse([]).rand_conv, 0.0)
        for bad in ("1.5", "-0.1", "half", "nan"):
            with self.assertRaises(SystemExit, msg=bad):
                parse(["--rand-conv", bad])


class TestMultiScale(unittest.TestCase):
    def test_transform_uses_the_batch_scale(self):
        rgb = np.random.default_rng(0).random((96, 128, 3)).astype(np.float32)
        depth = np.random.default_rng(1).random((96, 128)).astype(np.float32) + 1
        tf = A.TrainTransform(10.0, scales=[((48, 64), (40, 56)), ((96, 128), (80, 112))], config=A.AugmentConfig.none())
        r0, d0 = tf(rgb, depth, np.random.default_rng(2), scale=0)
        r1, d1 = tf(rgb, depth, np.random.default_rng(2), scale=1)
        self.assertEqual((r0.shape, d0.shape), ((40, 56, 3), (40, 56)))
        self.assertEqual((r1.shape, d1.shape), ((80, 112, 3), (80, 112)))
        with self.assertRaises(ValueError):
            A.TrainTransform(10.0, train_size=(48, 64), scales=[((48, 64), None)])

    def test_sampler_one_scale_per_batch_and_resume(self):
        from tstdepth.train.trainer import EpochSampler
        s = EpochSampler(64, 4, seed=5, scale_weights=[0.7, 0.3])
        s.set_epoch(2)
        items = list(iter(s))
        batches = [items[i:i + 4] for i in range(0, len(items), 4)]
        scales = [b[0][2] for b in batches]
        for b in batches:
            self.assertEqual(len({k[2] for k in b}), 1)
            self.assertTrue(all(k[0] == 2 for k in b))
        self.assertEqual(set(scales), {0, 1})
        s.set_epoch(2, start_batch=5)  # a resumed epoch sees the same scales for its batches
        resumed = list(iter(s))
        self.assertEqual([resumed[i][2] for i in range(0, len(resumed), 4)], scales[5:])
        many = EpochSampler(4000, 1, seed=1, scale_weights=[3, 1])
        share = np.mean([k[2] for k in iter(many)])
        self.assertAlmostEqual(share, 0.25, delta=0.03)

    def test_config_checks(self):
        with self.assertRaises(SystemExit):
            parse(["--scales", "48x64,96x128", "--scale-weights", "1,2,3"])
        with self.assertRaises(SystemExit):
            parse(["--scale-weights", "1,2"])
        with self.assertRaises(SystemExit):  # argparse error
            parse(["--scales", "48x64:oops"])
        a = parse(["--scales", "48x64:40x56,96x128", "--val-size", "48x64,96x128"])
        self.assertIsNone(a.crop)
        self.assertIsNone(a.train_size)


class TestCheckpointWeights(unittest.TestCase):
    """load_weights: the weights the trainer's --init-weights, the exporter and average_weights.py
    read, whichever of the three forms a file holds them in."""

    def test_every_form_gives_the_same_plain_state_dict(self):
        sd = {"a.weight": torch.arange(6.0).reshape(2, 3), "a.bias": torch.tensor([1.0, -2.0])}
        forms = {"bare": sd,
                 "training checkpoint, DDP-wrapped": {"model": {"module." + k: v for k, v in sd.items()},
                                                      "epoch": 3},
                 "under state_dict": {"state_dict": sd, "meta": "x"}}
        with tempfile.TemporaryDirectory() as tmp:
            for name, obj in forms.items():
                path = os.path.join(tmp, "w.pt")
                torch.save(obj, path)
                got = ckpt.load_weights(path)
                self.assertEqual(sorted(got), sorted(sd), name)
                for k, v in sd.items():
                    self.assertTrue(torch.equal(got[k], v), (name, k))


class TestTraining(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="tst_train_test_")
        cls.train_list = write_dataset(os.path.join(cls.tmp, "train"), 6, 64, 64, seed=1)
        cls.val_list = write_dataset(os.path.join(cls.tmp, "val"), 2, 64, 64, seed=2)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def test_steps_lower_the_loss(self):
        args = tiny_args(self.tmp, self.train_list, extra=["--no-augment", "--lr", "1e-3", "--output",
                                                           os.path.join(self.tmp, "fit")])
        t = Trainer(args, log=lambda *a: None)
        x, d, _ = next(iter(t.train_loader))
        losses = [t.train_step(x, d, 1e-3) for _ in range(16)]
        self.assertLess(np.mean(losses[-3:]), 0.8 * losses[0], losses)

    def _gradients(self, bf16):
        # from the bundled weights: --bf16 is for fine-tuning them (at random initialisation the
        # encoder's gradients are small enough for bfloat16's rounding to dominate them)
        extra = ["--no-augment", "--output", os.path.join(self.tmp, "grad"),
                 "--init-weights", os.path.join(os.path.dirname(TOOLS), "models", "tst.pt")] + (["--bf16"] if bf16 else [])
        t = Trainer(tiny_args(self.tmp, self.train_list, extra=extra), log=lambda *a: None)
        x, d, _ = next(iter(t.train_loader))
        t.model.train()
        with t.autocast():
            pred = t.model(x)
        t.criterion(pred.float(), d).backward()
        return pred, torch.cat([p.grad.flatten() for p in t.model.parameters() if p.grad is not None])

    def test_bf16_forward_and_gradients_follow_float32(self):
        # same seed, same weights and batch: bfloat16 keeps ~3 significant digits, so the
        # prediction agrees to ~1 % and the gradient points the same way (float32 is the reference)
        pred32, g32 = self._gradients(False)
        pred16, g16 = self._gradients(True)
        self.assertEqual(pred32.dtype, torch.float32)
        self.assertEqual(pred16.dtype, torch.bfloat16)
        rel = ((pred16.float() - pred32).abs() / pred32.abs()).median()
        self.assertLess(float(rel), 0.02)
        self.assertGreater(float(rel), 0.0)     # it did run in bfloat16
        cos = float(torch.nn.functional.cosine_similarity(g16, g32, dim=0))
        self.assertGreater(cos, 0.9)     # measured 0.965 here

    def test_bf16_steps_lower_the_loss(self):
        args = tiny_args(self.tmp, self.train_list, extra=["--no-augment", "--lr", "1e-3", "--bf16", "--output",
                                                           os.path.join(self.tmp, "fit16")])
        t = Trainer(args, log=lambda *a: None)
        x, d, _ = next(iter(t.train_loader))
        losses = [t.train_step(x, d, 1e-3) for _ in range(16)]
        self.assertLess(np.mean(losses[-3:]), 0.8 * losses[0], losses)
        self.assertTrue(all(p.dtype == torch.float32 for p in t.model.parameters()))

    def _bn_step(self, freeze):
        extra = ["--no-augment", "--output", os.path.join(self.tmp, "bn")] + (["--freeze-bn"] if freeze else [])
        t = Trainer(tiny_args(self.tmp, self.train_list, extra=extra), log=lambda *a: None)
        x, d, _ = next(iter(t.train_loader))
        bns = batchnorm_layers(t.model)
        before = [(m.running_mean.clone(), m.running_var.clone(), m.weight.detach().clone()) for m in bns]
        t.model.eval()
        with torch.no_grad():
            eval_loss = float(t.criterion(t.model(x).float(), d))
        loss = t.train_step(x, d, 1e-3)
        stats_moved = any(not torch.equal(m.running_mean, b[0]) or not torch.equal(m.running_var, b[1])
                          for m, b in zip(bns, before))
        weights_moved = any(not torch.equal(m.weight.detach(), b[2]) for m, b in zip(bns, before))
        return loss, eval_loss, stats_moved, weights_moved, t

    def test_freeze_bn_trains_the_network_as_deployed(self):
        # --freeze-bn: the training forward is the eval-mode forward (running statistics), the
        # statistics stay, and BatchNorm's own scale and shift still learn
        loss, eval_loss, stats_moved, weights_moved, t = self._bn_step(True)
        self.assertAlmostEqual(loss, eval_loss, places=5)
        self.assertFalse(stats_moved)
        self.assertTrue(weights_moved)
        self.assertTrue(t.model.training)       # the rest of the network is in training mode
        # without it: batch statistics (another loss) and the running statistics move
        loss, eval_loss, stats_moved, weights_moved, _ = self._bn_step(False)
        self.assertGreater(abs(loss - eval_loss), 1e-4)
        self.assertTrue(stats_moved and weights_moved)

    def test_multi_scale_run_validates_at_each_size(self):
        out = os.path.join(self.tmp, "ms")
        args = tiny_args(self.tmp, self.train_list, self.val_list,
                         ["--scales", "32x32:24x24,64x64:48x48", "--val-size", "32x32,64x64", "--epochs", "1",
                          "--sim2real-augment", "--output", out, "--no-export"])
        t = Trainer(args, log=lambda *a: None)
        shapes = {tuple(x.shape[-2:]) for x, _, _ in t.train_loader}
        self.assertTrue(shapes <= {(24, 24), (48, 48)} and shapes, shapes)
        self.assertEqual(t.train(), "done")
        row = t.state["history"][-1]
        by = row["val"]["by_size"]
        self.assertEqual(sorted(by), ["32x32", "64x64"])
        self.assertAlmostEqual(row["d1"], (by["32x32"]["d1"] + by["64x64"]["d1"]) / 2, places=9)

    def test_log_every_logs_the_running_loss_every_n_batches(self):
        lines = []
        args = tiny_args(self.tmp, self.train_list,
                         extra=["--no-augment", "--epochs", "1", "--log-every", "2", "--batch-size", "1",
                                "--output", os.path.join(self.tmp, "logn"), "--no-export"])
        t = Trainer(args, log=lines.append)
        self.assertEqual(t.train(), "done")
        nb = t.sampler.batches_per_epoch()
        batch_lines = [s for s in lines if " batch " in s]
        self.assertGreaterEqual(nb, 4)
        self.assertEqual([s.split(" batch ")[1].split()[0] for s in batch_lines],
                         ["%d/%d" % (b, nb) for b in range(2, nb + 1, 2)])
        self.assertTrue(all(" loss " in s and "img/s" in s for s in batch_lines))
        with self.assertRaises(SystemExit):
            tiny_args(self.tmp, self.train_list, extra=["--log-every", "-1"])

    def test_resume_is_exact(self):
        out_a, out_b = os.path.join(self.tmp, "ra"), os.path.join(self.tmp, "rb")
        quiet = dict(log=lambda *a: None)
        straight = Trainer(tiny_args(self.tmp, self.train_list, self.val_list, ["--output", out_a]), **quiet)
        self.assertEqual(straight.train(max_steps=4), "stopped")          # 3 batches/epoch: epoch 0 + 1 batch
        first = Trainer(tiny_args(self.tmp, self.train_list, self.val_list, ["--output", out_b]), **quiet)
        self.assertEqual(first.train(max_steps=2), "stopped")             # mid-epoch checkpoint
        s = torch.load(os.path.join(out_b, "last.pt"))
        self.assertEqual((s["trainer"]["epoch"], s["trainer"]["batch"]), (0, 2))
        resumed = Trainer(tiny_args(self.tmp, self.train_list, self.val_list, ["--output", out_b]), **quiet)
        resumed.resume(os.path.join(out_b, "last.pt"))
        self.assertEqual(resumed.train(max_steps=2), "stopped")
        self.assertEqual((resumed.state["epoch"], resumed.state["batch"], resumed.state["global_step"]), (1, 1, 4))
        for (k, a), b in zip(straight.model.state_dict().items(), resumed.model.state_dict().values()):
            self.assertTrue(torch.equal(a, b), k)
        oa, ob = straight.optimizer.state_dict(), resumed.optimizer.state_dict()
        for k in oa["state"]:
            for name in ("exp_avg", "exp_avg_sq"):
                self.assertTrue(torch.equal(oa["state"][k][name], ob["state"][k][name]))
        self.assertEqual(oa["param_groups"][0]["lr"], ob["param_groups"][0]["lr"])
        ha, hb = straight.state["history"], resumed.state["history"]
        self.assertEqual(len(ha), 1)
        self.assertEqual({k: v for k, v in ha[0].items() if k not in ("images_per_s", "seconds")},
                         {k: v for k, v in hb[0].items() if k not in ("images_per_s", "seconds")})
        self.assertIn("d1", ha[0])
        self.assertTrue(os.path.exists(os.path.join(out_a, "curves.png")))
        # the schedule comes from the command line on resume, not from the checkpoint
        longer = Trainer(tiny_args(self.tmp, self.train_list, self.val_list,
                                   ["--output", out_b, "--epochs", "7", "--t0", "3"]), **quiet)
        longer.resume(os.path.join(out_b, "last.pt"))
        self.assertEqual((longer.schedule.t0, longer.cfg.epochs), (3, 7))
        self.assertAlmostEqual(longer.schedule.lr_at(1.0), 3e-4 * (1 + math.cos(math.pi / 3)) / 2)
        # time budget: stops after one step with a checkpoint
        budget = Trainer(tiny_args(self.tmp, self.train_list, None, ["--output", os.path.join(self.tmp, "rc")]), **quiet)
        self.assertEqual(budget.train(time_budget_s=0.0), "stopped")
        self.assertEqual(torch.load(os.path.join(self.tmp, "rc", "last.pt"))["trainer"]["global_step"], 1)

    def test_cli_run_exports(self):
        import onnx
        sys.path.insert(0, TOOLS)
        import train as train_cli
        out = os.path.join(self.tmp, "cli")
        rc = train_cli.main(["--train-list", self.train_list, "--val-list", self.val_list, "--output", out,
                             "--crop", "48x48", "--train-size", "32x32", "--val-size", "32x32", "--batch-size", "3",
                             "--epochs", "1", "--constant-epochs", "1", "--workers", "1", "--threads", "2",
                             "--no-progress", "--variant", "TST-S", "--export-size", "64x64"])
        self.assertEqual(rc, 0)
        for f in ("last.pt", "best.pt", "history.json", "curves.png", "tst-s.pt", "tst-s.onnx",
                  "tst-s_standard_64x64.onnx"):
            self.assertTrue(os.path.exists(os.path.join(out, f)), f)
        with open(os.path.join(out, "history.json")) as f:
            h = json.load(f)
        self.assertEqual(len(h), 1)
        self.assertIn("d1", h[0])
        meta = {p.key: p.value for p in onnx.load(os.path.join(out, "tst-s.onnx")).metadata_props}
        self.assertEqual((meta["tstdepth.variant"], meta["tstdepth.form"]), ("TST-S", "dnn"))
        self.assertEqual((meta["tstdepth.input_size"], meta["tstdepth.fused_ops"]), ("32x32", "1"))   # the val size
        # synthetic indoor frames: NYU's Kinect (fx 518.8579 at 640 wide, fy 519.4696 at 480 high)
        self.assertAlmostEqual(float(meta["tstdepth.focal_x_per_width"]), 518.8579 / 640, places=7)
        self.assertAlmostEqual(float(meta["tstdepth.focal_y_per_height"]), 519.4696 / 480, places=7)
        self.assertEqual(cv2.imread(os.path.join(out, "curves.png")).shape[2], 3)

    def test_kitti_runs_export_kittis_camera_and_range(self):
        # --dataset kitti (KITTI, or the synthetic street frames, which use KITTI's camera): the model
        # records P2's focal lengths (721.5377 px at 1242x375) and the 80 m range
        import onnx
        out = os.path.join(self.tmp, "kitti_export")
        t = Trainer(tiny_args(self.tmp, self.train_list, None, ["--dataset", "kitti", "--resize", "none",
                                                                "--variant", "TST-S", "--export-size", "64x64",
                                                                "--output", out]), log=lambda *a: None)
        t.export()
        for f in ("tst-s.onnx", "tst-s_standard_64x64.onnx"):
            meta = {p.key: p.value for p in onnx.load(os.path.join(out, f)).metadata_props}
            self.assertAlmostEqual(float(meta["tstdepth.focal_x_per_width"]), 721.5377 / 1242, places=7, msg=f)
            self.assertAlmostEqual(float(meta["tstdepth.focal_y_per_height"]), 721.5377 / 375, places=7, msg=f)
            self.assertEqual(float(meta["tstdepth.max_depth"]), 80.0)

    def test_one_sigterm_stops_with_a_checkpoint(self):
        # A single SIGTERM to the main process (what a scheduler sends) must finish the step, write
        # last.pt and exit 0, with DataLoader workers running.
        out = os.path.join(self.tmp, "sigterm")
        cmd = [sys.executable, "-u", os.path.join(TOOLS, "train.py"), "--train-list", self.train_list,
               "--output", out, "--crop", "none", "--batch-size", "2", "--workers", "1", "--threads", "1",
               "--val-list", self.val_list, "--epochs", "100000", "--constant-epochs", "100000", "--no-progress",
               "--variant", "TST-S"]
        p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, universal_newlines=True)
        try:
            lines = []
            for line in p.stdout:               # wait until a first epoch ended (training is running)
                lines.append(line)
                if line.startswith("epoch 1/"):
                    break
            p.send_signal(signal.SIGTERM)
            rest, _ = p.communicate(timeout=120)
        finally:
            if p.poll() is None:
                p.kill()
        log = "".join(lines) + rest
        self.assertEqual(p.returncode, 0, log[-3000:])
        self.assertIn("continue with --resume", log)
        self.assertTrue(os.path.exists(os.path.join(out, "last.pt")))


    def test_kill_nine_then_resume_gives_the_same_history(self):
        # SIGKILL (no handler runs) once the first epoch has ended, then the same command with
        # --resume auto: the finished run's per-epoch metrics equal those of an uninterrupted run.
        def cmd(out):
            return [sys.executable, "-u", os.path.join(TOOLS, "train.py"), "--train-list", self.train_list,
                    "--output", out, "--crop", "none", "--batch-size", "2", "--workers", "1", "--threads", "1",
                    "--val-list", self.val_list, "--epochs", "3", "--constant-epochs", "3", "--no-progress",
                    "--variant", "TST-S", "--resume", "auto", "--no-export"]
        whole, killed = os.path.join(self.tmp, "k9_whole"), os.path.join(self.tmp, "k9_killed")
        subprocess.run(cmd(whole), check=True, stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
        p = subprocess.Popen(cmd(killed), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, universal_newlines=True)
        try:
            for line in p.stdout:
                if line.startswith("epoch 2/"):
                    break
            p.kill()
            p.wait(timeout=60)
        finally:
            if p.poll() is None:
                p.kill()
        self.assertEqual(p.returncode, -signal.SIGKILL)
        subprocess.run(cmd(killed), check=True, stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)

        def metrics(out):
            with open(os.path.join(out, "history.json")) as f:
                return [{k: v for k, v in row.items() if k not in ("images_per_s", "seconds")} for row in json.load(f)]
        self.assertEqual(len(metrics(whole)), 3)
        self.assertEqual(metrics(whole), metrics(killed))

@unittest.skipUnless(torch.distributed.is_available() and torch.distributed.is_gloo_available(),
                     "torch.distributed with gloo is not available")
class TestDistributed(unittest.TestCase):
    def test_two_process_gloo(self):
        with tempfile.TemporaryDirectory() as tmp:
            train_list = write_dataset(os.path.join(tmp, "d"), 12, 64, 64, seed=4)
            out = os.path.join(tmp, "out")
            # --redirects 1 --tee 1: Debian's torch 1.13 torchrun fails on Python 3.11 with the
            # default "0" (its Std enum lookup); stdout is still shown, stderr is not redirected.
            cmd = [sys.executable, "-m", "torch.distributed.run", "--standalone", "--nproc_per_node=2",
                   "--redirects", "1", "--tee", "1", os.path.join(TOOLS, "train.py"),
                   "--train-list", train_list, "--output", out, "--crop", "none", "--batch-size", "2",
                   "--workers", "0", "--threads", "1", "--no-progress", "--max-steps", "2", "--epochs", "1"]
            env = dict(os.environ, OMP_NUM_THREADS="1")
            p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, env=env, timeout=240,
                               universal_newlines=True)
            self.assertEqual(p.returncode, 0, p.stdout[-3000:])
            self.assertIn("2 process(es)", p.stdout)
            s = torch.load(os.path.join(out, "last.pt"))
            self.assertEqual((s["world_size"], s["trainer"]["global_step"], s["trainer"]["batch"]), (2, 2, 2))


if __name__ == "__main__":
    unittest.main()
