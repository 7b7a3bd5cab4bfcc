# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
"""Scale-invariant log loss (Eigen et al.), as TST_SPEC §2.3 describes.

loss = scale * sqrt(mean(d^2) - lambd * mean(d)^2), d = log(gt) - log(pred) over the valid pixels
(min_depth < gt <= max_depth) of the whole batch pooled together. Pixels beyond max_depth (the
output range, sigmoid * max_depth) are targets the network cannot reach: left out (synthetic
frames seen through openings reach past 10 m; NYU's own ground truth ends there).
* GLPDepth (default): lambd 0.5, scale 1, valid gt > 0.
* BTS: lambd 0.85 ("variance focus"), scale 10, valid gt > 0.1 (NYU) / 1.0 (KITTI).
The sign of d does not matter (it is squared in both terms).
"""

import torch
import torch.nn as nn
import torch.nn.functional as F

PRESETS = {"glpdepth": dict(lambd=0.5, scale=1.0), "bts": dict(lambd=0.85, scale=10.0)}


class SiLogLoss(nn.Module):
    def __init__(self, lambd=0.5, scale=1.0, min_depth=0.0, eps=1e-6, max_depth=float("inf")):
        super().__init__()
        self.lambd, self.scale, self.min_depth, self.eps = float(lambd), float(scale), float(min_depth), float(eps)
        self.max_depth = float(max_depth)

    def forward(self, pred, target):
        if pred.shape[-2:] != target.shape[-2:]:
            pred = F.interpolate(pred, size=target.shape[-2:], mode="bilinear", align_corners=False)
        valid = (target > self.min_depth) & (target <= self.max_depth)
        if not bool(valid.any()):
            # keeps the graph (DDP needs every parameter to take part) and contributes nothing
            return pred.sum() * 0.0
        # pred > 0 always (sigmoid * max_depth); eps only guards an underflowing sigmoid
        d = torch.log(target[valid]) - torch.log(pred[valid].clamp_min(self.eps))
        var = (d * d).mean() - self.lambd * d.mean() ** 2
        return self.scale * torch.sqrt(var.clamp_min(1e-12))


def make_loss(name="glpdepth", lambd=None, scale=None, min_depth=0.0, max_depth=float("inf")):
    cfg = dict(PRESETS[name])
    if lambd is not None:
        cfg["lambd"] = lambd
    if scale is not None:
        cfg["scale"] = scale
    return SiLogLoss(cfg["lambd"], cfg["scale"], min_depth, max_depth=max_depth)
