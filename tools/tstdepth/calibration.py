# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
"""Pixel-scale calibration of a trained TST (its output_gain / width_exponent buffers).

A monocular network judges distance by apparent size, so the same field of view at another pixel
scale comes out at another metric scale (doc/training.md §10: the bundled TST's median gt / pred
was 0.88 at 240x320 and 1.09 at 480x640 on the synthetic validation frames). The calibration
measures, at each network input size, the mean over frames of log(median(gt / pred)) and fits
log scale = log(gain) + exponent * log(W / W_ref) through those points (least squares; one size
gives the gain alone). The fit lives in the model, so every export carries it.

Fit it on training frames: the validation split chooses models and the test split reports them.
"""

import math

import numpy as np
import torch

from .model import CALIBRATION_DEFAULTS
from .train.augment import EvalTransform
from .train.datasets import FrameDataset
from .train.metrics import valid_pairs


def frame_log_scale(pred, gt, min_depth=1e-3, max_depth=10.0):
    """log(median(gt / pred)) over gt's valid pixels where pred > 0 (pred upsampled to gt
    bilinearly, as the metrics do), or None."""
    pairs = valid_pairs(pred, gt, "range", min_depth, max_depth)
    if pairs is None:
        return None
    p, g = pairs
    positive = p > 0
    if not bool(positive.any()):
        return None
    return float(torch.log(g[positive] / p[positive]).median())


def measure_log_scales(model, source, size, min_depth=1e-3, max_depth=10.0):
    """Per-frame log median scales of ``model`` on ``source`` (a ListDataset-like) at input ``size``."""
    data = FrameDataset(source, EvalTransform(size))
    out = []
    model.eval()
    with torch.no_grad():
        for i in range(len(data)):
            x, gt, _ = data[i]
            s = frame_log_scale(model(x[None])[0, 0], gt[0], min_depth, max_depth)
            if s is not None:
                out.append(s)
    if not out:
        raise ValueError("no frame has valid depth in (%g, %g) m: nothing to calibrate on" % (min_depth, max_depth))
    return np.array(out)


def fit(widths, mean_log_scales, reference_width):
    """(gain, exponent) of log s = log(gain) + exponent * log(W / reference_width), least squares."""
    widths = np.asarray(widths, dtype=np.float64)
    m = np.asarray(mean_log_scales, dtype=np.float64)
    if widths.shape != m.shape or widths.size == 0:
        raise ValueError("one mean log scale per width is needed")
    u = np.log(widths / float(reference_width))
    if np.unique(widths).size == 1:
        return math.exp(float(m.mean())), 0.0
    a = np.stack([np.ones_like(u), u], axis=1)
    (log_gain, exponent), *_ = np.linalg.lstsq(a, m, rcond=None)
    return math.exp(float(log_gain)), float(exponent)


def reset(model):
    """The identity calibration (the network's own output)."""
    for name, value in CALIBRATION_DEFAULTS.items():
        getattr(model, name).fill_(value)
    return model


def calibrate(model, source, sizes, min_depth=1e-3, max_depth=10.0, log=None):
    """Fits and sets ``model``'s calibration from ``source`` at each (H, W) of ``sizes``.

    Returns {"gain", "exponent", "by_size": {"HxW": {"before": mean log scale, "after": ...,
    "std": ..., "frames": n}}}; "after" is re-measured with the fitted calibration."""
    if not sizes:
        raise ValueError("give at least one input size")
    reset(model)
    before = {tuple(s): measure_log_scales(model, source, s, min_depth, max_depth) for s in sizes}
    gain, exponent = fit([s[1] for s in sizes], [before[tuple(s)].mean() for s in sizes],
                         float(model.scale_reference_width))
    if not (abs(exponent) <= 4.0 and 1e-3 < gain < 1e3):
        raise ValueError("the fitted calibration (gain %g, exponent %g) is out of range: is the depth "
                         "in metres and the list the model's kind of scene?" % (gain, exponent))
    model.output_gain.fill_(gain)
    model.width_exponent.fill_(exponent)
    report = {"gain": gain, "exponent": exponent, "by_size": {}}
    for s in sizes:
        after = measure_log_scales(model, source, s, min_depth, max_depth)
        b = before[tuple(s)]
        report["by_size"]["%dx%d" % tuple(s)] = {"before": float(b.mean()), "after": float(after.mean()),
                                                 "std": float(b.std()), "frames": int(b.size)}
        if log:
            log("%dx%d: mean log(gt / pred) %+.4f -> %+.4f (std %.4f over %d frames)"
                % (s[0], s[1], b.mean(), after.mean(), b.std(), b.size))
    return report
