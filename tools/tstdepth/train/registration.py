# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
"""What registering a colour image to a depth camera does to the colour image (RegistrationConfig),
added at training time to synthetic frames, whose colour and depth come from one pinhole.

A Kinect v2 frame as SUN RGB-D stores it (the colour image warped into the depth camera's view)
is black, exactly 0, wherever the colour camera saw nothing for a depth pixel:
- bands along the borders: the colour camera's vertical field of view is narrower than the depth
  camera's (top and bottom bands), and it sits beside it (a band on one side); the depth under
  the bands is valid and is evaluated;
- occlusion shadows: background pixels that the colour camera, a baseline away, sees hidden behind
  a nearer object, a strip beside each depth edge as wide as the two depths' disparity difference;
  the depth there is valid too;
- holes where the depth itself is invalid (dark, low-infrared surfaces: no depth, no colour).
The network must then predict the depth under black pixels from their context, and must not let
them disturb the rest. Images are float32 RGB in [0, 1]; depth is float32 metres, 0 = invalid.
"""

import cv2
import numpy as np


class RegistrationConfig:
    """With probability p per frame. band: (lo, hi) height of each of the top and bottom bands, as a
    fraction of the image height, drawn per band; side: the same for the one side band, as a
    fraction of the width; disparity: (lo, hi) focal length x baseline over the image width, in
    metres (the Kinect v2: 365 px x 0.052 m / 512 px = 0.037), so a point at z metres shifts by
    disparity x width / z pixels between the cameras; holes: (lo, hi) fraction of the pixels
    whose depth is made invalid and their colour black, the darkest first."""

    def __init__(self, p=0.5, band=(0.0, 0.08), side=(0.0, 0.04), disparity=(0.02, 0.05), holes=(0.0, 0.03)):
        self.__dict__.update(locals())
        del self.__dict__["self"]


def occlusion_shadows(depth, shift_px):
    """Pixels of a depth map (H, W) that a second camera, displaced along +x so that a point at z
    appears shift_px / z pixels further right, sees hidden behind nearer points (the pixel is
    overtaken by one to its left: x' < x with x' + d(x') > x + d(x)). Invalid depth (0) is treated
    as infinitely far: it occludes nothing. Returns a bool mask."""
    z = depth.astype(np.float64)
    d = np.where(z > 0, shift_px / np.where(z > 0, z, 1.0), 0.0)
    u = np.arange(z.shape[1], dtype=np.float64)[None, :] + d
    reach = np.maximum.accumulate(u, axis=1)  # the furthest any pixel at or left of x lands
    hidden = np.zeros(z.shape, bool)
    hidden[:, 1:] = reach[:, :-1] > u[:, 1:] + 0.5  # more than half a pixel behind
    return hidden


def border_bands(shape, top, bottom, side, side_left, jitter):
    """Mask of black bands: top and bottom rows, columns on one side (left if side_left), each
    band's edge moved by ``jitter`` (H or W integer offsets per column / row) so it is ragged as a
    registered edge is."""
    h, w = shape
    rows = np.arange(h)[:, None]
    cols = np.arange(w)[None, :]
    jc, jr = jitter
    mask = (rows < top + jc[None, :]) & (top > 0)
    mask |= (rows >= h - bottom - jc[None, :]) & (bottom > 0)
    side_edge = side + jr[:, None]
    if side_left:
        mask |= (cols < side_edge) & (side > 0)
    else:
        mask |= (cols >= w - side_edge) & (side > 0)
    return mask


def dark_holes(rgb, fraction, rng):
    """The ``fraction`` of pixels with the highest darkness x smooth noise: blobs, mostly on dark
    surfaces, as a time-of-flight camera loses them. Returns a bool mask."""
    h, w = rgb.shape[:2]
    noise = cv2.GaussianBlur(rng.random((h, w)).astype(np.float32), (0, 0), max(1.0, w / 160.0))
    noise = (noise - noise.min()) / max(float(noise.max() - noise.min()), 1e-6)
    darkness = 1.0 - rgb.mean(axis=2)
    score = darkness * noise
    k = int(round(fraction * h * w))
    if k <= 0:
        return np.zeros((h, w), bool)
    threshold = np.partition(score.ravel(), h * w - k)[h * w - k]
    return score >= threshold


def register(rgb, depth, cfg, rng):
    """Draws one frame's registration (always the same number of draws from rng, applied or not)
    and returns (rgb, depth): rgb black where the colour camera saw nothing, depth invalid where
    the holes are; both unchanged with probability 1 - p."""
    h, w = depth.shape
    u = rng.random(2)
    top, bottom = (np.round(rng.uniform(*cfg.band, 2) * h)).astype(int)
    side = int(round(rng.uniform(*cfg.side) * w))
    disparity = rng.uniform(*cfg.disparity)
    fraction = rng.uniform(*cfg.holes)
    jitter = (rng.integers(-1, 2, w), rng.integers(-1, 2, h))
    hole_rng = np.random.default_rng(rng.integers(0, 2**63))
    if u[0] >= cfg.p:
        return rgb, depth
    camera_right = u[1] < 0.5  # which side the colour camera sits: the shadows and side band follow
    if camera_right:
        shadows = occlusion_shadows(depth, disparity * w)
    else:
        shadows = occlusion_shadows(depth[:, ::-1], disparity * w)[:, ::-1]
    black = shadows | border_bands((h, w), top, bottom, side, not camera_right, jitter)
    holes = dark_holes(rgb, fraction, hole_rng)
    rgb = np.where((black | holes)[..., None], 0.0, rgb).astype(np.float32)
    depth = np.where(holes, 0.0, depth).astype(np.float32)
    return rgb, depth
