#!/usr/bin/python3
# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
"""Writes the seed corpus of fuzz_layer_params (test/fuzz/corpus/layer_params/): byte strings that the
target's decoder (fuzz_layer_params.cpp, class Bytes) turns into *valid* layers of each type, so
the fuzzer starts from inputs that reach getMemoryShapes() and forward(). The model-loading corpus
(test/fuzz/corpus/model_loading/) is copies of small committed ONNX files; see test/fuzz/README.md.

  /usr/bin/python3 test/fuzz/make_seeds.py
"""
import os
import random

OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "corpus", "layer_params")
rnd = random.Random(9)


def small_int(v):            # intAttr(): selector 2 -> range(1, 16)
    assert 1 <= v <= 16
    return [2, v - 1]


def fval(x):                 # floatValue(): selector 2 -> range(-40, 40) / 8
    q = int(round(x * 8))
    assert -40 <= q <= 40
    return [2, q + 40]


def blob(shape, positive=False):
    out = [len(shape) - 1] + list(shape) + [0]   # dims, extents, type CV_32F
    n = 1
    for s in shape:
        n *= s
    for _ in range(n):
        out += fval(rnd.uniform(0.5, 1.5) if positive else rnd.uniform(-1, 1))
    return out


def conv_bn(cout, cin, k=1):
    return [blob([cout, cin, k, k]), blob([cout]), blob([cout]), blob([cout]), blob([cout], True)]


def shapes(*ss):
    out = [len(ss)]
    for s in ss:
        out.append(len(s) - 3)
        for d in s:
            out += [1, d - 1]                    # range(0,1) = 1 -> range(1, 5)
    return out


def attention(nh, kd, vd, cn, cg, t, g, folded=False):
    b = [0, 0x3f]                                # type 0, attrs num_heads key_dim value_dim act scale eps
    b += [1] + small_int(nh) + [1] + small_int(kd) + [1] + small_int(vd) + [1] + small_int(1)
    b += fval(0.5) + fval(0.125)
    blobs = []
    for cout, cin in ((nh * kd, cn), (nh * kd, cg), (nh * vd, cg), (cn, nh * vd)):
        blobs += conv_bn(cout, cin)[:2] if folded else conv_bn(cout, cin)
    b += [len(blobs)] + sum(blobs, []) + shapes(t, g)
    return bytes(b)


def ffn(c, hidden, t, act=0, folded=False):
    b = [1, 0x20 if not act else 0x28]          # type 1, attrs eps (bit 5) (+ act_after_fc1, bit 3)
    if act:
        b += [1] + small_int(1)
    b += fval(0.125)
    blobs = conv_bn(hidden, c) if not folded else conv_bn(hidden, c)[:2]
    blobs += [blob([hidden, 1, 3, 3]), blob([hidden])]
    blobs += conv_bn(c, hidden) if not folded else conv_bn(c, hidden)[:2]
    b += [len(blobs)] + sum(blobs, []) + shapes(t)
    return bytes(b)


def int_attr(v):             # setInt(): a byte that is not 0 mod 16, then intAttr()
    return [1] + (small_int(v) if v >= 1 else [1, v + 2])   # selector 1 -> range(-2, 2)


def inverted_residual(cin, hidden, cout, stride, residual, x, expand=True):
    b = [4, 0x60] + fval(0.125) + int_attr(stride) + int_attr(residual)   # attrs eps, stride+residual
    blobs = conv_bn(hidden, cin) if expand else []
    blobs += [blob([hidden, 1, 3, 3]), blob([hidden]), blob([hidden]), blob([hidden]), blob([hidden], True)]
    blobs += conv_bn(cout, hidden)
    b += [len(blobs)] + sum(blobs, []) + shapes(x)
    return bytes(b)


def conv_bias_bn(cout, cin):
    w, g, be, m, v = conv_bn(cout, cin, 3)
    return [w, blob([cout]), g, be, m, v]


def selective_feature_fusion(c, x):
    b = [5, 0x20] + fval(0.125)                  # attr eps
    blobs = conv_bias_bn(c, 2 * c) + conv_bias_bn(c // 2, c) + [blob([2, c // 2, 3, 3]), blob([2])]
    b += [len(blobs)] + sum(blobs, []) + shapes(x, x)
    return bytes(b)


def depth_head(c, hidden, x):
    b = [6, 0x80] + fval(4.0)                    # attr max_depth
    blobs = [blob([hidden, c, 3, 3]), blob([hidden]), blob([1, hidden, 3, 3]), blob([1])]
    b += [len(blobs)] + sum(blobs, []) + shapes(x)
    return bytes(b)


def conv(cin, cout, k, stride, activation, x, batch_norm=True):
    b = [7, 0x60] + fval(0.125) + int_attr(stride) + int_attr(0) + [activation]  # eps, stride, activation
    blobs = conv_bn(cout, cin, k) if batch_norm else [blob([cout, cin, k, k]), blob([cout])]
    b += [len(blobs)] + sum(blobs, []) + shapes(x)
    return bytes(b)


def resample(kind, x, ref):
    return bytes([kind, 0, 0] + shapes(x, ref))


seeds = {
    "attention": attention(2, 2, 3, 3, 4, (1, 3, 2, 3), (1, 4, 3, 2)),
    "attention_folded": attention(1, 2, 2, 2, 2, (2, 2, 2, 2), (2, 2, 1, 3), folded=True),
    "ffn": ffn(2, 4, (1, 2, 3, 3)),
    "ffn_act_folded": ffn(3, 2, (2, 3, 2, 4), act=1, folded=True),
    "pool": resample(2, (1, 2, 5, 4), (1, 1, 2, 3)),
    "resize": resample(3, (1, 2, 2, 3), (1, 1, 5, 4)),
    "inverted_residual": inverted_residual(2, 4, 2, 1, 1, (1, 2, 5, 4)),
    "inverted_residual_stride2_no_expand": inverted_residual(3, 3, 2, 2, 0, (2, 3, 5, 3), expand=False),
    "selective_feature_fusion": selective_feature_fusion(2, (1, 2, 3, 4)),
    "depth_head": depth_head(2, 3, (1, 2, 4, 5)),
    "conv_stem": conv(3, 2, 3, 2, 1, (1, 3, 5, 4)),
    "conv_1x1_bias": conv(4, 3, 1, 1, 0, (2, 4, 3, 2), batch_norm=False),
}
os.makedirs(OUT, exist_ok=True)
for name, data in seeds.items():
    with open(os.path.join(OUT, name), "wb") as f:
        f.write(data)
print("wrote %d seeds to %s" % (len(seeds), OUT))
