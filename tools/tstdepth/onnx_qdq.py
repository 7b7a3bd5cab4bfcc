# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
"""The statically quantised (QDQ) form of a standard-op export, ONNX Runtime's fastest int8 path:
activation ranges calibrated once on sample frames and frozen into QuantizeLinear /
DequantizeLinear pairs, which ONNX Runtime's graph optimiser turns into QLinearConv.

For every Conv that cv::tstdepth's PRECISION_INT8 quantises (`onnx_int8.int8_applies`; depthwise
and the stem stay float32 in both):

    DQ(Q(x)) -> Conv(DQ(W int8, per output channel), DQ(bias int32)) -> [Relu] -> Q -> DQ -> ...

Before that, each BatchNormalization that only reads a Conv's output is folded into the Conv
(exact; ONNX Runtime folds them itself in the float model, but cannot once the weights come out
of a DequantizeLinear). Activations: asymmetric uint8 over the calibrated [min, max] (widened to
contain 0), the range min/max over all calibration frames; weights: symmetric int8, |q| <= 127;
bias: int32 at scale x_scale x w_scale[c], as ONNX Runtime's QLinearConv fusion requires.

Calibration (`calibration_probe`, then `calibrate` through tools/ort/run_ort.js) runs the
float model in ONNX Runtime with one extra output holding [min, max] of every tensor to quantise.
"""
import os
import tempfile

import numpy as np
import onnx
from onnx import helper, numpy_helper

from .onnx_int8 import (drop_unused_initializers, initializers, node_attributes, quantisable_convs,
                        quantize_weights_s8)
from .ort_runner import run_in_onnx_runtime

PROBE_OUTPUT = "calibration_ranges"


def _consumers(graph):
    """{tensor: indices of the nodes reading it} (indices: protobuf hands out a new wrapper object
    per access, so id() of a node is no identity)."""
    c = {}
    for k, n in enumerate(graph.node):
        for i in n.input:
            c.setdefault(i, []).append(k)
    return c


def _graph_outputs(graph):
    return {o.name for o in graph.output}


def fold_batchnorms(model):
    """A copy of `model` where every Conv -> BatchNormalization pair (the BN the Conv's only
    consumer, all parameters initializers) is one Conv writing the BN's output tensor."""
    m = onnx.ModelProto()
    m.CopyFrom(model)
    g = m.graph
    inits = initializers(g)
    cons = _consumers(g)
    outs = _graph_outputs(g)
    drop = set()
    for n in g.node:
        if n.op_type != "Conv" or n.input[1] not in inits:
            continue
        users = cons.get(n.output[0], [])
        if len(users) != 1 or g.node[users[0]].op_type != "BatchNormalization" or n.output[0] in outs:
            continue
        bn = g.node[users[0]]
        if not all(i in inits for i in bn.input[1:5]):
            continue
        gamma, beta, mean, var = (numpy_helper.to_array(inits[i]).astype(np.float64) for i in bn.input[1:5])
        eps = node_attributes(bn).get("epsilon", 1e-5)
        k = gamma / np.sqrt(var + eps)
        w = numpy_helper.to_array(inits[n.input[1]]).astype(np.float64)
        b = numpy_helper.to_array(inits[n.input[2]]).astype(np.float64) if len(n.input) > 2 else np.zeros(w.shape[0])
        p = n.output[0].replace("/", "_")
        g.initializer.extend([numpy_helper.from_array((w * k.reshape(-1, 1, 1, 1)).astype(np.float32), p + "_wf"),
                              numpy_helper.from_array(((b - mean) * k + beta).astype(np.float32), p + "_bf")])
        del n.input[1:]
        n.input.extend([p + "_wf", p + "_bf"])
        n.output[0] = bn.output[0]
        drop.add(users[0])
    nodes = [n for k, n in enumerate(g.node) if k not in drop]
    del g.node[:]
    g.node.extend(nodes)
    drop_unused_initializers(g)
    return m


def tensors_to_quantise(model):
    """Names of the tensors that get a Q/DQ pair, in graph order: each quantised Conv's input, and
    its output after the Relu that is its only consumer (ONNX Runtime drops a Relu before a
    zero-point-0 QuantizeLinear) or the output itself."""
    g = model.graph
    cons = _consumers(g)
    names = []
    for k in quantisable_convs(model):
        n = g.node[k]
        users = [g.node[u] for u in cons.get(n.output[0], [])]
        y = users[0].output[0] if len(users) == 1 and users[0].op_type == "Relu" else n.output[0]
        for t in (n.input[0], y):
            if t not in names:
                names.append(t)
    return names


def calibration_probe(model, tensors):
    """A copy of `model` whose only output is PROBE_OUTPUT = [min(t0), max(t0), min(t1), ...]."""
    m = onnx.ModelProto()
    m.CopyFrom(model)
    g = m.graph
    g.initializer.append(numpy_helper.from_array(np.array([1], np.int64), PROBE_OUTPUT + "_shape"))
    parts = []
    for i, t in enumerate(tensors):
        for op in ("ReduceMin", "ReduceMax"):
            r = "%s_%d_%s" % (PROBE_OUTPUT, i, op)
            g.node.extend([helper.make_node(op, [t], [r], keepdims=1),
                           helper.make_node("Reshape", [r, PROBE_OUTPUT + "_shape"], [r + "_1"])])
            parts.append(r + "_1")
    g.node.append(helper.make_node("Concat", parts, [PROBE_OUTPUT], axis=0))
    del g.output[:]
    g.output.append(helper.make_tensor_value_info(PROBE_OUTPUT, onnx.TensorProto.FLOAT, [2 * len(tensors)]))
    return m


def calibrate(model, tensors, inputs):
    """{tensor: (min, max)} over `inputs` (float32 arrays for the model's one input), the float
    model run in ONNX Runtime (ort_runner)."""
    if not inputs:
        raise ValueError("calibration needs at least one input frame")
    lo = np.full(len(tensors), np.inf)
    hi = np.full(len(tensors), -np.inf)
    with tempfile.TemporaryDirectory() as tmp:
        probe = os.path.join(tmp, "probe.onnx")
        onnx.save(calibration_probe(model, tensors), probe)
        for y in run_in_onnx_runtime(probe, inputs):
            y = y.reshape(-1, 2)
            lo, hi = np.minimum(lo, y[:, 0]), np.maximum(hi, y[:, 1])
    bad = [t for t, a, b in zip(tensors, lo, hi) if not (np.isfinite(a) and np.isfinite(b))]
    if bad:
        raise ValueError("the calibration frames give %s a range that is not finite (NaN or Inf in "
                         "the float model's tensors)" % bad[0])
    return {t: (float(a), float(b)) for t, a, b in zip(tensors, lo, hi)}


def activation_params(lo, hi):
    """(scale, zero point) of asymmetric uint8 over [lo, hi] widened to contain 0."""
    lo, hi = min(lo, 0.0), max(hi, 0.0)
    if hi - lo <= 0:
        return 1.0, 0
    scale = (hi - lo) / 255.0
    return scale, int(np.clip(np.rint(-lo / scale), 0, 255))


def quantize_static(folded, ranges):
    """The QDQ form of a BN-folded model (`fold_batchnorms`) with `ranges` from `calibrate`.
    Returns (ModelProto, number of Conv nodes quantised)."""
    m = onnx.ModelProto()
    m.CopyFrom(folded)
    g = m.graph
    inits = initializers(g)
    convs = set(quantisable_convs(m))
    tensors = tensors_to_quantise(m)
    missing = [t for t in tensors if t not in ranges]
    if missing:
        raise ValueError("no calibrated range for %d tensors (first: %s)" % (len(missing), missing[0]))
    params = {t: activation_params(*ranges[t]) for t in tensors}
    producers = {o: k for k, n in enumerate(g.node) for o in n.output}
    graph_inputs = {i.name for i in g.input}

    def add_init(array, name):
        g.initializer.append(numpy_helper.from_array(array, name))
        return name

    qdq = {}      # tensor -> nodes to insert after its producer (or first, for a graph input)
    renamed = {}  # graph inputs: the consumers read the DQ output instead
    for t in tensors:
        s, z = params[t]
        p = t.replace("/", "_")
        add_init(np.array(s, np.float32), p + "_s")
        add_init(np.array(z, np.uint8), p + "_z")
        src = t
        if t in graph_inputs:
            renamed[t] = p + "_dq"
            dst = p + "_dq"
        else:
            producer = g.node[producers[t]]
            producer.output[list(producer.output).index(t)] = p + "_f"
            src, dst = p + "_f", t
        qdq[t] = [helper.make_node("QuantizeLinear", [src, p + "_s", p + "_z"], [p + "_q"], name=p + "_Q"),
                  helper.make_node("DequantizeLinear", [p + "_q", p + "_s", p + "_z"], [dst], name=p + "_DQ")]

    nodes = [x for t in tensors if t in graph_inputs for x in qdq[t]]
    after = {}
    for t in tensors:
        if t not in graph_inputs:
            after.setdefault(producers[t], []).extend(qdq[t])
    for k, n in enumerate(g.node):
        s_x = params[n.input[0]][0] if k in convs else None
        for j, i in enumerate(n.input):
            if i in renamed:
                n.input[j] = renamed[i]
        if k in convs:
            p = (n.name or n.output[0]).replace("/", "_") + "_qdq"
            wq, ws = quantize_weights_s8(numpy_helper.to_array(inits[n.input[1]]))
            cout = wq.shape[0]
            add_init(wq, p + "_w")
            add_init(ws, p + "_ws")
            add_init(np.zeros(cout, np.int8), p + "_wz")
            w_node = helper.make_node("DequantizeLinear", [p + "_w", p + "_ws", p + "_wz"], [p + "_wdq"], axis=0,
                                      name=p + "_W_DQ")
            new_inputs = [n.input[0], p + "_wdq"]
            extra = [w_node]
            if len(n.input) > 2:
                b = numpy_helper.to_array(inits[n.input[2]]).astype(np.float64)
                bs = (s_x * ws.astype(np.float64)).astype(np.float32)
                bq = np.clip(np.rint(b / bs), -2**31, 2**31 - 1).astype(np.int32)
                add_init(bq, p + "_b")
                add_init(bs, p + "_bs")
                add_init(np.zeros(cout, np.int32), p + "_bz")
                extra.append(helper.make_node("DequantizeLinear", [p + "_b", p + "_bs", p + "_bz"], [p + "_bdq"],
                                              axis=0, name=p + "_B_DQ"))
                new_inputs.append(p + "_bdq")
            del n.input[:]
            n.input.extend(new_inputs)
            nodes.extend(extra)
        nodes.append(n)
        nodes.extend(after.get(k, []))
    del g.node[:]
    g.node.extend(nodes)
    drop_unused_initializers(g)
    for o in m.opset_import:
        if o.domain in ("", "ai.onnx") and o.version < 13:
            _check_same_meaning_at_opset13(folded)
            o.version = 13   # per-axis DequantizeLinear is opset 13
    onnx.checker.check_model(m)
    return m, len(convs)


def _check_same_meaning_at_opset13(model):
    """Raising a model's opset to 13 must not change what its nodes compute: Squeeze / Unsqueeze /
    Split / ReduceSum took their axes as inputs from 13 on, and Softmax-like ops stopped flattening
    to 2-D (the same only over the last axis)."""
    ranks = {}
    inferred = onnx.shape_inference.infer_shapes(model)
    for v in list(inferred.graph.value_info) + list(inferred.graph.input) + list(inferred.graph.output):
        if v.type.tensor_type.HasField("shape"):
            ranks[v.name] = len(v.type.tensor_type.shape.dim)
    for n in model.graph.node:
        attrs = node_attributes(n)
        if n.op_type in ("Squeeze", "Unsqueeze", "Split", "ReduceSum") and ("axes" in attrs or "split" in attrs):
            raise ValueError("%s %s takes its axes as an attribute (opset < 13); export the model at opset >= 13"
                             % (n.op_type, n.name))
        if n.op_type in ("Softmax", "LogSoftmax", "Hardmax"):
            axis, rank = attrs.get("axis", 1), ranks.get(n.input[0])
            if rank is None or axis not in (-1, rank - 1):
                raise ValueError("%s %s works over axis %d of a rank-%s input, which opset 13 computes "
                                 "differently; export the model at opset >= 13" % (n.op_type, n.name, axis, rank))
