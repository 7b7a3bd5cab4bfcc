#!/usr/bin/python3
# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
"""The static QDQ form of the standard export (tools/tstdepth/onnx_qdq.py, tools/quantize_onnx.py),
ONNX Runtime's calibrated int8 peer of PRECISION_INT8: BatchNorm folding and the quantisation
parameters against hand values, which tensors get Q/DQ pairs, the calibration against numpy, and
the quantised model in ONNX Runtime against a float64 simulation of its integer arithmetic (where
node and onnxruntime-node are)."""
import os
import subprocess
import sys
import tempfile
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TOOLS = os.path.join(ROOT, "tools")
sys.path.insert(0, TOOLS)

import numpy as np  # noqa: E402
import onnx  # noqa: E402
from onnx import helper, numpy_helper  # noqa: E402

import quantize_onnx  # noqa: E402
from tstdepth.onnx_int8 import quantize_weights_s8  # noqa: E402
from tstdepth.onnx_qdq import (activation_params, calibrate, fold_batchnorms, quantize_static,  # noqa: E402
                               tensors_to_quantise)
from tstdepth.ort_runner import INSTALL_HINT, ORT_DIR, onnx_runtime_available, run_in_onnx_runtime  # noqa: E402

F = onnx.TensorProto.FLOAT


def graph_model(nodes, inits, cin, cout, hw=8):
    g = helper.make_graph(nodes, "g", [helper.make_tensor_value_info("x", F, [1, cin, hw, hw])],
                          [helper.make_tensor_value_info("y", F, [1, cout, hw, hw])],
                          [numpy_helper.from_array(np.asarray(v, np.float32), k) for k, v in inits.items()])
    return helper.make_model(g, opset_imports=[helper.make_opsetid("", 11)])


def conv_relu_model(cin=32, cout=8, seed=0):
    """x -> Conv 1x1 (bias) -> Relu -> y, weights uniform in [-1, 1] / sqrt(cin)."""
    rng = np.random.default_rng(seed)
    w = rng.uniform(-1, 1, (cout, cin, 1, 1)) / np.sqrt(cin)
    b = rng.uniform(-0.5, 0.5, cout)
    nodes = [helper.make_node("Conv", ["x", "w", "b"], ["c"], kernel_shape=[1, 1], name="conv"),
             helper.make_node("Relu", ["c"], ["y"], name="relu")]
    return graph_model(nodes, {"w": w, "b": b}, cin, cout), w.astype(np.float32), b.astype(np.float32)


def conv1x1(x, w, b):
    return np.einsum("oc,nchw->nohw", w.reshape(w.shape[0], -1).astype(np.float64), x) + b.reshape(1, -1, 1, 1)


def fake_quant(v, lo, hi):
    s, z = activation_params(lo, hi)
    return (np.clip(np.rint(v / s) + z, 0, 255) - z) * s, s


def run_ort(model, x, tmp, name):
    """`model` saved as tmp/NAME.onnx and run in ONNX Runtime on x."""
    path = os.path.join(tmp, name + ".onnx")
    onnx.save(model, path)
    return run_in_onnx_runtime(path, [x])[0].astype(np.float64)


class TestQdqParameters(unittest.TestCase):
    def test_batchnorm_folds_into_the_conv_as_by_hand(self):
        # k = gamma / sqrt(var + eps) = [1 / 2, 2 / 1]; W' = W k; b' = (b - mean) k + beta
        nodes = [helper.make_node("Conv", ["x", "w", "b"], ["c"], kernel_shape=[1, 1]),
                 helper.make_node("BatchNormalization", ["c", "g", "be", "m", "v"], ["y"], epsilon=1.0)]
        model = graph_model(nodes, {"w": [[[[2.0]]], [[[3.0]]]], "b": [1.0, -1.0], "g": [1.0, 2.0],
                                    "be": [0.5, 0.0], "m": [1.0, 0.0], "v": [3.0, 0.0]}, 1, 2)
        f = fold_batchnorms(model)
        self.assertEqual([n.op_type for n in f.graph.node], ["Conv"])
        self.assertEqual(f.graph.node[0].output[0], "y")
        inits = {i.name: numpy_helper.to_array(i) for i in f.graph.initializer}
        np.testing.assert_allclose(inits[f.graph.node[0].input[1]].ravel(), [1.0, 6.0])
        np.testing.assert_allclose(inits[f.graph.node[0].input[2]], [0.5, -2.0])

    def test_batchnorm_after_a_shared_conv_output_stays(self):
        nodes = [helper.make_node("Conv", ["x", "w"], ["c"], kernel_shape=[1, 1]),
                 helper.make_node("BatchNormalization", ["c", "g", "be", "m", "v"], ["n"]),
                 helper.make_node("Add", ["c", "n"], ["y"])]
        one = [1.0]
        model = graph_model(nodes, {"w": [[[[2.0]]]], "g": one, "be": [0.0], "m": [0.0], "v": one}, 1, 1)
        self.assertEqual([n.op_type for n in fold_batchnorms(model).graph.node],
                         ["Conv", "BatchNormalization", "Add"])

    def test_activation_params_by_hand(self):
        s, z = activation_params(-1.0, 3.0)       # 4 / 255 per step, 0 at 255 / 4 = 63.75 -> 64
        self.assertAlmostEqual(s, 4 / 255)
        self.assertEqual(z, 64)
        self.assertEqual(activation_params(0.5, 2.0), (2 / 255, 0))   # widened to contain 0
        self.assertEqual(activation_params(-2.0, -1.0), (2 / 255, 255))
        self.assertEqual(activation_params(0.0, 0.0), (1.0, 0))

    def test_weights_are_symmetric_int8_per_output_channel(self):
        q, s = quantize_weights_s8(np.array([[[[1.0, -0.5]]], [[[0.0, 0.0]]]], np.float32))
        np.testing.assert_allclose(s, [1 / 127, 1.0], rtol=1e-6)
        self.assertEqual(q.dtype, np.int8)
        np.testing.assert_array_equal(q.reshape(2, 2), [[127, -64], [0, 0]])   # -63.5 -> -64 (ties to even)

    def test_quantised_tensors_are_the_convs_inputs_and_activated_outputs(self):
        # x -> Conv 32->32 -> Relu (r) -> depthwise Conv (d) -> Conv 32->16 (y): the depthwise one stays float
        rng = np.random.default_rng(1)
        nodes = [helper.make_node("Conv", ["x", "w1"], ["c"], kernel_shape=[1, 1]),
                 helper.make_node("Relu", ["c"], ["r"]),
                 helper.make_node("Conv", ["r", "wd"], ["d"], kernel_shape=[3, 3], pads=[1] * 4, group=32),
                 helper.make_node("Conv", ["d", "w2"], ["y"], kernel_shape=[1, 1])]
        model = graph_model(nodes, {"w1": rng.normal(size=(32, 32, 1, 1)), "wd": rng.normal(size=(32, 1, 3, 3)),
                                    "w2": rng.normal(size=(16, 32, 1, 1))}, 32, 16)
        self.assertEqual(tensors_to_quantise(model), ["x", "r", "d", "y"])
        ranges = {t: (-1.0, 1.0) for t in ("x", "r", "d", "y")}
        q, n = quantize_static(model, ranges)
        self.assertEqual(n, 2)
        ops = [x.op_type for x in q.graph.node]
        self.assertEqual(ops.count("QuantizeLinear"), 4)
        self.assertEqual(ops.count("DequantizeLinear"), 4 + 2)   # the activations and the two weights
        self.assertEqual(q.graph.output[0].name, "y")             # the graph still ends in y

    def test_softmax_that_opset_13_computes_differently_is_refused(self):
        # opset 11 Softmax over axis 1 of a 4-D tensor normalises over C x H x W, opset 13 over C
        nodes = [helper.make_node("Conv", ["x", "w"], ["c"], kernel_shape=[1, 1]),
                 helper.make_node("Softmax", ["c"], ["y"], axis=1)]
        model = graph_model(nodes, {"w": np.ones((8, 32, 1, 1))}, 32, 8)
        with self.assertRaisesRegex(ValueError, "opset 13 computes differently"):
            quantize_static(model, {"x": (-1.0, 1.0), "c": (-1.0, 1.0)})
        nodes[1] = helper.make_node("Softmax", ["c"], ["y"], axis=3)   # the last axis: the same in both
        self.assertEqual(quantize_static(graph_model(nodes, {"w": np.ones((8, 32, 1, 1))}, 32, 8),
                                         {"x": (-1.0, 1.0), "c": (-1.0, 1.0)})[1], 1)

    def test_errors_name_what_is_missing(self):
        model = conv_relu_model()[0]
        with self.assertRaisesRegex(ValueError, "no calibrated range for 1 tensors"):
            quantize_static(model, {"x": (0.0, 1.0)})
        with self.assertRaisesRegex(ValueError, "at least one input frame"):
            calibrate(model, ["x"], [])


@unittest.skipUnless(onnx_runtime_available(), "node / onnxruntime-node missing (%s)" % INSTALL_HINT)
class TestQdqInOnnxRuntime(unittest.TestCase):
    def test_calibration_is_each_tensors_min_and_max_over_all_frames(self):
        model, w, b = conv_relu_model()
        rng = np.random.default_rng(3)
        xs = [rng.uniform(-2, 2, (1, 32, 8, 8)), rng.uniform(-1, 3, (1, 32, 8, 8))]
        ranges = calibrate(model, ["x", "c", "y"], [x.astype(np.float32) for x in xs])
        c = [conv1x1(x.astype(np.float32), w, b) for x in xs]
        expect = {"x": (min(x.min() for x in xs), max(x.max() for x in xs)),
                  "c": (min(v.min() for v in c), max(v.max() for v in c)),
                  "y": (0.0, max(v.max() for v in c))}
        for t, (lo, hi) in expect.items():
            self.assertAlmostEqual(ranges[t][0], lo, places=4, msg=t)
            self.assertAlmostEqual(ranges[t][1], hi, places=4, msg=t)

    def test_calibration_refuses_a_range_that_is_not_finite(self):
        model = conv_relu_model()[0]
        x = np.zeros((1, 32, 8, 8), np.float32)
        x[0, 0, 0, 0] = np.inf
        with self.assertRaisesRegex(ValueError, "not finite"):
            calibrate(model, ["x", "y"], [x])

    def test_onnx_runtime_computes_the_quantised_arithmetic_as_qlinearconv(self):
        model, w, b = conv_relu_model(seed=5)
        x = np.random.default_rng(6).uniform(-1, 2, (1, 32, 8, 8))
        ranges = {"x": (-1.0, 2.0), "y": (0.0, 1.5)}
        q, n = quantize_static(model, ranges)
        self.assertEqual(n, 1)
        # float64 reference of what the QDQ graph means: quantised x, int8 weights, int32 bias at
        # x_scale x w_scale, Relu, quantised y
        xq, sx = fake_quant(x, *ranges["x"])
        wq, ws = quantize_weights_s8(w)
        bs = sx * ws.astype(np.float64)
        bq = np.rint(b / bs)
        ref, sy = fake_quant(np.maximum(conv1x1(xq, wq * ws.reshape(-1, 1, 1, 1).astype(np.float64), bq * bs), 0),
                             *ranges["y"])
        with tempfile.TemporaryDirectory() as tmp:
            got = run_ort(q, x, tmp, "qdq")
            fp32 = run_ort(model, x, tmp, "fp32")
            opt = os.path.join(tmp, "optimised.onnx")
            script = ("const ort = require(process.argv[1]); ort.InferenceSession.create(process.argv[2], "
                      "{graphOptimizationLevel: 'all', optimizedModelFilePath: process.argv[3]});")
            r = subprocess.run(["node", "-e", script, os.path.join(ORT_DIR, "node_modules", "onnxruntime-node"),
                                os.path.join(tmp, "qdq.onnx"), opt], capture_output=True, text=True)
            self.assertEqual(r.returncode, 0, r.stderr)
            ops = [nd.op_type for nd in onnx.load(opt).graph.node]
        # ONNX Runtime requantises the int32 sums in one rounding: at most one output step apart
        self.assertLessEqual(np.abs(got - ref).max(), sy * 1.001)
        self.assertLess(np.abs(got - ref).mean(), 0.05 * sy)
        self.assertGreater(np.abs(got - fp32).max(), 0.1 * sy)   # quantised, not float32 in disguise
        self.assertIn("QLinearConv", ops)   # the fast int8 kernel, not DQ -> float Conv
        self.assertNotIn("Conv", ops)


class TestQuantizeOnnxCli(unittest.TestCase):
    def exit_code(self, *args):
        with self.assertRaises(SystemExit) as e:
            quantize_onnx.main(list(args))
        return e.exception.code

    def test_bad_inputs_exit_2(self):
        with tempfile.TemporaryDirectory() as tmp:
            out = os.path.join(tmp, "q.onnx")
            bad = os.path.join(tmp, "bad.onnx")
            with open(bad, "wb") as f:
                f.write(b"not a protobuf \xff\xfe")
            std = os.path.join(tmp, "std.onnx")
            onnx.save(conv_relu_model()[0], std)   # fixed input, but no tstdepth metadata
            cases = [("--model", os.path.join(tmp, "missing.onnx"), "--output", out),
                     ("--model", bad, "--output", out),
                     ("--model", os.path.join(ROOT, "models", "tst-s.onnx"), "--calibration", tmp, "--output", out),
                     ("--model", std, "--calibration", tmp, "--output", out)]
            for args in cases:
                self.assertEqual(self.exit_code(*args), 2, args)
            self.assertFalse(os.path.exists(out))


if __name__ == "__main__":
    unittest.main()
