# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
"""Training / validation datasets: BTS-style lists (synthetic, NYU, KITTI) and the NYU labeled .mat.

Every dataset yields ``(rgb, depth)``: ``rgb`` H x W x 3 uint8 in RGB order, ``depth`` H x W float32
metres with 0 = no measurement. ``FrameDataset`` wraps one of them with a transform and turns the
result into tensors; its augmentation randomness comes from ``numpy.random.default_rng`` seeded with
(seed, epoch, index), so a sample is the same whatever worker process loads it and whatever happened
before (exact resume, DDP).
"""

import os

import cv2
import numpy as np
import torch

# metres = stored value / DEPTH_SCALES[encoding]
DEPTH_SCALES = {"mm": 1000.0, "kitti": 256.0}

# Per-dataset defaults (see doc/training.md). crop/resize/train_size are HxW or None; camera: whose
# focal lengths the exported model records (tstdepth.focal_x_per_width / _y_per_height).
PRESETS = {
    # tstdepth_synth output: 480x640 NYU-like frames, dense millimetre depth
    "synth": dict(depth_encoding="mm", max_depth=10.0, crop=(448, 576), resize=None, train_size=None,
                  eval_protocol="range", camera="nyu"),
    # NYU Depth V2, BTS / GLPDepth sync layout (480x640, millimetres)
    "nyu": dict(depth_encoding="mm", max_depth=10.0, crop=(448, 576), resize=None, train_size=None,
                eval_protocol="nyu", camera="nyu"),
    # KITTI Eigen split, BTS layout (depth PNG / 256): resized to 384x1280 as in the paper; also the
    # synthetic street frames (tstdepth_synth --world=street), which use KITTI's camera
    "kitti": dict(depth_encoding="kitti", max_depth=80.0, crop=None, resize=(384, 1280), train_size=None,
                  eval_protocol="kitti_eigen", camera="kitti"),
}


def read_rgb(path):
    img = cv2.imread(path, cv2.IMREAD_COLOR)
    if img is None:
        raise IOError("cannot read image %s" % path)
    return cv2.cvtColor(img, cv2.COLOR_BGR2RGB)


def read_depth(path, encoding):
    d = cv2.imread(path, cv2.IMREAD_UNCHANGED)
    if d is None:
        raise IOError("cannot read depth %s" % path)
    if d.ndim == 3:
        d = d[:, :, 0]
    if d.dtype != np.uint16:
        raise IOError("depth %s is %s, expected a 16-bit PNG" % (path, d.dtype))
    return (d.astype(np.float64) / DEPTH_SCALES[encoding]).astype(np.float32)


def _resolve(path, root):
    """BTS lists write '/scene/rgb_00001.jpg' meaning root + path; plain relative paths are
    relative to root as well; an absolute path is kept only without a root."""
    if root is None:
        return path
    if os.path.isabs(path) and os.path.exists(path) and not os.path.exists(os.path.join(root, path.lstrip("/"))):
        return path
    return os.path.join(root, path.lstrip("/"))


class ListDataset:
    """``rgb_path depth_path [extra columns]`` per line (BTS, GLPDepth, tstdepth_synth).

    Paths are relative to ``data_root`` (RGB) and ``gt_root`` (depth); both default to the list's
    folder. A depth path ``None`` (KITTI frames without ground truth in BTS's Eigen lists) skips the
    line; '#' comments and blank lines are ignored; the focal-length column is ignored."""

    def __init__(self, list_path, data_root=None, gt_root=None, depth_encoding="mm", check_files=True):
        if depth_encoding not in DEPTH_SCALES:
            raise ValueError("depth_encoding must be one of %s" % sorted(DEPTH_SCALES))
        base = os.path.dirname(os.path.abspath(list_path))
        data_root = base if data_root is None else data_root
        gt_root = data_root if gt_root is None else gt_root
        self.encoding = depth_encoding
        self.items, self.skipped, missing = [], 0, []
        with open(list_path) as f:
            for lineno, line in enumerate(f, 1):
                line = line.strip()
                if not line or line.startswith("#"):
                    continue
                cols = line.split()
                if len(cols) < 2:
                    raise ValueError("%s:%d: expected 'rgb_path depth_path'" % (list_path, lineno))
                if cols[1] == "None":
                    self.skipped += 1
                    continue
                rgb, depth = _resolve(cols[0], data_root), _resolve(cols[1], gt_root)
                if check_files:
                    for p in (rgb, depth):
                        if not os.path.exists(p):
                            missing.append("%s:%d: %s" % (list_path, lineno, p))
                self.items.append((rgb, depth))
        if missing:
            more = "" if len(missing) <= 10 else "\n... and %d more" % (len(missing) - 10)
            raise IOError("%d missing files:\n%s%s" % (len(missing), "\n".join(missing[:10]), more))
        if not self.items:
            raise ValueError("%s lists no frames" % list_path)

    def __len__(self):
        return len(self.items)

    def __getitem__(self, i):
        rgb_path, depth_path = self.items[i]
        return read_rgb(rgb_path), read_depth(depth_path, self.encoding)


def read_indices(path):
    """1-based frame indices, whitespace / comma / newline separated ('#' comments allowed)."""
    out = []
    with open(path) as f:
        for line in f:
            line = line.split("#", 1)[0].replace(",", " ")
            out += [int(t) for t in line.split()]
    return out


class NyuMatDataset:
    """NYU Depth V2 ``nyu_depth_v2_labeled.mat`` (MATLAB v7.3 / HDF5) through h5py (Debian
    python3-h5py): ``images`` 1449 x 3 x 640 x 480 uint8 and ``depths`` 1449 x 640 x 480 metres
    (the toolbox's filled depth). ``indices``: 1-based frame numbers (e.g. the 654 Eigen test
    frames, NYU's splits.mat ``testNdxs``, as a text file) or None for all 1449."""

    def __init__(self, mat_path, indices=None):
        try:
            import h5py  # noqa: F401
        except ImportError:
            raise ImportError("reading the NYU .mat needs h5py (Debian: apt-get install python3-h5py)")
        self.mat_path = mat_path
        self._file = None
        with self._open() as f:
            n = f["images"].shape[0]
            if f["depths"].shape[0] != n:
                raise ValueError("%s: images and depths disagree in count" % mat_path)
        self.indices = list(range(1, n + 1)) if indices is None else list(indices)
        bad = [i for i in self.indices if not 1 <= i <= n]
        if bad:
            raise ValueError("frame indices out of 1..%d: %s" % (n, bad[:5]))

    def _open(self):
        import h5py
        return h5py.File(self.mat_path, "r")

    def __len__(self):
        return len(self.indices)

    def __getstate__(self):             # the h5py handle is opened per worker process
        s = dict(self.__dict__)
        s["_file"] = None
        return s

    def __getitem__(self, i):
        if self._file is None:
            self._file = self._open()
        k = self.indices[i] - 1
        rgb = np.ascontiguousarray(self._file["images"][k].transpose(2, 1, 0))      # 480 x 640 x 3
        depth = np.ascontiguousarray(self._file["depths"][k].T).astype(np.float32)   # 480 x 640
        depth[~np.isfinite(depth)] = 0
        return rgb, depth


def open_dataset(path, data_root=None, gt_root=None, depth_encoding="mm", indices_file=None):
    """A list file, or a .mat (NYU labeled) with optional 1-based indices file."""
    if path.lower().endswith(".mat"):
        return NyuMatDataset(path, read_indices(indices_file) if indices_file else None)
    if indices_file:
        raise ValueError("--*-indices only applies to a NYU .mat")
    return ListDataset(path, data_root, gt_root, depth_encoding)


def to_tensor(rgb, depth, mean, std):
    """uint8/float RGB H x W x 3 -> normalised 3 x H x W float tensor; depth -> 1 x H x W."""
    x = rgb.astype(np.float32)
    if rgb.dtype == np.uint8:
        x /= 255.0
    x = (x - np.asarray(mean, np.float32)) / np.asarray(std, np.float32)
    return (torch.from_numpy(np.ascontiguousarray(x.transpose(2, 0, 1))),
            torch.from_numpy(np.ascontiguousarray(depth[None].astype(np.float32))))


class FrameDataset(torch.utils.data.Dataset):
    """Applies ``transform(rgb, depth, rng) -> (rgb, depth)`` and normalises.

    ``set_epoch`` must be called before the epoch's DataLoader iterator is created (the workers
    receive a copy of the dataset then)."""

    def __init__(self, source, transform, seed=0, mean=(0.485, 0.456, 0.406), std=(0.229, 0.224, 0.225)):
        self.source, self.transform, self.seed = source, transform, int(seed)
        self.mean, self.std = mean, std
        self.epoch = 0

    def set_epoch(self, epoch):
        self.epoch = int(epoch)

    def __len__(self):
        return len(self.source)

    def __getitem__(self, key):
        """key: an index (uses ``self.epoch``), or (epoch, index) or (epoch, index, scale) from
        trainer.EpochSampler (scale: which of the transform's scales this sample's batch uses)."""
        epoch, i, scale = (tuple(key) + (None,))[:3] if isinstance(key, tuple) else (self.epoch, key, None)
        rgb, depth = self.source[i]
        rng = np.random.default_rng([self.seed, int(epoch), int(i)])
        if scale is None:
            rgb, depth = self.transform(rgb, depth, rng)
        else:
            rgb, depth = self.transform(rgb, depth, rng, scale=int(scale))
        x, d = to_tensor(rgb, depth, self.mean, self.std)
        return x, d, int(i)
