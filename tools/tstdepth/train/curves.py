# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
"""Training-curve PNG: train loss, validation delta1 and RMSE per epoch (and the lr).

Uses matplotlib when it is installed (Debian python3-matplotlib), else draws with OpenCV."""

import math

import cv2
import numpy as np

PANELS = (("loss", "train loss (SILog)", (200, 80, 30)), ("d1", "val delta1", (40, 150, 40)),
          ("rmse", "val RMSE (m)", (40, 40, 200)), ("lr", "learning rate", (120, 120, 120)))


def _series(history, key):
    xs, ys = [], []
    for h in history:
        v = h.get(key)
        if v is not None and math.isfinite(v):
            xs.append(h["epoch"])
            ys.append(v)
    return xs, ys


def _nice(v):
    if v == 0:
        return "0"
    a = abs(v)
    return "%.2e" % v if a < 1e-2 or a >= 1e4 else ("%.3f" % v if a < 10 else "%.1f" % v)


def _panel_cv(img, x0, y0, w, h, xs, ys, title, color):
    left, right, top, bottom = 70, 15, 30, 35
    cv2.rectangle(img, (x0, y0), (x0 + w - 1, y0 + h - 1), (220, 220, 220), 1)
    cv2.putText(img, title, (x0 + left, y0 + 20), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (0, 0, 0), 1, cv2.LINE_AA)
    px0, py0, pw, ph = x0 + left, y0 + top, w - left - right, h - top - bottom
    cv2.rectangle(img, (px0, py0), (px0 + pw, py0 + ph), (0, 0, 0), 1)
    if not ys:
        cv2.putText(img, "no data", (px0 + 10, py0 + ph // 2), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (128, 128, 128), 1)
        return
    xmin, xmax = min(xs), max(xs)
    ymin, ymax = min(ys), max(ys)
    if xmax == xmin:
        xmin, xmax = xmin - 1, xmax + 1
    if ymax == ymin:
        pad = abs(ymax) * 0.05 + 1e-6
        ymin, ymax = ymin - pad, ymax + pad
    pad = (ymax - ymin) * 0.05
    ymin, ymax = ymin - pad, ymax + pad

    def to_px(x, y):
        return (int(round(px0 + (x - xmin) / (xmax - xmin) * pw)), int(round(py0 + ph - (y - ymin) / (ymax - ymin) * ph)))

    for k in range(5):
        yv = ymin + (ymax - ymin) * k / 4
        _, py = to_px(xmin, yv)
        cv2.line(img, (px0, py), (px0 + pw, py), (235, 235, 235), 1)
        cv2.putText(img, _nice(yv), (x0 + 5, py + 4), cv2.FONT_HERSHEY_SIMPLEX, 0.35, (60, 60, 60), 1, cv2.LINE_AA)
    for k in range(5):
        xv = xmin + (xmax - xmin) * k / 4
        px, _ = to_px(xv, ymin)
        cv2.putText(img, "%g" % round(xv, 1), (px - 8, py0 + ph + 15), cv2.FONT_HERSHEY_SIMPLEX, 0.35,
                    (60, 60, 60), 1, cv2.LINE_AA)
    cv2.putText(img, "epoch", (px0 + pw // 2 - 20, py0 + ph + 30), cv2.FONT_HERSHEY_SIMPLEX, 0.4, (0, 0, 0), 1)
    cv2.rectangle(img, (px0, py0), (px0 + pw, py0 + ph), (0, 0, 0), 1)
    pts = np.array([to_px(x, y) for x, y in zip(xs, ys)], np.int32)
    if len(pts) > 1:
        cv2.polylines(img, [pts], False, color, 2, cv2.LINE_AA)
    for p in pts:
        cv2.circle(img, tuple(int(v) for v in p), 3, color, -1, cv2.LINE_AA)


def plot_cv(history, path):
    w, h = 480, 300
    img = np.full((2 * h, 2 * w, 3), 255, np.uint8)
    for k, (key, title, color) in enumerate(PANELS):
        xs, ys = _series(history, key)
        _panel_cv(img, (k % 2) * w, (k // 2) * h, w, h, xs, ys, title, color)
    if not cv2.imwrite(path, img):
        raise IOError("cannot write %s" % path)


def plot_matplotlib(history, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(2, 2, figsize=(9.6, 6.0))
    for ax, (key, title, color) in zip(axes.ravel(), PANELS):
        xs, ys = _series(history, key)
        ax.plot(xs, ys, "o-", color=tuple(c / 255.0 for c in color[::-1]), markersize=3)
        ax.set_title(title)
        ax.set_xlabel("epoch")
        ax.grid(True, alpha=0.3)
        if key == "lr" and ys and min(ys) > 0:
            ax.set_yscale("log")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def plot_curves(history, path):
    """Returns the backend used ("matplotlib" or "opencv")."""
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        plot_cv(history, path)
        return "opencv"
    try:
        plot_matplotlib(history, path)
        return "matplotlib"
    except Exception:            # a broken matplotlib installation must not stop a training run
        plot_cv(history, path)
        return "opencv"
