#!/usr/bin/python3
# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
"""Tiny ONNX files that are wrong in one way each, for the reliability tests (committed).

  /usr/bin/python3 tools/make_bad_fixtures.py [--out test/data/bad]

Every file is a *valid* ONNX protobuf (onnx.checker passes where the checker knows the ops), so
what it exercises is cv::tstdepth's and cv::dnn's handling of a model that parses but is not a
usable TST depth model. Also writes `tiny_depth.onnx`, a minimal *good* depth model (1x3xHxW ->
1x1xHxW through all four custom ops), the positive control and a fuzzing seed. Deterministic
(seed 9). See test/data/bad/README.md (written by this script) and doc/reliability.md.
"""

import argparse
import os

import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper

OPSETS = [helper.make_opsetid("", 11), helper.make_opsetid("tstdepth", 1)]
rng = np.random.RandomState(9)


def w(*shape, scale=0.3):
    return (scale * rng.randn(*shape)).astype(np.float32)


def bn(c):
    return [rng.uniform(0.5, 1.5, c).astype(np.float32), w(c, scale=0.1), w(c, scale=0.1),
            rng.uniform(0.5, 1.5, c).astype(np.float32)]


def image_input(name="image"):
    return helper.make_tensor_value_info(name, TensorProto.FLOAT, ["N", 3, "H", "W"])


def save(out, name, nodes, inputs, outputs, inits, doc, cases, check=True):
    graph = helper.make_graph(nodes, name, inputs, outputs,
                              initializer=[numpy_helper.from_array(a, n) for n, a in inits])
    model = helper.make_model(graph, opset_imports=OPSETS, producer_name="tools/make_bad_fixtures.py")
    model.ir_version = 7
    model.doc_string = doc
    if check:
        onnx.checker.check_model(model)
    onnx.save(model, os.path.join(out, name + ".onnx"))
    cases.append((name, doc))


def attention_inits(prefix, cn, cg, nh, kd, vd):
    """The 20 unfolded blobs of SharedTokenAttention in contract order (doc/custom_ops.md §1)."""
    out = []
    for role, cout, cin in (("q", nh * kd, cn), ("k", nh * kd, cg), ("v", nh * vd, cg), ("p", cn, nh * vd)):
        out.append(("%s.%s.w" % (prefix, role), w(cout, cin, 1, 1)))
        for j, a in enumerate(bn(cout)):
            out.append(("%s.%s.bn%d" % (prefix, role, j), a))
    return out


def ffn_inits(prefix, c, hidden, dw_k=3):
    out = [("%s.fc1.w" % prefix, w(hidden, c, 1, 1))]
    out += [("%s.fc1.bn%d" % (prefix, j), a) for j, a in enumerate(bn(hidden))]
    out += [("%s.dw.w" % prefix, w(hidden, 1, dw_k, dw_k)), ("%s.dw.b" % prefix, w(hidden, scale=0.1))]
    out.append(("%s.fc2.w" % prefix, w(c, hidden, 1, 1)))
    out += [("%s.fc2.bn%d" % (prefix, j), a) for j, a in enumerate(bn(c))]
    return out


def tiny_depth(out, cases, name="tiny_depth", attn_attrs=None, attn_inits=None, ffn_inits_=None,
               doc="", check=True):
    """image -> conv s2 (8 ch) -> pool-like to a max-pooled reference -> attention(t, t) -> FFN
    -> conv 1 ch -> resize-like to the image -> sigmoid * 10 (the TST head's range)."""
    c = 8
    attrs = dict(num_heads=2, key_dim=4, value_dim=4, scale=0.5, eps=1e-5) if attn_attrs is None else attn_attrs
    nodes = [
        helper.make_node("Conv", ["image", "stem.w", "stem.b"], ["f"], kernel_shape=[3, 3],
                         strides=[2, 2], pads=[1, 1, 1, 1]),
        helper.make_node("MaxPool", ["f"], ["ref"], kernel_shape=[4, 4], strides=[4, 4]),
        helper.make_node("AdaptiveAvgPoolLike", ["f", "ref"], ["t"], domain="tstdepth"),
        helper.make_node("SharedTokenAttention",
                         ["t", "t"] + [n for n, _ in (attn_inits if attn_inits is not None else
                                                      attention_inits("attn", c, c, 2, 4, 4))],
                         ["a"], domain="tstdepth", **attrs),
        helper.make_node("TokenFFN", ["a"] + [n for n, _ in (ffn_inits_ if ffn_inits_ is not None else
                                                             ffn_inits("ffn", c, 2 * c))],
                         ["m"], domain="tstdepth", eps=1e-5, act_after_fc1=0),
        helper.make_node("Conv", ["m", "head.w", "head.b"], ["d"], kernel_shape=[1, 1]),
        helper.make_node("ResizeBilinearLike", ["d", "image"], ["u"], domain="tstdepth"),
        helper.make_node("Sigmoid", ["u"], ["s"]),
        helper.make_node("Mul", ["s", "max_depth"], ["depth"]),
    ]
    inits = [("stem.w", w(c, 3, 3, 3)), ("stem.b", w(c, scale=0.1))]
    inits += attn_inits if attn_inits is not None else attention_inits("attn", c, c, 2, 4, 4)
    inits += ffn_inits_ if ffn_inits_ is not None else ffn_inits("ffn", c, 2 * c)
    inits += [("head.w", w(1, c, 1, 1)), ("head.b", np.zeros(1, np.float32)),
              ("max_depth", np.array([10.0], np.float32))]
    # Deduplicate initializer names (a test may reuse the default blobs).
    seen, unique = set(), []
    for n, a in inits:
        if n not in seen:
            seen.add(n)
            unique.append((n, a))
    save(out, name, nodes, [image_input()],
         [helper.make_tensor_value_info("depth", TensorProto.FLOAT, ["N", 1, "H", "W"])],
         unique, doc, cases, check)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=os.path.join(os.path.dirname(__file__), "..", "test", "data", "bad"))
    args = ap.parse_args()
    out = os.path.abspath(args.out)
    os.makedirs(out, exist_ok=True)
    cases = []

    tiny_depth(out, cases, doc="GOOD control: a minimal depth model through all four custom ops")

    # ---- valid ONNX of another network (standard ops only) ----
    save(out, "classifier", [
        helper.make_node("Conv", ["image", "cw", "cb"], ["f"], kernel_shape=[3, 3], pads=[1, 1, 1, 1]),
        helper.make_node("Relu", ["f"], ["r"]),
        helper.make_node("GlobalAveragePool", ["r"], ["gp"]),
        helper.make_node("Flatten", ["gp"], ["fl"], axis=1),
        helper.make_node("Gemm", ["fl", "fw", "fb"], ["logits"], transB=1)],
        [image_input()], [helper.make_tensor_value_info("logits", TensorProto.FLOAT, ["N", 10])],
        [("cw", w(4, 3, 3, 3)), ("cb", w(4)), ("fw", w(10, 4)), ("fb", w(10))],
        "another network: an image classifier (1x3xHxW -> 1x10), not a depth map", cases)
    save(out, "segmenter", [
        helper.make_node("Conv", ["image", "cw", "cb"], ["logits"], kernel_shape=[1, 1])],
        [image_input()], [helper.make_tensor_value_info("logits", TensorProto.FLOAT, ["N", 5, "H", "W"])],
        [("cw", w(5, 3, 1, 1)), ("cb", w(5))],
        "another network: 5-class segmentation (1x3xHxW -> 1x5xHxW)", cases)
    save(out, "two_outputs", [
        helper.make_node("Conv", ["image", "cw", "cb"], ["depth"], kernel_shape=[1, 1]),
        helper.make_node("Conv", ["image", "aw", "cb"], ["aux"], kernel_shape=[1, 1])],
        [image_input()], [helper.make_tensor_value_info("depth", TensorProto.FLOAT, ["N", 1, "H", "W"]),
                          helper.make_tensor_value_info("aux", TensorProto.FLOAT, ["N", 1, "H", "W"])],
        [("cw", w(1, 3, 1, 1)), ("aw", w(1, 3, 1, 1)), ("cb", w(1))],
        "another network: two outputs (depth and an auxiliary map)", cases)
    save(out, "gray_input", [
        helper.make_node("Conv", ["image", "cw", "cb"], ["depth"], kernel_shape=[1, 1])],
        [helper.make_tensor_value_info("image", TensorProto.FLOAT, ["N", 1, "H", "W"])],
        [helper.make_tensor_value_info("depth", TensorProto.FLOAT, ["N", 1, "H", "W"])],
        [("cw", w(1, 1, 1, 1)), ("cb", w(1))],
        "another network: a depth net for 1-channel input (N x 1 x H x W)", cases)
    save(out, "token_input", [
        helper.make_node("TokenFFN", ["t"] + [n for n, _ in ffn_inits("ffn", 3, 6)], ["y"],
                         domain="tstdepth", eps=1e-5)],
        [helper.make_tensor_value_info("t", TensorProto.FLOAT, [1, 3, 4, 5])],
        [helper.make_tensor_value_info("y", TensorProto.FLOAT, [1, 3, 4, 5])],
        ffn_inits("ffn", 3, 6), "another network: the module's ops, a fixed 1x3x4x5 token in and out",
        cases, check=False)

    # ---- the custom ops with wrong attributes ----
    base = dict(num_heads=2, key_dim=4, value_dim=4, scale=0.5, eps=1e-5)
    no_heads = {k: v for k, v in base.items() if k != "num_heads"}
    tiny_depth(out, cases, "attn_missing_num_heads", attn_attrs=no_heads,
               doc="SharedTokenAttention without its required num_heads", check=False)
    tiny_depth(out, cases, "attn_zero_key_dim", attn_attrs=dict(base, key_dim=0),
               doc="SharedTokenAttention key_dim = 0", check=False)
    tiny_depth(out, cases, "attn_negative_heads", attn_attrs=dict(base, num_heads=-3),
               doc="SharedTokenAttention num_heads = -3", check=False)
    tiny_depth(out, cases, "attn_heads_do_not_divide", attn_attrs=dict(base, num_heads=3),
               doc="SharedTokenAttention num_heads = 3 with 8 q channels", check=False)
    tiny_depth(out, cases, "attn_dims_disagree", attn_attrs=dict(base, key_dim=2),
               doc="SharedTokenAttention key_dim = 2 but the q weights have 2*4 rows", check=False)
    tiny_depth(out, cases, "attn_huge_heads", attn_attrs=dict(base, num_heads=2 ** 30, key_dim=2 ** 30),
               doc="SharedTokenAttention num_heads = key_dim = 2^30 (num_heads*key_dim overflows int)",
               check=False)
    tiny_depth(out, cases, "attn_string_heads", attn_attrs=dict(base, num_heads="two"),
               doc="SharedTokenAttention num_heads given as a string", check=False)

    # ---- the custom ops with wrong weight shapes / counts ----
    good_attn = attention_inits("attn", 8, 8, 2, 4, 4)
    bad = list(good_attn)
    bad[5] = ("attn.k.w", w(8, 5, 1, 1))  # k projection reads 5 channels, the token has 8
    tiny_depth(out, cases, "attn_k_weight_wrong_channels", attn_inits=bad,
               doc="SharedTokenAttention k weight 8x5x1x1 for an 8-channel token", check=False)
    bad = list(good_attn)
    bad[2] = ("attn.q.bn1", w(7))  # beta of 7 values for 8 channels
    tiny_depth(out, cases, "attn_bn_wrong_length", attn_inits=bad,
               doc="SharedTokenAttention q BatchNorm beta of 7 values for 8 channels", check=False)
    bad = list(good_attn)
    bad[4] = ("attn.q.bn3", -np.ones(8, np.float32))  # negative variance
    tiny_depth(out, cases, "attn_negative_variance", attn_inits=bad,
               doc="SharedTokenAttention q BatchNorm variance < 0", check=False)
    tiny_depth(out, cases, "attn_19_blobs", attn_inits=good_attn[:19],
               doc="SharedTokenAttention with 19 weight blobs (20 or 8 expected)", check=False)
    bad = list(good_attn)
    bad[0] = ("attn.q.w", w(8, 8, 3, 3))
    tiny_depth(out, cases, "attn_3x3_projection", attn_inits=bad,
               doc="SharedTokenAttention q projection 8x8x3x3 (must be 1x1)", check=False)
    tiny_depth(out, cases, "ffn_5x5_depthwise", ffn_inits_=ffn_inits("ffn", 8, 16, dw_k=5),
               doc="TokenFFN depthwise weight 16x1x5x5 (must be 3x3)", check=False)
    good_ffn = ffn_inits("ffn", 8, 16)
    bad = list(good_ffn)
    bad[7] = ("ffn.fc2.w", w(8, 12, 1, 1))
    tiny_depth(out, cases, "ffn_fc2_wrong_hidden", ffn_inits_=bad,
               doc="TokenFFN fc2 weight 8x12 for hidden 16", check=False)
    bad = list(good_ffn)
    bad[0] = ("ffn.fc1.w", w(16, 5, 1, 1))
    tiny_depth(out, cases, "ffn_fc1_wrong_channels", ffn_inits_=bad,
               doc="TokenFFN fc1 weight 16x5 for an 8-channel token", check=False)
    bad = ffn_inits("ffn", 8, 16)
    bad[5] = ("ffn.dw.w", w(16, 1, 1, 9))
    tiny_depth(out, cases, "ffn_1x9_depthwise", ffn_inits_=bad,
               doc="TokenFFN depthwise weight 16x1x1x9 (k*k = 9 but not 3x3; was accepted and run as 3x3 "
                   "until readConv required square kernels)", check=False)

    # Not generated: fuzz_tensor_shorter_than_dims.onnx is the crash input found by
    # test/fuzz/fuzz_model_loading (tiny_depth.onnx with one varint changed), kept as a regression case.
    cases.append(("fuzz_tensor_shorter_than_dims", "found by fuzz_model_loading (committed as found, not "
                  "generated): an initializer whose raw_data is shorter than its dims declare"))
    cases.append(("fuzz_conv_inputs_name_nothing", "found by fuzz_model_loading (committed as found): "
                  "classifier.onnx mutated so that its Conv's weight and bias inputs name no tensor"))
    cases.append(("fuzz_attention_grid_overflows_int", "found by fuzz_model_loading (committed as found): a "
                  "SharedTokenAttention whose token grid's H x W overflows int (was undefined behaviour "
                  "in its shape check)"))
    cases.append(("fuzz_attention_zero_batch_hides_overflow", "found by fuzz_model_loading (committed as "
                  "found): a SharedTokenAttention whose token grid overflows int while the import-time "
                  "batch is 0 (the size check's product was 0, the cast after it undefined behaviour)"))
    with open(os.path.join(out, "README.md"), "w") as f:
        f.write("# Bad-model fixtures (reliability tests)\n\n"
                "Generated by `/usr/bin/python3 tools/make_bad_fixtures.py` (deterministic, seed 9); "
                "rerun to regenerate, then commit. Each file is a parseable ONNX model that is wrong "
                "in one way. What cv::tstdepth answers for each: `doc/reliability.md`.\n\n"
                "| file | what |\n|---|---|\n")
        for name, doc in cases:
            f.write("| `%s.onnx` | %s |\n" % (name, doc))
    print("wrote %d models to %s" % (len(cases), out))


if __name__ == "__main__":
    main()
