# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
"""Training augmentations (TST paper §IV-A: h-flip, brightness, contrast, gamma, hue, saturation,
value, each with p 0.5; vertical CutDepth with p 0.25), random crops and resizing, per-batch
scales, and optional camera effects for synthetic frames (white balance, noise, blur, vignetting,
JPEG; Sim2RealConfig), random convolutions of their texture (RandConvConfig) and the black pixels
of a colour image registered to a depth camera (registration.RegistrationConfig).

Geometric operations act on the image and the depth identically; photometric ones act on the
image only, pixel by pixel. Every random draw comes from the ``rng`` (numpy Generator) passed in.
Images are float32 RGB in [0, 1] after ``to_float``; depth is float32 metres, 0 = invalid.
See doc/training.md for the ranges and why they were chosen.
"""

import cv2
import numpy as np

from .registration import register


def to_float(rgb):
    if rgb.dtype == np.uint8:
        return rgb.astype(np.float32) / 255.0
    return rgb.astype(np.float32)


def resize_image(rgb, size):
    """Float RGB to ``size`` (H, W) as the C++ estimator does: INTER_AREA when shrinking, else
    INTER_LINEAR (modules/tstdepth/src/image_preprocessing.cpp)."""
    h, w = size
    if rgb.shape[:2] == (h, w):
        return rgb
    shrinking = w < rgb.shape[1] or h < rgb.shape[0]
    return cv2.resize(to_float(rgb), (w, h), interpolation=cv2.INTER_AREA if shrinking else cv2.INTER_LINEAR)


def resize_depth(depth, size):
    """Nearest neighbour with pixel-centre sampling (source index floor((i + 0.5) * src / dst)):
    never mixes valid and invalid pixels or depths across an edge, works for sparse KITTI depth."""
    h, w = size
    sh, sw = depth.shape
    if (sh, sw) == (h, w):
        return depth
    rows = np.minimum(((np.arange(h) + 0.5) * sh / h).astype(np.int64), sh - 1)
    cols = np.minimum(((np.arange(w) + 0.5) * sw / w).astype(np.int64), sw - 1)
    return np.ascontiguousarray(depth[rows[:, None], cols[None, :]])


def random_crop(rgb, depth, size, rng):
    h, w = size
    H, W = depth.shape
    if h > H or w > W:
        raise ValueError("crop %dx%d larger than the frame %dx%d" % (h, w, H, W))
    y = int(rng.integers(0, H - h + 1))
    x = int(rng.integers(0, W - w + 1))
    return rgb[y:y + h, x:x + w], depth[y:y + h, x:x + w]


def hflip(rgb, depth):
    return np.ascontiguousarray(rgb[:, ::-1]), np.ascontiguousarray(depth[:, ::-1])


def cut_depth(rgb, depth, rng, max_depth, p_width=0.75):
    """Vertical CutDepth (GLPDepth): a full-height strip of columns [l, l + w) of the image is
    replaced by the depth map shown as grey depth / max_depth (invalid = 0 = black).
    l = int(a W), w = max(int((W - a W) b p_width), 1), a, b ~ U[0, 1)."""
    H, W = depth.shape
    a, b = rng.random(), rng.random()
    l = int(a * W)
    w = int(max((W - a * W) * b * p_width, 1))
    out = to_float(rgb).copy()
    strip = np.clip(depth[:, l:l + w] / float(max_depth), 0.0, 1.0)
    out[:, l:l + w, :] = strip[:, :, None]
    return out


def brightness(rgb, delta):
    """Additive brightness: rgb + delta (delta in units of the full range)."""
    return rgb + delta


def contrast(rgb, factor):
    """Contrast around the image's mean grey level."""
    mean = float(rgb.mean())
    return (rgb - mean) * factor + mean


def gamma(rgb, g):
    return np.power(np.clip(rgb, 0.0, 1.0), g)


def _hsv_shift(rgb, dh=0.0, ds=0.0, dv=0.0):
    hsv = cv2.cvtColor(np.clip(rgb, 0.0, 1.0).astype(np.float32), cv2.COLOR_RGB2HSV)  # H in [0, 360)
    if dh:
        hsv[..., 0] = np.mod(hsv[..., 0] + dh, 360.0)
    if ds:
        hsv[..., 1] = np.clip(hsv[..., 1] + ds, 0.0, 1.0)
    if dv:
        hsv[..., 2] = np.clip(hsv[..., 2] + dv, 0.0, 1.0)
    return cv2.cvtColor(hsv, cv2.COLOR_HSV2RGB)


def hue(rgb, degrees):
    return _hsv_shift(rgb, dh=degrees)


def saturation(rgb, delta):
    return _hsv_shift(rgb, ds=delta)


def value(rgb, delta):
    return _hsv_shift(rgb, dv=delta)


def srgb_to_linear(rgb):
    x = np.clip(rgb, 0.0, 1.0)
    return np.where(x <= 0.04045, x / 12.92, np.power((x + 0.055) / 1.055, 2.4)).astype(np.float32)


def linear_to_srgb(lin):
    x = np.clip(lin, 0.0, 1.0)
    return np.where(x <= 0.0031308, x * 12.92, 1.055 * np.power(x, 1.0 / 2.4) - 0.055).astype(np.float32)


def exposure(rgb, stops):
    """Another exposure of the same scene: the light scaled by 2^stops before the sRGB encoding
    (not after it, as the brightness operation does: shadows fall faster than highlights). What was
    clipped white stays clipped when darkening; that is the frame's own overexposure."""
    return linear_to_srgb(srgb_to_linear(rgb) * np.float32(2.0 ** stops))


def white_balance(rgb, gains):
    """Per-channel gains (a camera's white balance under another light), mean gain 1."""
    g = np.asarray(gains, dtype=np.float32)
    return rgb * (g / g.mean())[None, None, :]


def sensor_noise(rgb, sigma, rng):
    """Gaussian noise whose deviation grows with the signal (shot-like): sigma * sqrt(0.25 + rgb)."""
    n = rng.standard_normal(rgb.shape).astype(np.float32)
    return rgb + n * (sigma * np.sqrt(0.25 + np.clip(rgb, 0.0, 1.0)))


def blur(rgb, sigma):
    return cv2.GaussianBlur(rgb, (0, 0), sigma, sigma, borderType=cv2.BORDER_REPLICATE)


def vignette(rgb, strength):
    """Darkens towards the corners: 1 - strength * r^2, r = 1 at the corners."""
    h, w = rgb.shape[:2]
    y, x = np.mgrid[0:h, 0:w].astype(np.float32)
    r2 = ((x - (w - 1) / 2) ** 2 + (y - (h - 1) / 2) ** 2) / (((w - 1) / 2) ** 2 + ((h - 1) / 2) ** 2)
    return rgb * (1.0 - strength * r2)[:, :, None]


def jpeg(rgb, quality):
    """Re-compresses the image as an 8-bit JPEG of this quality (its blocking and ringing)."""
    u8 = (np.clip(rgb, 0.0, 1.0) * 255.0 + 0.5).astype(np.uint8)
    ok, buf = cv2.imencode(".jpg", cv2.cvtColor(u8, cv2.COLOR_RGB2BGR), [cv2.IMWRITE_JPEG_QUALITY, int(quality)])
    if not ok:
        raise RuntimeError("JPEG encoding failed")
    return cv2.cvtColor(cv2.imdecode(buf, cv2.IMREAD_COLOR), cv2.COLOR_BGR2RGB).astype(np.float32) / 255.0


def random_convolution(rgb, kernel):
    """Each output channel o is sum over input channels i of rgb[..., i] correlated with kernel[o, i]
    (kernel: 3 x 3 x k x k, k odd; borders reflected without repeating the edge pixel)."""
    out = np.zeros_like(rgb, dtype=np.float32)
    for o in range(3):
        for i in range(3):
            out[..., o] += cv2.filter2D(rgb[..., i], cv2.CV_32F, kernel[o, i].astype(np.float32),
                                        borderType=cv2.BORDER_REFLECT_101)
    return out


def random_convolution_mix(rgb, kernel, alpha):
    """RandConv (Xu et al., ICLR 2021): the image through a random convolution, each channel shifted
    and scaled back to the input channel's mean and deviation (so the brightness and contrast stay
    a photo's), blended with the input as alpha * rgb + (1 - alpha) * that. Shapes and edges stay
    where they are; local texture and the colour mapping change."""
    conv = random_convolution(rgb, kernel)
    mean, std = rgb.mean(axis=(0, 1)), rgb.std(axis=(0, 1))
    cmean, cstd = conv.mean(axis=(0, 1)), conv.std(axis=(0, 1))
    gain = np.where(cstd > 1e-6, std / np.maximum(cstd, 1e-6), 0.0).astype(np.float32)
    matched = (conv - cmean) * gain + mean
    return alpha * rgb + (1.0 - alpha) * matched


class RandConvConfig:
    """Random convolutions of the frames' texture at training time (doc/training.md, sim-to-real):
    with probability p, a kernel size drawn from kernel_sizes, weights N(0, 1 / (3 k^2)) (variance
    1 / fan-in: the output varies about as much as the input), the blend weight alpha ~ U(mix)."""

    def __init__(self, p=0.5, kernel_sizes=(1, 3, 5, 7), mix=(0.0, 1.0)):
        self.__dict__.update(locals())
        del self.__dict__["self"]


class Sim2RealConfig:
    """Camera effects added at training time to synthetic frames (doc/training.md, sim-to-real),
    each with its own probability: white balance (gains 1 +- wb), sensor noise (sigma in
    noise), blur (sigma in blur), vignetting (strength in vignette), JPEG (quality in jpeg)."""

    def __init__(self, p_wb=0.5, p_noise=0.4, p_blur=0.3, p_vignette=0.3, p_jpeg=0.4, wb=0.15,
                 noise=(0.005, 0.03), blur=(0.3, 1.2), vignette=(0.1, 0.4), jpeg=(35, 90), exposure=None):
        """exposure: (lo, hi) stops, drawn uniformly for every frame and applied first (the
        exposure is the camera's, before its white balance and noise), or None (no draw)."""
        self.__dict__.update(locals())
        del self.__dict__["self"]


class AugmentConfig:
    """Probabilities and ranges. Ranges follow the albumentations defaults GLPDepth trains with
    (RandomBrightnessContrast 0.2 / 0.2, RandomGamma 80..120, HueSaturationValue 20 / 30 / 20 on
    OpenCV's 8-bit HSV scale, i.e. hue +-40 degrees, saturation +-30/255, value +-20/255)."""

    def __init__(self, p_flip=0.5, p_brightness=0.5, p_contrast=0.5, p_gamma=0.5, p_hue=0.5,
                 p_saturation=0.5, p_value=0.5, p_cutdepth=0.25, brightness=0.2, contrast=0.2,
                 gamma=(0.8, 1.2), hue=40.0, saturation=30.0 / 255, value=20.0 / 255, cutdepth_width=0.75):
        self.__dict__.update(locals())
        del self.__dict__["self"]

    @classmethod
    def none(cls):
        return cls(p_flip=0, p_brightness=0, p_contrast=0, p_gamma=0, p_hue=0, p_saturation=0, p_value=0,
                   p_cutdepth=0)


class TrainTransform:
    """resize (optional, whole frame) -> random crop (optional) -> h-flip -> CutDepth ->
    brightness -> contrast -> gamma -> hue -> saturation -> value -> resize to train_size (optional).
    Returns float32 RGB in [0, 1] and float32 depth (metres)."""

    def __init__(self, max_depth, crop=None, resize=None, train_size=None, config=None, scales=None, sim2real=None,
                 rand_conv=None, registration=None):
        """scales: [(resize, crop), ...] for multi-scale training: the caller picks one per batch
        (``scale`` of __call__) and it replaces resize / crop; train_size must then be None.
        sim2real: a Sim2RealConfig, or None for the paper's augmentations only.
        rand_conv: a RandConvConfig (applied after the colour operations, before the camera
        effects: it changes the scene's look, the camera then sees it), or None.
        registration: a registration.RegistrationConfig (applied last, to the clipped image: the
        black pixels of a registered colour image are exactly 0, whatever the camera did), or None."""
        self.max_depth = float(max_depth)
        self.crop, self.resize, self.train_size = crop, resize, train_size
        self.scales = list(scales) if scales else None
        if self.scales and train_size:
            raise ValueError("multi-scale training resizes whole frames: give no train_size")
        self.cfg = config or AugmentConfig()
        self.sim2real = sim2real
        self.rand_conv = rand_conv
        self.registration = registration

    def __call__(self, rgb, depth, rng, scale=0):
        c = self.cfg
        # Draw every random number in a fixed order whatever is applied (stable streams).
        u = rng.random(8)
        resize, crop = self.scales[scale] if self.scales else (self.resize, self.crop)
        if resize:
            rgb, depth = resize_image(rgb, resize), resize_depth(depth, resize)
        if crop:
            rgb, depth = random_crop(rgb, depth, crop, rng)
        rgb = to_float(rgb)
        if u[0] < c.p_flip:
            rgb, depth = hflip(rgb, depth)
        if u[1] < c.p_cutdepth:
            rgb = cut_depth(rgb, depth, rng, self.max_depth, c.cutdepth_width)
        if u[2] < c.p_brightness:
            rgb = brightness(rgb, rng.uniform(-c.brightness, c.brightness))
        if u[3] < c.p_contrast:
            rgb = contrast(rgb, rng.uniform(1 - c.contrast, 1 + c.contrast))
        if u[4] < c.p_gamma:
            rgb = gamma(rgb, rng.uniform(*c.gamma))
        if u[5] < c.p_hue:
            rgb = hue(rgb, rng.uniform(-c.hue, c.hue))
        if u[6] < c.p_saturation:
            rgb = saturation(rgb, rng.uniform(-c.saturation, c.saturation))
        if u[7] < c.p_value:
            rgb = value(rgb, rng.uniform(-c.value, c.value))
        if self.rand_conv is not None:
            rgb = self._random_convolution(rgb, rng)
        if self.sim2real is not None:
            rgb = self._camera_effects(rgb, rng)
        rgb = np.clip(rgb, 0.0, 1.0)
        if self.registration is not None:
            rgb, depth = register(rgb, depth, self.registration, rng)
        if self.train_size:
            rgb, depth = resize_image(rgb, self.train_size), resize_depth(depth, self.train_size)
        return np.ascontiguousarray(rgb, dtype=np.float32), np.ascontiguousarray(depth, dtype=np.float32)

    def _random_convolution(self, rgb, rng):
        r = self.rand_conv
        u = rng.random()  # drawn whether or not it applies: the camera effects' stream stays put
        k = int(rng.choice(r.kernel_sizes))
        kernel = rng.normal(0.0, 1.0 / np.sqrt(3.0 * k * k), (3, 3, k, k))
        alpha = rng.uniform(*r.mix)
        if u >= r.p:
            return rgb
        return random_convolution_mix(np.clip(rgb, 0.0, 1.0), kernel, alpha)

    def _camera_effects(self, rgb, rng):
        s = self.sim2real
        v = rng.random(5)
        if s.exposure is not None:
            rgb = exposure(rgb, rng.uniform(*s.exposure))
        if v[0] < s.p_wb:
            rgb = white_balance(rgb, 1.0 + rng.uniform(-s.wb, s.wb, 3))
        if v[1] < s.p_vignette:
            rgb = vignette(rgb, rng.uniform(*s.vignette))
        if v[2] < s.p_blur:
            rgb = blur(rgb, rng.uniform(*s.blur))
        if v[3] < s.p_noise:
            rgb = sensor_noise(rgb, rng.uniform(*s.noise), rng)
        if v[4] < s.p_jpeg:
            rgb = jpeg(rgb, int(rng.integers(s.jpeg[0], s.jpeg[1] + 1)))
        return rgb


class EvalTransform:
    """Validation: the image is resized to ``size`` (the network input; None keeps the frame's
    size), the depth stays at its own resolution: the prediction is upsampled to it, as the
    evaluation protocol does (doc/evaluation.md)."""

    def __init__(self, size=None):
        self.size = size

    def __call__(self, rgb, depth, rng=None):
        rgb = to_float(rgb)
        if self.size:
            rgb = resize_image(rgb, self.size)
        return np.ascontiguousarray(rgb, dtype=np.float32), np.ascontiguousarray(depth, dtype=np.float32)
