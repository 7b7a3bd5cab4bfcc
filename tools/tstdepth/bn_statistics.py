# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
"""BatchNorm running statistics re-estimated at one input size.

Multi-scale training gives each batch one pixel scale, so every BatchNorm layer trains on that
scale's batch statistics while its running statistics (what the deployed model normalises with)
become the mixture of all scales. Re-estimating them on frames at one size shows how much of a
model's size-dependent error comes from that mismatch (doc/training.md §10).
"""

import copy

import torch

from .train.augment import EvalTransform
from .train.datasets import FrameDataset


def batchnorm_layers(model):
    return [m for m in model.modules() if isinstance(m, torch.nn.modules.batchnorm._BatchNorm)]


def reestimate_bn_statistics(model, source, size, batch_size=8):
    """A copy of ``model`` whose BatchNorm running statistics are the cumulative average over the
    batches of ``source``'s frames resized whole to ``size`` (H, W); everything else as in ``model``."""
    out = copy.deepcopy(model)
    layers = batchnorm_layers(out)
    if not layers:
        raise ValueError("the model has no BatchNorm layer")
    for m in layers:
        m.reset_running_stats()
        m.momentum = None   # cumulative average: every batch counts the same
    data = FrameDataset(source, EvalTransform(size))
    if len(data) == 0:
        raise ValueError("no frames to estimate the statistics on")
    out.train()
    with torch.no_grad():
        for i in range(0, len(data), batch_size):
            out(torch.stack([data[j][0] for j in range(i, min(i + batch_size, len(data)))]))
    return out.eval()
