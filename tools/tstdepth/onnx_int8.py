# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
"""The int8 form of a standard-op export for ONNX Runtime, the peer of cv::tstdepth's
PRECISION_INT8 (doc/custom_ops.md "Precision"): every Conv that PRECISION_INT8 runs in int8
(`int8_applies`: group 1, a 1x1 from 16 input channels on or a kxk from 32 inner terms on) becomes

    DynamicQuantizeLinear(x) -> ConvInteger(x_u8, W_u8, x_zero, 128) -> Cast(float)
        -> Mul(x_scale x W_scale[c]) -> Add(bias)

with the weights quantised symmetrically per output channel (|q| <= 127, stored as q + 128 in
uint8, the weight type ONNX Runtime's CPU ConvInteger takes) and the activations per tensor at
their own range (DynamicQuantizeLinear: asymmetric uint8 from min/max, computed at run time), so
no calibration is needed, as in cv::tstdepth. The depthwise convs are left in float32 as there.
"""
import numpy as np
import onnx
from onnx import helper, numpy_helper

MIN_INNER_1X1 = 16
MIN_INNER_KXK = 32


def int8_applies(weight_dims, group=1):
    """Whether PRECISION_INT8 runs a Conv with these weights (Cout x Cin/group x kh x kw) in int8
    (modules/tstdepth/src/layers/conv_bn.cpp): not depthwise / grouped, and enough inner terms per
    output (the stem's 3 x 3 x 3 stays float32)."""
    inner = int(np.prod(weight_dims[1:]))
    one_by_one = all(d == 1 for d in weight_dims[2:])
    return group == 1 and inner >= (MIN_INNER_1X1 if one_by_one else MIN_INNER_KXK)


def initializers(graph):
    return {i.name: i for i in graph.initializer}


def node_attributes(node):
    return {a.name: helper.get_attribute_value(a) for a in node.attribute}


def quantisable_convs(model):
    """Indices of the Conv nodes the int8 forms quantise: constant weights and `int8_applies`."""
    inits = initializers(model.graph)
    out = []
    for k, n in enumerate(model.graph.node):
        if n.op_type != "Conv" or len(n.input) < 2 or n.input[1] not in inits:
            continue
        if int8_applies(list(inits[n.input[1]].dims), node_attributes(n).get("group", 1)):
            out.append(k)
    return out


def drop_unused_initializers(graph):
    """Removes the initializers no node reads any more (the float weights of rewritten convs)."""
    used = {i for n in graph.node for i in n.input}
    keep = [i for i in graph.initializer if i.name in used]
    del graph.initializer[:]
    graph.initializer.extend(keep)


def quantize_weights_s8(w):
    """Per output channel: scale = max|w| / 127 (1 for a zero channel), q = round(w / scale) in int8."""
    flat = w.reshape(w.shape[0], -1).astype(np.float64)
    scale = np.abs(flat).max(axis=1) / 127.0
    scale[scale == 0] = 1.0
    q = np.clip(np.rint(flat / scale[:, None]), -127, 127).astype(np.int8)
    return q.reshape(w.shape), scale.astype(np.float32)


def quantize_weights(w):
    """The same codes offset by 128 in uint8 (zero point 128), the weight type of ONNX Runtime's
    CPU ConvInteger."""
    q, scale = quantize_weights_s8(w)
    return (q.astype(np.int16) + 128).astype(np.uint8), scale


def quantize_convs(model):
    """Returns (a new ModelProto, the number of Conv nodes rewritten)."""
    m = onnx.ModelProto()
    m.CopyFrom(model)
    g = m.graph
    inits = initializers(g)
    selected = set(quantisable_convs(m))
    nodes = []
    for k, n in enumerate(g.node):
        if k not in selected:
            nodes.append(n)
            continue
        attrs = node_attributes(n)
        w = inits[n.input[1]]
        p = (n.name or n.output[0]).replace("/", "_") + "_int8"
        wq, ws = quantize_weights(numpy_helper.to_array(w))
        cout = wq.shape[0]
        g.initializer.extend([numpy_helper.from_array(wq, p + "_w"),
                              numpy_helper.from_array(np.array(128, np.uint8), p + "_w_zero"),
                              numpy_helper.from_array(ws.reshape(1, cout, 1, 1), p + "_w_scale")])
        conv_attrs = {k: v for k, v in attrs.items() if k in ("dilations", "kernel_shape", "pads", "strides",
                                                             "group", "auto_pad")}
        nodes += [helper.make_node("DynamicQuantizeLinear", [n.input[0]], [p + "_x", p + "_xs", p + "_xz"],
                                   name=p + "_quantize"),
                  helper.make_node("ConvInteger", [p + "_x", p + "_w", p + "_xz", p + "_w_zero"], [p + "_acc"],
                                   name=p + "_conv", **conv_attrs),
                  helper.make_node("Cast", [p + "_acc"], [p + "_accf"], to=onnx.TensorProto.FLOAT, name=p + "_cast"),
                  helper.make_node("Mul", [p + "_w_scale", p + "_xs"], [p + "_scale"], name=p + "_scales"),
                  helper.make_node("Mul", [p + "_accf", p + "_scale"],
                                   [p + "_scaled" if len(n.input) > 2 else n.output[0]], name=p + "_rescale")]
        if len(n.input) > 2:
            b = numpy_helper.to_array(inits[n.input[2]]).reshape(1, cout, 1, 1)
            g.initializer.append(numpy_helper.from_array(b.astype(np.float32), p + "_bias"))
            nodes.append(helper.make_node("Add", [p + "_scaled", p + "_bias"], [n.output[0]], name=p + "_bias_add"))
    del g.node[:]
    g.node.extend(nodes)
    drop_unused_initializers(g)
    for o in m.opset_import:
        if o.domain in ("", "ai.onnx") and o.version < 11:
            o.version = 11   # DynamicQuantizeLinear is opset 11
    onnx.checker.check_model(m)
    return m, len(selected)
