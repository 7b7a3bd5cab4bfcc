# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
"""Unit tests of the reference model, the MAC counter and the exporter.

  /usr/bin/python3 -m unittest discover -s test/tools
"""

import contextlib
import copy
import io
import os
import sys
import tempfile
import unittest
import warnings

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(HERE)), "tools"))

import numpy as np  # noqa: E402
import torch  # noqa: E402
import torch.nn.functional as F  # noqa: E402

from tstdepth import onnx_ops  # noqa: E402
from tstdepth.complexity import module_params, profile, summarize  # noqa: E402
from tstdepth.model import TST, count_params  # noqa: E402

torch.set_num_threads(2)
warnings.filterwarnings("ignore")

SIZES = ((240, 320), (480, 640), (192, 640), (384, 1280))
# TST_SPEC section 5, thop<=0.0.31 row (GMACs)
SPEC_MACS = {"TST": (0.670, 2.655, 1.062, 4.248), "TST-S": (0.558, 2.213, 0.885, 3.541)}
SPEC_PARAMS = {"TST": 1795847, "TST-S": 1272695}

_PROFILE_CACHE = {}


def cached_profile(variant, size, attention="cross"):
    key = (variant, size, attention)
    if key not in _PROFILE_CACHE:
        _PROFILE_CACHE[key] = profile(TST(variant, attention=attention), size)
    return _PROFILE_CACHE[key]


class TestParams(unittest.TestCase):
    def test_total_params(self):
        for v, n in SPEC_PARAMS.items():
            self.assertEqual(count_params(TST(v)), n, v)

    def test_part_params(self):
        # TST_SPEC 4.4 part table
        for v, enc, conn in (("TST", 1097056, 349184), ("TST-S", 688272, 241984)):
            m = TST(v)
            self.assertEqual(count_params(m.encoder), enc)
            self.assertEqual(count_params(m.connection), conn)
            self.assertEqual(count_params(m.decoder) + count_params(m.head), SPEC_PARAMS[v] - enc - conn)

    def test_ablation_params(self):
        # TST_SPEC 6: no connection module -> 1.4467 M (TST), 1.0307 M (TST-S)
        self.assertEqual(round(count_params(TST("TST", attention="none")) / 1e6, 4), 1.4467)
        self.assertEqual(round(count_params(TST("TST-S", attention="none")) / 1e6, 4), 1.0307)
        # self-attention: k/v projections read C_n instead of C_g channels
        n_self = count_params(TST("TST", attention="self"))
        diff = sum((160 - c) * 48 * h for c, h in ((64, 2), (128, 4), (160, 5)))
        self.assertEqual(SPEC_PARAMS["TST"] - n_self, diff)

    def test_running_stats_not_counted(self):
        m = TST("TST-S")
        n_buffers = sum(b.numel() for name, b in m.named_buffers() if "running" in name)
        self.assertGreater(n_buffers, 0)
        self.assertEqual(count_params(m), SPEC_PARAMS["TST-S"])


class TestMacs(unittest.TestCase):
    def test_total_macs(self):
        for v, spec in SPEC_MACS.items():
            for size, g in zip(SIZES, spec):
                macs = cached_profile(v, size)["macs"] / 1e9
                self.assertLess(abs(macs - g) / g, 0.005, "%s %s: %.4f G vs %.3f G" % (v, size, macs, g))

    def test_attention_matmuls_separate(self):
        # TST_SPEC 5: 3.4 / 47.5 / 7.6 / 121.7 M at the four sizes
        for size, m in zip(SIZES, (3.4, 47.5, 7.6, 121.7)):
            self.assertAlmostEqual(cached_profile("TST", size)["attn_macs"] / 1e6, m, delta=0.06)

    def test_layer_table_rows(self):
        # (module, TST params, TST MACs [M], TST-S params, TST-S MACs [M]) from TST_SPEC 4.4 at 480x640
        rows = [
            ("encoder.stem", 464, 35.64, 464, 35.64),
            ("encoder.layers.1", 3968, 142.54, 3440, 132.40),
            ("encoder.layers.7", 243776, 162.99, 145984, 94.60),
            ("encoder.layers.9", 320000, 96.00, 206848, 62.05),
            ("connection.0.attn", 21888, 6.57, 17248, 5.17),
            ("connection.0.mlp", 18048, 5.41, 10464, 3.14),
            ("connection.0.up", 0, 3.38, 0, 2.53),
            ("connection.1.attn", 56064, 16.82, 43712, 13.11),
            ("connection.2.mlp", 106560, 31.97, 68864, 20.66),
            ("connection.2.up", 0, 0.53, 0, 0.42),
            ("decoder.bot_conv", 10304, 3.09, 8256, 2.48),
            ("decoder.skip_conv3", 4160, 19.97, 3136, 15.05),
            ("decoder.fusion1", 93026, 27.91, 93026, 27.91),
            ("decoder.up1", 0, 0.84, 0, 0.84),
            ("decoder.fusion3", 93026, 446.52, 93026, 446.52),
            ("decoder.up3", 0, 13.52, 0, 13.52),
            ("head", 37505, 720.10, 37505, 720.10),
        ]
        models = {"TST": TST("TST"), "TST-S": TST("TST-S")}
        for name, p_b, m_b, p_s, m_s in rows:
            for v, p, mm in (("TST", p_b, m_b), ("TST-S", p_s, m_s)):
                self.assertEqual(module_params(models[v], name), p, "%s %s params" % (v, name))
                macs = summarize(cached_profile(v, (480, 640))["per_module"], name) / 1e6
                self.assertAlmostEqual(macs, mm, delta=0.0051, msg="%s %s MACs %.3f" % (v, name, macs))

    def test_final_upsampling_not_counted(self):
        per = cached_profile("TST", (480, 640))["per_module"]
        self.assertEqual(per.get("final_up", 0), 0)
        self.assertAlmostEqual(summarize(per, "encoder") / 1e9, 1.185, delta=0.0006)


class TestShapes(unittest.TestCase):
    def test_output_shapes(self):
        for v in ("TST", "TST-S"):
            m = TST(v).eval()
            for h, w in SIZES:
                with torch.no_grad():
                    y = m(torch.randn(1, 3, h, w))
                self.assertEqual(tuple(y.shape), (1, 1, h, w))
                self.assertTrue(bool(((y >= 0) & (y <= 10.0)).all()))

    def test_odd_size_and_batch(self):
        m = TST("TST-S", max_depth=80.0).eval()
        with torch.no_grad():
            y = m(torch.randn(2, 3, 200, 300))
        self.assertEqual(tuple(y.shape), (2, 1, 200, 300))
        self.assertLessEqual(float(y.max()), 80.0)

    def test_ablation_shapes(self):
        for att in ("self", "none"):
            m = TST("TST", attention=att).eval()
            with torch.no_grad():
                self.assertEqual(tuple(m(torch.randn(1, 3, 240, 320)).shape), (1, 1, 240, 320))

    def test_bad_arguments(self):
        with self.assertRaises(ValueError):
            TST("TST-XL")
        with self.assertRaises(ValueError):
            TST("TST", attention="both")


class TestNumerics(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        from tstdepth.random_init import image_like, randomize
        cls.image_like = staticmethod(image_like)
        cls.model = randomize(TST("TST"), seed=5).eval()

    def test_forms_agree(self):
        x = torch.from_numpy(self.image_like((1, 3, 240, 320), 1))
        m = self.model
        with torch.no_grad():
            ref = m(x)
            outs = {}
            for form, fused in (("dnn", False), ("dnn", True), ("standard", False)):
                m.set_form(form, fused)
                outs[form + (" fused" if fused else "")] = m(x)
            m.set_form("torch")
        for form, y in outs.items():
            self.assertLess(float((y - ref).abs().max()), 2e-4, form)

    def test_random_bn_output_spread(self):
        x = torch.from_numpy(self.image_like((1, 3, 480, 640), 2))
        with torch.no_grad():
            y = self.model(x)
        self.assertGreater(float(y.std()), 0.5)
        self.assertGreater(float(y.min()), 0.0)
        self.assertLess(float(y.max()), 10.0)
        # the attention projection BN (gamma init 0) is non-trivial after randomisation
        self.assertGreater(float(self.model.connection[0].attn.proj[1].bn.weight.abs().min()), 0.1)

    def test_attention_module_matches_contract_reference(self):
        m = copy.deepcopy(self.model).double()
        attn = m.connection[1].attn
        t, g = torch.randn(2, 128, 5, 6, dtype=torch.float64), torch.randn(2, 160, 4, 7, dtype=torch.float64)
        with torch.no_grad():
            a = attn(t, g)
            b = onnx_ops.attention_ref(t, g, attn.num_heads, attn.key_dim, attn.value_dim, attn.scale, 1e-5,
                                       *attn.unfolded_blobs())
        self.assertLess(float((a - b).abs().max()), 1e-10)

    def test_attention_scale(self):
        m = TST("TST", attn_scale=16 ** -0.5)
        self.assertAlmostEqual(m.connection[0].attn.scale, 0.25)
        self.assertEqual(TST("TST").connection[2].attn.scale, 1.0)

    def test_pool_and_resize_matrices(self):
        x = torch.randn(2, 3, 30, 40, dtype=torch.float64)
        for (h, w) in ((8, 10), (15, 20), (7, 9), (31, 45)):
            ref = torch.zeros(1, 1, h, w)
            self.assertLess(float((onnx_ops.adaptive_pool_ref(x, ref) - F.adaptive_avg_pool2d(x, (h, w))).abs().max()), 1e-12)
            self.assertLess(float((onnx_ops.resize_ref(x, ref) - F.interpolate(
                x, size=(h, w), mode="bilinear", align_corners=False)).abs().max()), 1e-12)


class TestPixelScaleCalibration(unittest.TestCase):
    """TST's output_gain / width_exponent buffers: depth x gain x (W / 320) ^ exponent."""

    @classmethod
    def setUpClass(cls):
        from tstdepth.random_init import image_like, randomize
        cls.image_like = staticmethod(image_like)
        cls.plain = randomize(TST("TST-S"), seed=8).eval()
        cls.calibrated = copy.deepcopy(cls.plain)
        cls.calibrated.output_gain.fill_(1.25)
        cls.calibrated.width_exponent.fill_(-0.5)

    def test_identity_by_default_and_for_checkpoints_without_it(self):
        m = TST("TST-S")
        self.assertEqual((float(m.output_gain), float(m.width_exponent), float(m.scale_reference_width)),
                         (1.0, 0.0, 320.0))
        sd = {k: v for k, v in self.calibrated.state_dict().items()
              if k not in ("output_gain", "width_exponent", "scale_reference_width")}
        m.load_state_dict(sd)  # strict: the missing buffers take the identity values
        self.assertEqual((float(m.output_gain), float(m.width_exponent)), (1.0, 0.0))
        m.load_state_dict(self.calibrated.state_dict())
        self.assertEqual((float(m.output_gain), float(m.width_exponent)), (1.25, -0.5))

    def test_scale_is_the_gain_times_the_width_ratio_power(self):
        for (h, w), factor in (((240, 320), 1.25), ((480, 640), 1.25 * 2 ** -0.5), ((96, 160), 1.25 * 2 ** 0.5)):
            x = torch.from_numpy(self.image_like((1, 3, h, w), 3))
            with torch.no_grad():
                ratio = self.calibrated(x) / self.plain(x)
            self.assertLess(float((ratio - factor).abs().max()), 1e-5, (h, w))

    def test_fused_dnn_and_standard_forms_agree(self):
        m = self.calibrated
        for size in ((240, 320), (480, 640)):
            x = torch.from_numpy(self.image_like((1, 3) + size, 4))
            with torch.no_grad():
                ref = m(x)
                for form, fused in (("dnn", True), ("standard", False)):
                    m.set_form(form, fused)
                    y = m(x)
                    m.set_form("torch")
                    # float32 sums in other orders: 2.4e-4 m measured at 480x640
                    self.assertLess(float((y - ref).abs().max()), 4e-4, (form, size))

    def test_unfused_dnn_form_refuses_a_width_exponent(self):
        m = self.calibrated
        m.set_form("dnn", False)
        try:
            with self.assertRaisesRegex(ValueError, "fused"):
                m(torch.zeros(1, 3, 64, 64))
        finally:
            m.set_form("torch")

    def test_export_records_it(self):
        from tstdepth.export import export_model
        tmp = tempfile.mkdtemp(prefix="tstdepth_test_")
        m = export_model(self.calibrated, os.path.join(tmp, "c.onnx"), "dnn", size=(240, 320), fused=True)
        head = next(n for n in m.graph.node if n.op_type == "DepthHead")
        attrs = {a.name: a.f for a in head.attribute}
        self.assertAlmostEqual(attrs["max_depth"], 12.5, places=5)
        self.assertAlmostEqual(attrs["width_exponent"], -0.5, places=6)
        self.assertAlmostEqual(attrs["reference_width"], 80.0, places=6)
        meta = {p.key: p.value for p in m.metadata_props}
        self.assertEqual((float(meta["tstdepth.output_gain"]), float(meta["tstdepth.width_exponent"])),
                         (1.25, -0.5))
        plain = export_model(self.plain, os.path.join(tmp, "p.onnx"), "dnn", size=(240, 320), fused=True)
        head = next(n for n in plain.graph.node if n.op_type == "DepthHead")
        self.assertEqual(sorted(a.name for a in head.attribute), ["max_depth"])


class TestExport(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        import onnx
        from tstdepth.export import build_model, export_model
        cls.tmp = tempfile.mkdtemp(prefix="tstdepth_test_")
        cls.model = build_model("TST-S", seed=4, random_bn_stats=True)
        cls.dnn = export_model(cls.model, os.path.join(cls.tmp, "dnn.onnx"), "dnn", size=(240, 320))
        cls.std = export_model(cls.model, os.path.join(cls.tmp, "std.onnx"), "standard", size=(192, 640))
        cls.onnx = onnx

    def test_dnn_form_ops(self):
        ops = {(n.domain, n.op_type) for n in self.dnn.graph.node}
        for op in ("SharedTokenAttention", "TokenFFN", "AdaptiveAvgPoolLike", "ResizeBilinearLike"):
            self.assertIn(("tstdepth", op), ops)
        names = {o for _, o in ops}
        self.assertFalse(names & {"Shape", "Gather", "Reshape", "Resize", "Identity", "Clip"}, names)
        counts = {}
        for n in self.dnn.graph.node:
            counts[n.op_type] = counts.get(n.op_type, 0) + 1
        self.assertEqual(counts["SharedTokenAttention"], 3)
        self.assertEqual(counts["TokenFFN"], 3)
        self.assertEqual(counts["ResizeBilinearLike"], 6)   # 2 connection, 3 decoder, 1 final
        self.assertEqual(counts["AdaptiveAvgPoolLike"], 2)  # F1, F2 (F3 is G's size)
        self.assertIn(("tstdepth", 1), [(o.domain, o.version) for o in self.dnn.opset_import])

    def test_fused_dnn_form_ops(self):
        from tstdepth.export import export_model
        m = export_model(self.model, os.path.join(self.tmp, "fused.onnx"), "dnn", size=(240, 320), fused=True)
        counts = {}
        for n in m.graph.node:
            counts[(n.domain, n.op_type)] = counts.get((n.domain, n.op_type), 0) + 1
        self.assertEqual(counts[("tstdepth", "InvertedResidual")], 10)
        self.assertEqual(counts[("tstdepth", "SelectiveFeatureFusion")], 3)
        self.assertEqual(counts[("tstdepth", "DepthHead")], 1)
        self.assertEqual(counts[("tstdepth", "Conv")], 5)      # stem, bot_conv, skip_conv1-3
        self.assertFalse({op for d, op in counts if d == ""} & {"Conv", "BatchNormalization", "Relu"}, counts)
        # F_n + up(t_n) is one node for F1, F2; F3 has the token's size (no resize): a plain Add
        residual = [n for n in m.graph.node if n.op_type == "ResizeBilinearLike"
                    and any(a.name == "residual" and a.i == 1 for a in n.attribute)]
        self.assertEqual((len(residual), counts[("", "Add")]), (2, 1))
        stem = next(n for n in m.graph.node if n.op_type == "Conv")
        attrs = {a.name: a for a in stem.attribute}
        self.assertEqual((attrs["stride"].i, attrs["activation"].s), (2, b"relu"))
        self.assertEqual(len(stem.input), 6)                  # x, W, gamma, beta, mean, var

    def test_attention_node_contract(self):
        inits = {i.name: i for i in self.dnn.graph.initializer}
        node = [n for n in self.dnn.graph.node if n.op_type == "SharedTokenAttention"][0]
        self.assertEqual(len(node.input), 22)
        self.assertNotIn(node.input[0], inits)
        self.assertNotIn(node.input[1], inits)
        self.assertTrue(all(i in inits for i in node.input[2:]))
        shapes = [tuple(inits[i].dims) for i in node.input[2:]]
        self.assertEqual(shapes[0], (32, 48, 1, 1))     # Wq: 2 heads x 16, C_1 = 48
        self.assertEqual(shapes[5], (32, 128, 1, 1))    # Wk: C_g = 128
        self.assertEqual(shapes[10], (64, 128, 1, 1))   # Wv: 2 heads x 32
        self.assertEqual(shapes[15], (48, 64, 1, 1))    # Wp
        self.assertTrue(node.input[2 + 4].endswith("to_q.bn.running_var"))
        attrs = {a.name: self.onnx.helper.get_attribute_value(a) for a in node.attribute}
        self.assertEqual((attrs["num_heads"], attrs["key_dim"], attrs["value_dim"]), (2, 16, 32))
        self.assertAlmostEqual(attrs["scale"], 1.0)
        ffn = [n for n in self.dnn.graph.node if n.op_type == "TokenFFN"][0]
        self.assertEqual(len(ffn.input), 13)

    def test_bn_unfolded(self):
        inits = {i.name for i in self.dnn.graph.initializer}
        bns = [n for n in self.dnn.graph.node if n.op_type == "BatchNormalization"]
        self.assertGreater(len(bns), 30)
        for n in bns:
            self.assertEqual(len(n.input), 5)
            self.assertTrue(all(i in inits for i in n.input[1:]))

    def test_metadata_and_io(self):
        for m, form in ((self.dnn, "dnn"), (self.std, "standard")):
            meta = {p.key: p.value for p in m.metadata_props}
            self.assertEqual(meta["tstdepth.variant"], "TST-S")
            self.assertEqual(meta["tstdepth.form"], form)
            self.assertEqual(meta["tstdepth.attention"], "cross")
            self.assertEqual(meta["tstdepth.mean"], "0.485,0.456,0.406")
            self.assertEqual(meta["tstdepth.std"], "0.229,0.224,0.225")
            self.assertEqual(meta["tstdepth.input_size"], "480x640")
            self.assertEqual(meta["tstdepth.input_order"], "RGB")
            self.assertEqual(float(meta["tstdepth.max_depth"]), 10.0)
            # NYU's Kinect: fx 518.8579 at 640 wide, fy 519.4696 at 480 high
            self.assertAlmostEqual(float(meta["tstdepth.focal_x_per_width"]), 518.8579 / 640, places=7)
            self.assertAlmostEqual(float(meta["tstdepth.focal_y_per_height"]), 519.4696 / 480, places=7)
            self.assertEqual([i.name for i in m.graph.input], ["image"])
            self.assertEqual([o.name for o in m.graph.output], ["depth"])
        dims = [d.dim_param or d.dim_value for d in self.dnn.graph.input[0].type.tensor_type.shape.dim]
        self.assertEqual(dims, ["N", 3, "H", "W"])
        dims = [d.dim_value for d in self.std.graph.input[0].type.tensor_type.shape.dim]
        self.assertEqual(dims, [1, 3, 192, 640])

    def test_cli_default_size_is_recorded(self):
        # export_onnx.py --default-size: the estimator's default input size (the training one)
        sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(HERE)), "tools"))
        import export_onnx
        path = os.path.join(self.tmp, "cli.onnx")
        with contextlib.redirect_stdout(io.StringIO()):
            self.assertEqual(export_onnx.main(["--variant", "TST-S", "--output", path, "--default-size", "240x320"]), 0)
        meta = {p.key: p.value for p in self.onnx.load(path).metadata_props}
        self.assertEqual(meta["tstdepth.input_size"], "240x320")
        self.assertEqual(meta["tstdepth.fused_ops"], "1")
        # --camera-focal: another training camera (a KITTI-like one: 721.5 px at 1242 x 375)
        with contextlib.redirect_stdout(io.StringIO()):
            self.assertEqual(export_onnx.main(["--variant", "TST-S", "--output", path, "--camera-focal", "0.581,1.924"]), 0)
        meta = {p.key: p.value for p in self.onnx.load(path).metadata_props}
        self.assertEqual((meta["tstdepth.focal_x_per_width"], meta["tstdepth.focal_y_per_height"]), ("0.58100000", "1.92400000"))
        with self.assertRaises(SystemExit), contextlib.redirect_stderr(io.StringIO()):
            export_onnx.main(["--variant", "TST-S", "--output", path, "--camera-focal", "0.5"])

    def test_standard_form_ops(self):
        self.assertTrue(all(n.domain in ("", "ai.onnx") for n in self.std.graph.node))
        ops = {n.op_type for n in self.std.graph.node}
        self.assertTrue({"MatMul", "Softmax", "Resize"} <= ops)
        self.assertFalse(ops & {"Clip", "Identity", "Shape"})

    def test_cv2_dnn_form(self):
        try:
            import cv2  # noqa: F401
            from tstdepth.cv2_python_layers import run_cv2
        except ImportError:
            self.skipTest("python3-opencv not installed")
        from tstdepth.random_init import image_like
        x = image_like((1, 3, 240, 320), 9)
        m64 = copy.deepcopy(self.model).double()
        with torch.no_grad():
            y64 = m64(torch.from_numpy(x).double()).numpy()
        y = run_cv2(os.path.join(self.tmp, "dnn.onnx"), x)
        self.assertEqual(y.shape, (1, 1, 240, 320))
        self.assertLess(float(np.abs(y - y64).max()), 1e-3)
        self.assertLess(float(np.abs(y - y64).mean()), 2e-5)


if __name__ == "__main__":
    unittest.main()
