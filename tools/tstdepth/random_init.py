# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
"""Deterministic random weights with meaningful BatchNorm statistics, for export checks/fixtures.

Untrained BN (gamma 1 / beta 0 / mean 0 / var 1, and gamma 0 on the attention projection) would
make the BN and attention arithmetic invisible in a comparison. ``randomize`` therefore
1. draws random gamma/beta for every BN (including the attention projection, whose init is 0),
2. sets the running statistics to the per-channel batch statistics of a calibration forward pass
   (so activations stay O(1) through the whole net in eval mode), floors tiny variances and
   perturbs them randomly, then scales the q/k BN affines (softmax logits std ~1.5, not one-hot),
3. rescales the last head conv so that the depth logits have mean ~0 and std ~1: the output
   is then spread over (0, max_depth) instead of saturating.
"""

import math

import numpy as np
import torch
import torch.nn as nn

from .model import IMAGENET_MEAN, IMAGENET_STD, SharedTokenAttention


def image_like(shape, seed):
    """A smooth random RGB image in [0, 1], ImageNet-normalised; numpy float32 (N, 3, H, W)."""
    rng = np.random.RandomState(seed)
    n, c, h, w = shape
    out = np.zeros(shape, dtype=np.float64)
    yy, xx = np.meshgrid(np.linspace(0, 1, h), np.linspace(0, 1, w), indexing="ij")
    for i in range(n):
        for ch in range(c):
            img = np.zeros((h, w))
            # a few octaves of bilinearly upsampled noise + a gradient
            for px, amp in ((80, 0.5), (30, 0.3), (10, 0.15)):   # feature size in pixels
                cells = max(2, int(round(max(h, w) / px)))
                grid = rng.rand(cells + 1, cells + 1)
                gy, gx = yy * cells, xx * cells
                y0, x0 = np.floor(gy).astype(int).clip(0, cells - 1), np.floor(gx).astype(int).clip(0, cells - 1)
                fy, fx = gy - y0, gx - x0
                img += amp * ((1 - fy) * (1 - fx) * grid[y0, x0] + (1 - fy) * fx * grid[y0, x0 + 1]
                              + fy * (1 - fx) * grid[y0 + 1, x0] + fy * fx * grid[y0 + 1, x0 + 1])
            img += 0.2 * (rng.rand() * yy + rng.rand() * xx) + 0.02 * rng.randn(h, w)
            img = (img - img.min()) / (img.max() - img.min() + 1e-9)
            out[i, ch] = (img - IMAGENET_MEAN[ch]) / IMAGENET_STD[ch]
    return out.astype(np.float32)


@torch.no_grad()
def randomize(model, seed=0, calib_size=(240, 320), perturb=True):
    torch.manual_seed(seed)
    gen = torch.Generator().manual_seed(seed + 1)
    for m in model.modules():
        if isinstance(m, nn.Conv2d):
            # Kaiming-normal-like fan-in init keeps the raw activations O(1)
            fan_in = m.in_channels // m.groups * m.kernel_size[0] * m.kernel_size[1]
            m.weight.copy_(torch.randn(m.weight.shape, generator=gen) * math.sqrt(1.0 / fan_in))
            if m.bias is not None:
                m.bias.copy_(0.1 * torch.randn(m.bias.shape, generator=gen))
        elif isinstance(m, nn.BatchNorm2d):
            m.weight.copy_(0.5 + torch.rand(m.weight.shape, generator=gen))
            m.bias.copy_(0.2 * torch.randn(m.bias.shape, generator=gen))
    # calibrate running stats: train-mode forward with cumulative averaging over one batch
    x = torch.from_numpy(image_like((2, 3) + tuple(calib_size), seed + 2))
    bns = [m for m in model.modules() if isinstance(m, nn.BatchNorm2d)]
    saved = [(m.momentum) for m in bns]
    for m in bns:
        m.reset_running_stats()
        m.momentum = None
    was_training = model.training
    model.train()
    model(x)
    for m, mom in zip(bns, saved):
        m.momentum = mom
    for m in bns:
        # nearly constant (e.g. dead-ReLU) channels would get gains up to 1/sqrt(eps) and make
        # the net amplify float32 rounding; floor the variance at a fraction of the layer's median
        floor = 0.25 * float(m.running_var.median())
        m.running_var.clamp_(min=max(floor, 1e-3))
    if perturb:
        for m in bns:
            std = torch.sqrt(m.running_var + m.eps)
            m.running_mean.add_(0.1 * std * torch.randn(m.running_mean.shape, generator=gen))
            m.running_var.mul_(torch.exp(0.3 * torch.randn(m.running_var.shape, generator=gen)))
    model.eval()
    # soften the attention: with O(1) q and k the 16-dim logits have std ~8 and the softmax is
    # nearly one-hot, which amplifies float32 rounding ~10x; scale the q and k BN affines so that
    # the logits of the calibration image have std ~1.5
    attns = [m for m in model.modules() if isinstance(m, SharedTokenAttention)]
    stds = {}
    hooks = []
    for a in attns:
        def pre(mod, inp):
            t, g = inp
            n = t.shape[0]
            q = mod.to_q(t).reshape(n, mod.num_heads, mod.key_dim, -1)
            k = mod.to_k(g).reshape(n, mod.num_heads, mod.key_dim, -1)
            stds[mod] = float((mod.scale * torch.einsum("nhcp,nhcq->nhpq", q, k)).std())
        hooks.append(a.register_forward_pre_hook(pre))
    model(x)
    for h in hooks:
        h.remove()
    for a in attns:
        f = math.sqrt(1.5 / stds[a])
        for bn in (a.to_q.bn, a.to_k.bn):
            bn.weight.mul_(f)
            bn.bias.mul_(f)
    # spread the output: normalise the depth logits of the calibration image
    last = model.head[-1]
    feats = {}
    hnd = last.register_forward_hook(lambda mod, inp, out: feats.__setitem__("z", out))
    model(x)
    hnd.remove()
    z = feats["z"]
    s = 1.0 / float(z.std())
    last.weight.mul_(s)
    last.bias.copy_(last.bias * s - float(z.mean()) * s)
    model.train(was_training)
    return model
