# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
"""ONNX export of TST / TST-S in the "dnn" (custom-op, any input size) and "standard" forms."""

import io
import warnings

import numpy as np
import onnx
import torch
from onnx import helper, numpy_helper

from .model import IMAGENET_MEAN, IMAGENET_STD, TRAIN_SIZE, TST
from .onnx_ops import DOMAIN
from .train.checkpoint import load_weights

DEFAULT_OPSET = 11
# Op types that must not appear in the dnn form (it has to serve every input size).
DNN_FORBIDDEN = {"Shape", "Gather", "Reshape", "Resize", "Upsample", "ConstantOfShape", "Expand", "Range"}


def form_has_custom_ops(model):
    from .model import _FormMixin
    return any(isinstance(m, _FormMixin) and m.form == "dnn" for m in model.modules())


def _export_graph(model, x, opset, dynamic):
    buf = io.BytesIO()
    kwargs = {}
    if form_has_custom_ops(model):
        kwargs["custom_opsets"] = {DOMAIN: 1}
    if dynamic:
        kwargs["dynamic_axes"] = {"image": {0: "N", 2: "H", 3: "W"}, "depth": {0: "N", 2: "H", 3: "W"}}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")     # tracer warnings about python ints (intended: fixed sizes)
        torch.onnx.export(
            model, (x,), buf, input_names=["image"], output_names=["depth"], opset_version=opset,
            # PRESERVE (model already in eval mode) skips torch's eval-mode Conv+BN fusion pass;
            # no constant folding keeps the BN parameters as separate initializers.
            training=torch.onnx.TrainingMode.PRESERVE, do_constant_folding=False,
            keep_initializers_as_inputs=False, **kwargs)
    return onnx.load_from_string(buf.getvalue())


def replace_identity_initializers(m):
    """Remove Identity nodes whose input is an initializer (OpenCV 4.6 rejects them): the
    consumers read a copy of the initializer under the Identity's output name."""
    g = m.graph
    inits = {i.name: i for i in g.initializer}
    keep, new_inits = [], []
    for node in g.node:
        if node.op_type == "Identity" and node.input[0] in inits:
            t = onnx.TensorProto()
            t.CopyFrom(inits[node.input[0]])
            t.name = node.output[0]
            new_inits.append(t)
        else:
            keep.append(node)
    if new_inits:
        del g.node[:]
        g.node.extend(keep)
        g.initializer.extend(new_inits)
    # drop initializers nobody reads any more
    used = {i for n in g.node for i in n.input} | {o.name for o in g.output}
    live = [i for i in g.initializer if i.name in used]
    del g.initializer[:]
    g.initializer.extend(live)
    return len(new_inits)


def constants_to_initializers(m):
    """Turn Constant nodes into initializers (fewer node types for the importers)."""
    g = m.graph
    keep, moved = [], 0
    for node in g.node:
        if node.op_type == "Constant" and len(node.attribute) == 1 and node.attribute[0].name == "value":
            t = onnx.TensorProto()
            t.CopyFrom(node.attribute[0].t)
            t.name = node.output[0]
            g.initializer.append(t)
            moved += 1
        else:
            keep.append(node)
    del g.node[:]
    g.node.extend(keep)
    return moved


# The training camera's focal lengths relative to the image size (fx / width, fy / height): NYU
# Depth V2's Kinect (fx 518.8579, fy 519.4696 at 640x480), the camera of the synthetic indoor data.
# The C++ estimator reads them to map another camera's images to the model's field of view.
NYU_FOCAL_PER_SIZE = (518.8579 / 640.0, 519.4696 / 480.0)
# KITTI's left colour camera (P2 of the 2011-09-26 recordings: fx = fy = 721.5377 at 1242x375), the
# camera of the synthetic street data (tstdepth_synth --world=street).
KITTI_FOCAL_PER_SIZE = (721.5377 / 1242.0, 721.5377 / 375.0)


def set_metadata(m, model, form, input_size=TRAIN_SIZE, fused=False, focal_per_size=NYU_FOCAL_PER_SIZE):
    props = {
        "tstdepth.variant": model.variant,
        "tstdepth.attention": model.attention,
        "tstdepth.attn_scale": repr(model.attn_scale),
        "tstdepth.form": form,
        "tstdepth.fused_ops": "1" if form == "dnn" and fused else "0",
        "tstdepth.max_depth": repr(model.max_depth),
        # the pixel-scale calibration (TST docstring), already inside the graph; recorded for readers
        "tstdepth.output_gain": "%.8g" % float(model.output_gain),
        "tstdepth.width_exponent": "%.8g" % float(model.width_exponent),
        "tstdepth.scale_reference_width": "%.8g" % float(model.scale_reference_width),
        "tstdepth.mean": ",".join(str(v) for v in IMAGENET_MEAN),
        "tstdepth.std": ",".join(str(v) for v in IMAGENET_STD),
        "tstdepth.input_size": "%dx%d" % tuple(input_size),
        "tstdepth.input_order": "RGB",
        "tstdepth.focal_x_per_width": "%.8f" % focal_per_size[0],
        "tstdepth.focal_y_per_height": "%.8f" % focal_per_size[1],
    }
    del m.metadata_props[:]
    for k, v in props.items():
        e = m.metadata_props.add()
        e.key, e.value = k, v
    m.producer_name = "tstdepth tools/export_onnx.py"
    m.doc_string = "Token-Sharing Transformer (%s) monocular depth, %s form" % (model.variant, form)


def check_bn_unfolded(m):
    inits = {i.name for i in m.graph.initializer}
    bns = [n for n in m.graph.node if n.op_type == "BatchNormalization"]
    for n in bns:
        if len(n.input) != 5 or not all(i in inits for i in n.input[1:]):
            raise RuntimeError("BatchNormalization %s without gamma/beta/mean/var initializers" % n.name)
    return len(bns)


def export_model(model, path, form="dnn", size=TRAIN_SIZE, opset=DEFAULT_OPSET, batch=1,
                 train_size=TRAIN_SIZE, fused=False, focal_per_size=NYU_FOCAL_PER_SIZE):
    """Exports ``model`` (a TST) to ``path``; returns the onnx.ModelProto.

    form "dnn": custom tstdepth ops, dynamic N/H/W (``size`` is only the tracing size); with
    ``fused`` (tools/export_onnx.py's default) the encoder blocks, SFFs and the head are the fused ops of
    doc/custom_ops.md §5-7, without it they are plain Conv/BatchNormalization/Relu/... nodes.
    form "standard": standard ops only, fixed N x 3 x size."""
    if form not in ("dnn", "standard"):
        raise ValueError("form must be dnn or standard")
    model.eval()
    model.set_form(form, fused=fused)
    try:
        x = torch.zeros(batch, 3, size[0], size[1])
        m = _export_graph(model, x, opset, dynamic=(form == "dnn"))
    finally:
        model.set_form("torch")
    replace_identity_initializers(m)
    constants_to_initializers(m)
    replace_identity_initializers(m)
    set_metadata(m, model, form, train_size, fused, focal_per_size)
    out_dims = m.graph.output[0].type.tensor_type.shape.dim
    if len(out_dims) == 4 and not out_dims[1].dim_value:
        out_dims[1].Clear()
        out_dims[1].dim_value = 1
    ops = {n.op_type for n in m.graph.node}
    if form == "dnn":
        bad = ops & DNN_FORBIDDEN
        if bad:
            raise RuntimeError("dnn form contains size-dependent ops %s" % sorted(bad))
    else:
        bad = [n.op_type for n in m.graph.node if n.domain not in ("", "ai.onnx")]
        if bad:
            raise RuntimeError("standard form contains custom ops %s" % sorted(set(bad)))
        del m.opset_import[:]
        m.opset_import.extend([helper.make_opsetid("", opset)])
    check_bn_unfolded(m)
    onnx.checker.check_model(m)
    onnx.save(m, path)
    return m


def build_model(variant="TST", attention="cross", max_depth=10.0, attn_scale=None, checkpoint=None,
                seed=0, random_bn_stats=False):
    model = TST(variant, max_depth=max_depth, attention=attention, attn_scale=attn_scale)
    if checkpoint:
        model.load_state_dict(load_weights(checkpoint))
    elif random_bn_stats:
        from .random_init import randomize
        randomize(model, seed)
    else:
        torch.manual_seed(seed)
        model = TST(variant, max_depth=max_depth, attention=attention, attn_scale=attn_scale)
    model.eval()
    return model


def op_histogram(m):
    h = {}
    for n in m.graph.node:
        key = (n.domain + "::" if n.domain else "") + n.op_type
        h[key] = h.get(key, 0) + 1
    return dict(sorted(h.items()))
