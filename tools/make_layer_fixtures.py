#!/usr/bin/python3
# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
"""Small per-layer fixtures of the tstdepth custom ops for the C++ layer tests (committed).

  /usr/bin/python3 tools/make_layer_fixtures.py [--out test/data/layers]

Each case NAME is NAME.onnx (one or a few nodes, weights as initializers following the data
inputs in doc/custom_ops.md order), NAME.input0.npy, NAME.input1.npy, ... (graph inputs in order)
and NAME.output.npy. Expected outputs are computed in float64 by the contract reference maths
in tools/tstdepth/onnx_ops.py (and PyTorch's own conv/interpolate/adaptive_avg_pool2d where noted)
from the float32 values stored in the files; all .npy are float32, C order. See README.md there.
"""

import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import numpy as np  # noqa: E402
import onnx  # noqa: E402
import torch  # noqa: E402
import torch.nn.functional as F  # noqa: E402
from onnx import TensorProto, helper, numpy_helper  # noqa: E402

from tstdepth import onnx_ops  # noqa: E402

OPSETS = [helper.make_opsetid("", 11), helper.make_opsetid("tstdepth", 1)]


class Rng(object):
    def __init__(self, seed):
        self.r = np.random.RandomState(seed)

    def normal(self, *shape, scale=1.0):
        return (scale * self.r.randn(*shape)).astype(np.float32)

    def uniform(self, lo, hi, *shape):
        return self.r.uniform(lo, hi, shape).astype(np.float32)

    def conv_bn(self, cout, cin, k=1, groups=1):
        fan_in = cin // groups * k * k
        return [self.normal(cout, cin // groups, k, k, scale=fan_in ** -0.5),
                self.uniform(0.5, 1.5, cout), self.normal(cout, scale=0.2),
                self.normal(cout, scale=0.2), self.uniform(0.5, 1.5, cout)]


def fold(blobs, eps):
    w, g, b, m, v = [x.astype(np.float64) for x in blobs]
    inv = g / np.sqrt(v + eps)
    return [(w * inv[:, None, None, None]).astype(np.float32), (b - m * inv).astype(np.float32)]


def t64(a):
    return torch.from_numpy(np.asarray(a, dtype=np.float64))


def vi(name, arr_or_shape):
    shape = arr_or_shape.shape if hasattr(arr_or_shape, "shape") else arr_or_shape
    return helper.make_tensor_value_info(name, TensorProto.FLOAT, list(shape))


def save_case(out, name, nodes, inputs, blobs, output, doc, cases):
    """inputs: list of (name, array); blobs: list of (name, array) initializers."""
    graph = helper.make_graph(
        nodes, name, [vi(n, a) for n, a in inputs], [vi("output", output)],
        initializer=[numpy_helper.from_array(np.ascontiguousarray(a, dtype=np.float32), n) for n, a in blobs])
    model = helper.make_model(graph, opset_imports=OPSETS, producer_name="tools/make_layer_fixtures.py")
    model.ir_version = 7
    model.doc_string = doc
    onnx.checker.check_model(model)
    onnx.save(model, os.path.join(out, name + ".onnx"))
    for i, (_, a) in enumerate(inputs):
        np.save(os.path.join(out, "%s.input%d.npy" % (name, i)), np.ascontiguousarray(a, dtype=np.float32))
    np.save(os.path.join(out, name + ".output.npy"), np.ascontiguousarray(output, dtype=np.float32))
    cases.append((name, [a.shape for _, a in inputs], output.shape, doc))


def attention_case(out, cases, name, rng, n, ct, cg, ht, wt, hg, wg, nh, kd, vd, scale, eps,
                   folded=False, self_attn=False, doc=""):
    t = rng.normal(n, ct, ht, wt)
    g = t if self_attn else rng.normal(n, cg, hg, wg)
    cg = ct if self_attn else cg
    blobs = rng.conv_bn(nh * kd, ct) + rng.conv_bn(nh * kd, cg) + rng.conv_bn(nh * vd, cg) + rng.conv_bn(ct, nh * vd)
    y = onnx_ops.attention_ref(t64(t), t64(g), nh, kd, vd, scale, eps, *[t64(b) for b in blobs]).numpy()
    if folded:
        blobs = sum([fold(blobs[5 * i:5 * i + 5], eps) for i in range(4)], [])
        names = ["Wq", "bq", "Wk", "bk", "Wv", "bv", "Wp", "bp"]
    else:
        names = ["%s.%s" % (p, s) for p in "qkvp" for s in ("W", "gamma", "beta", "mean", "var")]
    blob_names = [name + "." + b for b in names]
    data_inputs = [("t", t)] if self_attn else [("t", t), ("g", g)]
    node = helper.make_node("SharedTokenAttention", ["t", "t" if self_attn else "g"] + blob_names, ["output"],
                            domain="tstdepth", num_heads=nh, key_dim=kd, value_dim=vd, scale=scale, eps=eps)
    save_case(out, name, [node], data_inputs, list(zip(blob_names, blobs)), y, doc, cases)


def ffn_case(out, cases, name, rng, n, c, h, w, hidden, eps, folded=False, act_after_fc1=None, doc=""):
    t = rng.normal(n, c, h, w)
    blobs = rng.conv_bn(hidden, c) + [rng.normal(hidden, 1, 3, 3, scale=1 / 3.0), rng.normal(hidden, scale=0.2)] \
        + rng.conv_bn(c, hidden)
    tb = [t64(b) for b in blobs]
    if act_after_fc1:
        a = onnx_ops._relu6(onnx_ops._conv_bn(t64(t), *tb[0:5], eps))
        a = F.conv2d(a, tb[5], tb[6], padding=1, groups=hidden)
        y = (t64(t) + onnx_ops._conv_bn(onnx_ops._relu6(a), *tb[7:12], eps)).numpy()
    else:
        y = onnx_ops.ffn_ref(t64(t), eps, *tb).numpy()
    if folded:
        blobs = fold(blobs[0:5], eps) + blobs[5:7] + fold(blobs[7:12], eps)
        names = ["W1", "b1", "Wdw", "bdw", "W2", "b2"]
    else:
        names = ["1.W", "1.gamma", "1.beta", "1.mean", "1.var", "Wdw", "bdw",
                 "2.W", "2.gamma", "2.beta", "2.mean", "2.var"]
    blob_names = [name + "." + b for b in names]
    attrs = {"eps": eps}
    if act_after_fc1 is not None:
        attrs["act_after_fc1"] = int(act_after_fc1)
    node = helper.make_node("TokenFFN", ["t"] + blob_names, ["output"], domain="tstdepth", **attrs)
    save_case(out, name, [node], [("t", t)], list(zip(blob_names, blobs)), y, doc, cases)


def like_case(out, cases, name, rng, op, xshape, refshape, doc):
    x = rng.normal(*xshape)
    ref = rng.normal(*refshape)
    size = tuple(refshape[2:])
    if op == "AdaptiveAvgPoolLike":
        y = F.adaptive_avg_pool2d(t64(x), size).numpy()
        y2 = onnx_ops.adaptive_pool_ref(t64(x), t64(ref)).numpy()
    else:
        y = F.interpolate(t64(x), size=size, mode="bilinear", align_corners=False).numpy()
        y2 = onnx_ops.resize_ref(t64(x), t64(ref)).numpy()
    assert np.abs(y - y2).max() < 1e-12, (name, np.abs(y - y2).max())
    node = helper.make_node(op, ["x", "ref"], ["output"], domain="tstdepth")
    save_case(out, name, [node], [("x", x), ("ref", ref)], [], y, doc, cases)


def mixed_case(out, cases, rng):
    """image 1x3x10x12 -> Conv3x3 s2 + bias -> Relu = f (1x16x5x6); g = Conv1x1(f) + bias (24ch);
    gp = AdaptiveAvgPoolLike(g, gref) (3x4); t = AdaptiveAvgPoolLike(f, gp);
    t = SharedTokenAttention(t, gp); t = TokenFFN(t); o = f + ResizeBilinearLike(t, f);
    output = ResizeBilinearLike(o, image)."""
    name = "mixed"
    x = rng.normal(1, 3, 10, 12)
    gref = rng.normal(1, 1, 3, 4)
    w1, b1 = rng.normal(16, 3, 3, 3, scale=27 ** -0.5), rng.normal(16, scale=0.2)
    w2, b2 = rng.normal(24, 16, 1, 1, scale=16 ** -0.5), rng.normal(24, scale=0.2)
    nh, kd, vd, scale, eps = 2, 8, 12, 1.0, 1e-5
    ab = rng.conv_bn(nh * kd, 16) + rng.conv_bn(nh * kd, 24) + rng.conv_bn(nh * vd, 24) + rng.conv_bn(16, nh * vd)
    fb = rng.conv_bn(32, 16) + [rng.normal(32, 1, 3, 3, scale=1 / 3.0), rng.normal(32, scale=0.2)] + rng.conv_bn(16, 32)
    f = F.relu(F.conv2d(t64(x), t64(w1), t64(b1), stride=2, padding=1))
    g = F.conv2d(f, t64(w2), t64(b2))
    gp = F.adaptive_avg_pool2d(g, (3, 4))
    t = F.adaptive_avg_pool2d(f, (3, 4))
    t = onnx_ops.attention_ref(t, gp, nh, kd, vd, scale, eps, *[t64(b) for b in ab])
    t = onnx_ops.ffn_ref(t, eps, *[t64(b) for b in fb])
    o = f + F.interpolate(t, size=f.shape[2:], mode="bilinear", align_corners=False)
    y = F.interpolate(o, size=x.shape[2:], mode="bilinear", align_corners=False).numpy()
    an = ["mixed.attn.%s.%s" % (p, s) for p in "qkvp" for s in ("W", "gamma", "beta", "mean", "var")]
    fn = ["mixed.ffn.%s" % s for s in ("1.W", "1.gamma", "1.beta", "1.mean", "1.var", "Wdw", "bdw",
                                         "2.W", "2.gamma", "2.beta", "2.mean", "2.var")]
    nodes = [
        helper.make_node("Conv", ["image", "conv1.W", "conv1.b"], ["c1"], kernel_shape=[3, 3], strides=[2, 2],
                         pads=[1, 1, 1, 1]),
        helper.make_node("Relu", ["c1"], ["f"]),
        helper.make_node("Conv", ["f", "conv2.W", "conv2.b"], ["g"], kernel_shape=[1, 1]),
        helper.make_node("AdaptiveAvgPoolLike", ["g", "gref"], ["gp"], domain="tstdepth"),
        helper.make_node("AdaptiveAvgPoolLike", ["f", "gp"], ["t0"], domain="tstdepth"),
        helper.make_node("SharedTokenAttention", ["t0", "gp"] + an, ["t1"], domain="tstdepth",
                         num_heads=nh, key_dim=kd, value_dim=vd, scale=scale, eps=eps),
        helper.make_node("TokenFFN", ["t1"] + fn, ["t2"], domain="tstdepth", eps=eps),
        helper.make_node("ResizeBilinearLike", ["t2", "f"], ["t3"], domain="tstdepth"),
        helper.make_node("Add", ["f", "t3"], ["o"]),
        helper.make_node("ResizeBilinearLike", ["o", "image"], ["output"], domain="tstdepth"),
    ]
    blobs = [("conv1.W", w1), ("conv1.b", b1), ("conv2.W", w2), ("conv2.b", b2)] + list(zip(an, ab)) + list(zip(fn, fb))
    save_case(out, name, nodes, [("image", x), ("gref", gref)], blobs, y,
              "Conv3x3s2+Relu -> Conv1x1 -> pool to gref size (3x4) -> attention(pool(f), gp) (2 heads, kd 8, "
              "vd 12) -> TokenFFN (hidden 32) -> f + resize(t, f) -> resize to the image size", cases)


def make(out):
    os.makedirs(out, exist_ok=True)
    cases = []
    rng = Rng(20230529)
    attention_case(out, cases, "attention", rng, 1, 16, 24, 3, 5, 4, 6, 2, 8, 12, 1.0, 1e-5,
                   doc="cross-attention t 1x16x3x5, g 1x24x4x6, 2 heads, key_dim 8, value_dim 12, scale 1, unfolded BN")
    attention_case(out, cases, "attention_b2", rng, 2, 16, 24, 3, 5, 4, 6, 2, 8, 12, 8 ** -0.5, 1e-3,
                   doc="as attention with batch 2, scale 1/sqrt(8), eps 1e-3")
    attention_case(out, cases, "attention_tst", rng, 1, 32, 40, 4, 5, 4, 5, 2, 16, 32, 1.0, 1e-5,
                   doc="TST-like dims: t 1x32x4x5, g 1x40x4x5, 2 heads, key_dim 16, value_dim 32")
    attention_case(out, cases, "attention_self", rng, 1, 16, 16, 3, 5, 3, 5, 3, 4, 6, 1.0, 1e-5, self_attn=True,
                   doc="self-attention (node inputs t, t; one graph input), t 1x16x3x5, 3 heads, key_dim 4, value_dim 6")
    attention_case(out, cases, "attention_folded", rng, 2, 16, 24, 3, 5, 4, 6, 2, 8, 12, 1.0, 1e-5, folded=True,
                   doc="folded form (8 blobs Wq,bq,Wk,bk,Wv,bv,Wp,bp), batch 2, t 2x16x3x5, g 2x24x4x6")
    ffn_case(out, cases, "ffn", rng, 1, 16, 3, 5, 32, 1e-5, doc="TokenFFN t 1x16x3x5, hidden 32, unfolded BN")
    ffn_case(out, cases, "ffn_b2", rng, 2, 16, 4, 6, 32, 1e-3, act_after_fc1=0,
             doc="TokenFFN batch 2, t 2x16x4x6, eps 1e-3, act_after_fc1=0 given explicitly")
    ffn_case(out, cases, "ffn_act", rng, 1, 16, 3, 5, 32, 1e-5, act_after_fc1=1,
             doc="TokenFFN with act_after_fc1=1 (ReLU6 after BN_1)")
    ffn_case(out, cases, "ffn_folded", rng, 1, 16, 3, 5, 32, 1e-5, folded=True,
             doc="TokenFFN folded form (6 blobs W1,b1,Wdw,bdw,W2,b2)")
    like_case(out, cases, "pool", rng, "AdaptiveAvgPoolLike", (1, 3, 7, 9), (1, 1, 3, 4),
              "AdaptiveAvgPoolLike x 1x3x7x9 -> ref 3x4 (overlapping windows)")
    like_case(out, cases, "pool_overlap_b2", rng, "AdaptiveAvgPoolLike", (2, 2, 30, 40), (1, 5, 8, 10),
              "AdaptiveAvgPoolLike x 2x2x30x40 -> 8x10 (the 240x320 F1 case), ref with other N and C")
    like_case(out, cases, "pool_up", rng, "AdaptiveAvgPoolLike", (1, 2, 3, 4), (1, 1, 5, 6),
              "AdaptiveAvgPoolLike to a larger size 3x4 -> 5x6 (windows repeat input cells)")
    like_case(out, cases, "resize", rng, "ResizeBilinearLike", (1, 3, 3, 4), (1, 1, 7, 9),
              "ResizeBilinearLike x 1x3x3x4 -> 7x9")
    like_case(out, cases, "resize_b2", rng, "ResizeBilinearLike", (2, 4, 8, 10), (1, 3, 15, 20),
              "ResizeBilinearLike x 2x4x8x10 -> 15x20 (the 240x320 1/32 -> 1/16 case)")
    like_case(out, cases, "resize_down", rng, "ResizeBilinearLike", (1, 2, 9, 7), (1, 1, 4, 3),
              "ResizeBilinearLike downsampling 9x7 -> 4x3 (no antialiasing, PyTorch rule)")
    mixed_case(out, cases, rng)
    return cases


README_HEAD = """# Layer fixtures of the `tstdepth` custom ONNX ops

Generated by `/usr/bin/python3 tools/make_layer_fixtures.py` (deterministic, seed 20230529; rerun
to regenerate, then commit). Contract: `doc/custom_ops.md`.

For each case `NAME`: `NAME.onnx` (custom nodes in domain `tstdepth`, opset imports `""` 11 and
`tstdepth` 1, weights as initializers after the data inputs in contract order),
`NAME.input<i>.npy` = graph input `i` (in graph-input order, so a test can `setInput` them by
the names below), `NAME.output.npy` = expected graph output `output`. All `.npy` are
little-endian float32 C-order v1.0. Expected values: float64 evaluation of the contract maths
(`tools/tstdepth/onnx_ops.py`: `attention_ref`, `ffn_ref`; PyTorch `adaptive_avg_pool2d` /
`interpolate(bilinear, align_corners=False)` for the pool/resize cases, cross-checked against
the separable-matrix reference) on the float32 values stored in the files, rounded to float32.
A float32 implementation should match to ~1e-5 absolute (values are O(1)).

| case | graph inputs | output | what |
|---|---|---|---|
"""


def write_readme(out, cases):
    lines = [README_HEAD]
    for name, ins, outshape, doc in cases:
        m = onnx.load(os.path.join(out, name + ".onnx"))
        in_names = [i.name for i in m.graph.input]
        ins_s = ", ".join("`%s` %s" % (n, "x".join(map(str, s))) for n, s in zip(in_names, ins))
        lines.append("| `%s` | %s | %s | %s |\n" % (name, ins_s, "x".join(map(str, outshape)), doc))
    with open(os.path.join(out, "README.md"), "w") as f:
        f.write("".join(lines))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "test", "data", "layers"))
    args = ap.parse_args(argv)
    cases = make(args.out)
    write_readme(args.out, cases)
    print("wrote %d cases to %s" % (len(cases), os.path.abspath(args.out)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
