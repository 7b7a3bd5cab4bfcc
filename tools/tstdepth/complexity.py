# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
"""Parameter / MAC counter in the thop <= 0.0.31 convention (the one that reproduces the paper).

Rules (forward hooks on leaf modules):
  * nn.Conv2d:        out_numel * (Cin/groups * kh * kw + has_bias)
  * nn.BatchNorm2d:   2 * numel
  * ResizeBilinearLike (bilinear, nn.Upsample-like): 11 * out_numel, except modules with
    ``counted = False`` (the final upsampling to the input size)
  * ReLU, ReLU6, Sigmoid, pooling, additions, concatenation, products: 0
The two attention matmuls (q^T k and A v) are not counted by thop; they are reported separately.
"""

from collections import OrderedDict

import torch
import torch.nn as nn

from .model import ResizeBilinearLike, SharedTokenAttention, count_params


def _conv_macs(m, out):
    kh, kw = m.kernel_size
    per_out = (m.in_channels // m.groups) * kh * kw + (1 if m.bias is not None else 0)
    return out.numel() * per_out


def profile(model, input_size=(480, 640), batch=1):
    """Returns dict(params, macs, attn_macs, per_module=OrderedDict(name -> macs of that leaf))."""
    per_module = OrderedDict()
    attn = [0]
    handles = []

    def add(name, v):
        per_module[name] = per_module.get(name, 0) + int(v)

    for name, m in model.named_modules():
        if isinstance(m, nn.Conv2d):
            handles.append(m.register_forward_hook(
                lambda mod, inp, out, name=name: add(name, _conv_macs(mod, out))))
        elif isinstance(m, nn.BatchNorm2d):
            handles.append(m.register_forward_hook(
                lambda mod, inp, out, name=name: add(name, 2 * inp[0].numel())))
        elif isinstance(m, ResizeBilinearLike):
            handles.append(m.register_forward_hook(
                lambda mod, inp, out, name=name: add(name, 11 * out.numel() if mod.counted else 0)))
        elif isinstance(m, SharedTokenAttention):
            def attn_hook(mod, inp, out):
                attn[0] += mod.attention_macs(inp[0], inp[1])
            handles.append(m.register_forward_hook(attn_hook))
    was_training = model.training
    model.eval()
    try:
        with torch.no_grad():
            model(torch.zeros(batch, 3, input_size[0], input_size[1]))
    finally:
        for h in handles:
            h.remove()
        model.train(was_training)
    return {"params": count_params(model), "macs": sum(per_module.values()), "attn_macs": attn[0],
            "per_module": per_module}


def summarize(per_module, prefix):
    """Total MACs of all leaves below ``prefix`` (a module name such as "connection.0.attn")."""
    p = prefix + "."
    return sum(v for k, v in per_module.items() if k == prefix or k.startswith(p))


def module_params(model, prefix):
    mod = model.get_submodule(prefix)
    return count_params(mod)


def report(model, sizes=((240, 320), (480, 640), (192, 640), (384, 1280))):
    lines = ["%s (attention=%s): params %d" % (model.variant, model.attention, count_params(model))]
    for s in sizes:
        r = profile(model, s)
        lines.append("  %4dx%-4d  MACs %.4f G   (+ attention matmuls %.1f M)"
                     % (s[0], s[1], r["macs"] / 1e9, r["attn_macs"] / 1e6))
    return "\n".join(lines)


if __name__ == "__main__":
    import sys
    from .model import TST
    torch.set_num_threads(2)
    variants = sys.argv[1:] or ["TST", "TST-S"]
    for v in variants:
        for att in ("cross", "self", "none"):
            print(report(TST(v, attention=att)))
