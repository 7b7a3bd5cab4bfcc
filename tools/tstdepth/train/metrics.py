# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
"""Validation metrics with the BTS / GLPDepth protocol of doc/evaluation.md: the prediction is
upsampled (bilinear) to the ground truth, valid pixels are min_depth < gt < max_depth (strict)
inside the protocol's crop, the prediction is clamped to [min_depth, max_depth], each image's
metrics are computed alone and the dataset value is the mean over images."""

import math

import torch
import torch.nn.functional as F

NAMES = ("d1", "d2", "d3", "abs_rel", "sq_rel", "rmse", "rmse_log", "log10", "silog")
PROTOCOLS = ("range", "nyu", "kitti_garg", "kitti_eigen")


def crop_mask(h, w, protocol, device=None):
    m = torch.zeros(h, w, dtype=torch.bool, device=device)
    if protocol == "range":
        m[:] = True
    elif protocol == "nyu":
        if (h, w) != (480, 640):
            raise ValueError("the NYU Eigen crop needs 480x640 ground truth, got %dx%d" % (h, w))
        m[45:471, 41:601] = True
    elif protocol == "kitti_garg":
        m[int(0.40810811 * h):int(0.99189189 * h), int(0.03594771 * w):int(0.96405229 * w)] = True
    elif protocol == "kitti_eigen":
        m[int(0.3324324 * h):int(0.91351351 * h), int(0.0359477 * w):int(0.96405229 * w)] = True
    else:
        raise ValueError("protocol must be one of %s" % (PROTOCOLS,))
    return m


def valid_pairs(pred, gt, protocol="range", min_depth=1e-3, max_depth=10.0):
    """(prediction, ground truth) in float64 at gt's valid pixels, the prediction upsampled to gt
    (bilinear) first; None where no pixel is valid. pred: H' x W' (any size), gt: H x W metres."""
    pred = pred.double()
    gt = gt.double()
    if pred.shape != gt.shape:
        pred = F.interpolate(pred[None, None], size=gt.shape, mode="bilinear", align_corners=False)[0, 0]
    valid = (gt > min_depth) & (gt < max_depth) & torch.isfinite(gt) & crop_mask(*gt.shape, protocol, gt.device)
    if not bool(valid.any()):
        return None
    return pred[valid], gt[valid]


def image_metrics(pred, gt, protocol="range", min_depth=1e-3, max_depth=10.0):
    """pred: H' x W' (any size), gt: H x W metres (0 = invalid). Returns a dict or None (no valid)."""
    pairs = valid_pairs(pred, gt, protocol, min_depth, max_depth)
    if pairs is None:
        return None
    d, g = pairs
    d = torch.nan_to_num(d, nan=min_depth).clamp(min_depth, max_depth)
    ratio = torch.maximum(d / g, g / d)
    e = torch.log(d) - torch.log(g)
    return {
        "d1": float((ratio < 1.25).double().mean()),
        "d2": float((ratio < 1.25 ** 2).double().mean()),
        "d3": float((ratio < 1.25 ** 3).double().mean()),
        "abs_rel": float(((d - g).abs() / g).mean()),
        "sq_rel": float(((d - g) ** 2 / g).mean()),
        "rmse": float(((d - g) ** 2).mean().sqrt()),
        "rmse_log": float((e ** 2).mean().sqrt()),
        "log10": float((torch.log10(d) - torch.log10(g)).abs().mean()),
        "silog": float(100.0 * math.sqrt(max(0.0, float((e ** 2).mean() - e.mean() ** 2)))),
    }


class MetricsAccumulator:
    """Sums per-image metrics; ``all_reduce`` merges the ranks of a DDP run."""

    def __init__(self):
        self.sums = torch.zeros(len(NAMES) + 1, dtype=torch.float64)   # last = image count

    def add(self, m):
        if m is None:
            return
        self.sums[:-1] += torch.tensor([m[k] for k in NAMES], dtype=torch.float64)
        self.sums[-1] += 1

    def all_reduce(self):
        import torch.distributed as dist
        if dist.is_available() and dist.is_initialized():
            dist.all_reduce(self.sums)

    @property
    def count(self):
        return int(self.sums[-1])

    def result(self):
        n = max(1.0, float(self.sums[-1]))
        out = {k: float(v) / n for k, v in zip(NAMES, self.sums[:-1])}
        out["images"] = self.count
        return out
