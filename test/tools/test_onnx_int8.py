#!/usr/bin/python3
# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
"""The int8 form of the standard export (tools/tstdepth/onnx_int8.py), ONNX Runtime's peer of
PRECISION_INT8: the weight quantisation against hand values, which Conv nodes it rewrites, and the
rewritten model in ONNX Runtime against the float32 one (where node and onnxruntime-node are)."""
import os
import sys
import tempfile
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TOOLS = os.path.join(ROOT, "tools")
sys.path.insert(0, TOOLS)

import numpy as np  # noqa: E402
import onnx  # noqa: E402
from onnx import helper, numpy_helper  # noqa: E402

from tstdepth.onnx_int8 import quantize_convs, quantize_weights  # noqa: E402
from tstdepth.ort_runner import INSTALL_HINT, onnx_runtime_available, run_in_onnx_runtime  # noqa: E402


def conv_model(cin, cout, k, group=1, seed=0):
    """x (1 x cin x 8 x 8) -> Conv(k x k, pad k // 2, bias) -> y."""
    rng = np.random.default_rng(seed)
    w = rng.uniform(-1, 1, (cout, cin // group, k, k)).astype(np.float32)
    b = rng.uniform(-1, 1, cout).astype(np.float32)
    node = helper.make_node("Conv", ["x", "w", "b"], ["y"], kernel_shape=[k, k], pads=[k // 2] * 4, group=group,
                            name="conv")
    g = helper.make_graph([node], "g", [helper.make_tensor_value_info("x", onnx.TensorProto.FLOAT, [1, cin, 8, 8])],
                          [helper.make_tensor_value_info("y", onnx.TensorProto.FLOAT, [1, cout, 8, 8])],
                          [numpy_helper.from_array(w, "w"), numpy_helper.from_array(b, "b")])
    return helper.make_model(g, opset_imports=[helper.make_opsetid("", 11)])


class TestOnnxInt8(unittest.TestCase):
    def test_weights_per_output_channel_match_hand_values(self):
        w = np.array([[[[1.0, -0.5]]], [[[0.0, 0.0]]], [[[0.2, 0.05]]]], np.float32)   # 3 x 1 x 1 x 2
        q, scale = quantize_weights(w)
        np.testing.assert_allclose(scale, [1 / 127, 1.0, 0.2 / 127], rtol=1e-6)
        # q + 128 in uint8: 127 -> 255, -63.5 -> -64 (ties to even) -> 64; zeros -> 128; 0.05 / (0.2/127) = 31.75 -> 32
        np.testing.assert_array_equal(q.reshape(3, 2), [[255, 64], [128, 128], [255, 160]])

    def test_rewrites_the_convs_with_enough_inner_terms(self):
        # 1x1s from 16 input channels, kxk from 32 inner terms (4 x 3 x 3 = 36); not the stem's
        # 3 x 3 x 3, a narrower 1x1 or a depthwise conv
        for cin, k, group, expect in ((4, 3, 1, 1), (32, 1, 1, 1), (16, 1, 1, 1), (3, 3, 1, 0), (8, 1, 1, 0),
                                      (16, 3, 16, 0)):
            q, n = quantize_convs(conv_model(cin, 16 if group == 1 else cin, k, group))
            self.assertEqual(n, expect, (cin, k, group))
            ops = [x.op_type for x in q.graph.node]
            self.assertEqual(ops.count("ConvInteger"), expect)
            self.assertEqual(ops.count("Conv"), 1 - expect)
            if expect:
                self.assertNotIn("w", {i.name for i in q.graph.initializer})   # the float weights are gone

    @unittest.skipUnless(onnx_runtime_available(), "node / onnxruntime-node missing (%s)" % INSTALL_HINT)
    def test_onnx_runtime_runs_the_int8_form_near_float32(self):
        model = conv_model(48, 24, 3, seed=2)
        q, n = quantize_convs(model)
        self.assertEqual(n, 1)
        x = np.random.default_rng(4).uniform(-2, 2, (1, 48, 8, 8)).astype(np.float32)
        with tempfile.TemporaryDirectory() as tmp:
            out = {}
            for name, m in (("fp32", model), ("int8", q)):
                onnx.save(m, os.path.join(tmp, name + ".onnx"))
                out[name] = run_in_onnx_runtime(os.path.join(tmp, name + ".onnx"), [x])[0]
        err = np.abs(out["int8"] - out["fp32"]).max() / np.abs(out["fp32"]).max()
        self.assertLess(err, 0.02)       # the quantisation step of 8-bit operands
        self.assertGreater(err, 1e-5)    # and not float32 in disguise


if __name__ == "__main__":
    unittest.main()
