#!/usr/bin/env python3
# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
"""Depth statistics of generated RGB-D splits next to the real indoor frames.

Prints, per data set, the histogram of the per-frame median depth and of the per-frame far depth
(the 99th percentile of the valid pixels, so that a few stray pixels do not count), the share of
frames whose far depth is beyond 6 m, and the per-pixel depth histogram, as Markdown tables:

    /usr/bin/python3 tools/depth_stats.py --split v2=DIR [--split v1=DIR2] [--real ../shared/data/real] [--json OUT]
                                          [--sheet OUT.png --sheet-frames 12]

--sheet writes a contact sheet: the real indoor frames first, then the first frames of the first
split, each as colour | depth (turbo colour map, 0-8 m, black = no depth).

DIR holds a tstdepth_synth list.txt ('rgb depth' lines, 16-bit millimetre PNGs). The real frames
are the five indoor frames of ../shared/data/real (NYU x2, TUM, SUN RGB-D x2), decoded as their
README says; they are five frames, not a benchmark.
"""
import argparse
import json
import os
import sys

import numpy as np

BINS = [0, 1, 2, 3, 4, 5, 6, 7, 8, 10, 1e9]
BIN_NAMES = ["0-1", "1-2", "2-3", "3-4", "4-5", "5-6", "6-7", "7-8", "8-10", ">10"]
FAR_M = 6.0


def _cv2():
    import cv2  # Debian's python3-opencv
    return cv2


def read_u16(path):
    img = _cv2().imread(path, -1)  # IMREAD_UNCHANGED
    if img is None or img.dtype != np.uint16 or img.ndim != 2:
        raise ValueError("%s: not a single-channel 16-bit image" % path)
    return img


def _nyu_raw(p):
    d = read_u16(p).byteswap().astype(np.float64)  # stored little-endian against the PGM spec
    return np.where(d < 2047, 351.3 / np.maximum(1092.5 - d, 1e-6), 0.0)


def _sun_open3d(p):
    d = read_u16(p).astype(np.uint32)
    return (((d >> 3) | (d << 13)) & 0xFFFF).astype(np.float64) / 1000.0


# name, colour image, depth file, decoder to metres (0 = invalid): the encodings of the real
# frames' README.
REAL_INDOOR = [
    ("NYU (FastDepth val. frame)", "nyu_fastdepth/rgb.png", "nyu_fastdepth/depth.npy", lambda p: np.load(p).astype(np.float64)),
    ("NYU raw (Open3D)", "open3d_other_formats/NYU_color.ppm", "open3d_other_formats/NYU_depth.pgm", _nyu_raw),
    ("TUM RGB-D (Open3D)", "open3d_other_formats/TUM_color.png", "open3d_other_formats/TUM_depth.png",
     lambda p: read_u16(p).astype(np.float64) / 5000.0),
    ("SUN RGB-D (Open3D)", "open3d_other_formats/SUN_color.jpg", "open3d_other_formats/SUN_depth.png", _sun_open3d),
    ("SUN RGB-D (ESANet)", "sunrgbd_esanet/sample_rgb.png", "sunrgbd_esanet/sample_depth.png",
     lambda p: read_u16(p).astype(np.float64) / 10000.0),
]


def real_indoor_frames(real_dir, with_rgb=False):
    """(name, depth in metres, 0 = invalid[, colour path]) for the real indoor frames under real_dir."""
    out = []
    for name, rgb, depth, decode in REAL_INDOOR:
        p = os.path.join(real_dir, depth)
        if os.path.exists(p):
            out.append((name, decode(p)) + ((os.path.join(real_dir, rgb),) if with_rgb else ()))
    return out


def contact_sheet(path, real_dir, split_dir, frames, tile=(320, 240)):
    cv2 = _cv2()

    def pair(rgb_path, depth_m):
        rgb = cv2.imread(rgb_path, cv2.IMREAD_COLOR)
        if rgb is None:
            raise ValueError("cannot read %s" % rgb_path)
        d8 = np.clip(depth_m / 8.0 * 255.0, 0, 255).astype(np.uint8)
        dc = cv2.applyColorMap(d8, cv2.COLORMAP_TURBO)
        dc[depth_m <= 1e-3] = 0
        return np.hstack([cv2.resize(rgb, tile, interpolation=cv2.INTER_AREA),
                          cv2.resize(dc, tile, interpolation=cv2.INTER_NEAREST)])

    tiles = [pair(rgb, d) for _, d, rgb in real_indoor_frames(real_dir, with_rgb=True)]
    n_real = len(tiles)
    with open(os.path.join(split_dir, "list.txt")) as f:
        rows = [line.split() for line in f if line.strip()][:frames]
    tiles += [pair(os.path.join(split_dir, r[0]), read_u16(os.path.join(split_dir, r[1])) / 1000.0) for r in rows]
    if n_real % 2:  # the synthetic frames start on a row of their own
        tiles.insert(n_real, np.zeros_like(tiles[0]))
    if len(tiles) % 2:
        tiles.append(np.zeros_like(tiles[0]))
    sheet = np.vstack([np.hstack(tiles[i:i + 2]) for i in range(0, len(tiles), 2)])
    if not cv2.imwrite(path, sheet):
        raise ValueError("cannot write %s" % path)


def split_frames(folder, limit=None):
    lst = os.path.join(folder, "list.txt")
    if not os.path.exists(lst):
        raise ValueError("%s: no list.txt (a tstdepth_synth output folder is expected)" % folder)
    with open(lst) as f:
        rows = [line.split() for line in f if line.strip()]
    for i, row in enumerate(rows[:limit] if limit else rows):
        if len(row) < 2:
            raise ValueError("%s: line %d is not 'rgb depth'" % (lst, i + 1))
        yield row[1], read_u16(os.path.join(folder, row[1])).astype(np.float64) / 1000.0


def frame_stats(depth, max_depth=10.0):
    v = depth[(depth > 1e-3) & np.isfinite(depth)]
    if v.size == 0:
        return None
    return {"median": float(np.median(v)), "far": float(np.percentile(v, 99)), "max": float(v.max()),
            "valid": float(v.size) / depth.size,
            "pixels": np.histogram(np.minimum(v, 1e8), bins=BINS)[0].astype(np.int64)}


def summarise(frames):
    stats = [s for s in (frame_stats(d) for _, d in frames) if s is not None]
    if not stats:
        raise ValueError("no frame with valid depth")
    med = np.array([s["median"] for s in stats])
    far = np.array([s["far"] for s in stats])
    pix = np.sum([s["pixels"] for s in stats], axis=0)
    return {
        "frames": len(stats),
        "median_of_medians_m": float(np.median(med)),
        "median_hist": (np.histogram(med, bins=BINS)[0] / len(stats)).tolist(),
        "far_hist": (np.histogram(far, bins=BINS)[0] / len(stats)).tolist(),
        "share_far_beyond_6m": float(np.mean(far > FAR_M)),
        "share_max_beyond_6m": float(np.mean(np.array([s["max"] for s in stats]) > FAR_M)),
        "pixel_hist": (pix / max(1, pix.sum())).tolist(),
        "per_frame": [{"median": s["median"], "far": s["far"]} for s in stats],
    }


def table(title, sets, key):
    lines = ["#### " + title, "", "| data | frames | " + " | ".join(BIN_NAMES) + " |",
             "|---|---|" + "---|" * len(BIN_NAMES)]
    for name, s in sets:
        lines.append("| %s | %d | %s |" % (name, s["frames"], " | ".join("%.0f%%" % (100 * x) for x in s[key])))
    return "\n".join(lines) + "\n"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--split", action="append", default=[], metavar="NAME=DIR", help="a tstdepth_synth output folder")
    ap.add_argument("--real", default=os.path.join(os.path.dirname(__file__), "..", "..", "shared", "data", "real"),
                    help="the real frames' folder (../shared/data/real)")
    ap.add_argument("--limit", type=int, help="at most this many frames per split")
    ap.add_argument("--json", help="also write the numbers here")
    ap.add_argument("--sheet", help="write a contact sheet (real frames, then the first split's frames) here")
    ap.add_argument("--sheet-frames", type=int, default=12)
    a = ap.parse_args(argv)
    sets = []
    try:
        for spec in a.split:
            if "=" not in spec:
                raise ValueError("--split wants NAME=DIR, got %r" % spec)
            name, folder = spec.split("=", 1)
            sets.append((name, summarise(list(split_frames(folder, a.limit)))))
        real = real_indoor_frames(a.real)
        if real:
            sets.append(("real indoor (%d frames)" % len(real), summarise(real)))
        else:
            print("depth_stats: no real frames under %s" % a.real, file=sys.stderr)
    except (ValueError, OSError) as e:
        print("depth_stats: error: %s" % e, file=sys.stderr)
        return 2
    if not sets:
        print("depth_stats: nothing to do: give --split NAME=DIR and/or --real DIR", file=sys.stderr)
        return 2
    print("| data | frames | median of per-frame medians (m) | frames seeing beyond 6 m (99th pct.) | (max) |")
    print("|---|---|---|---|---|")
    for name, s in sets:
        print("| %s | %d | %.2f | %.0f%% | %.0f%% |" % (name, s["frames"], s["median_of_medians_m"],
                                                     100 * s["share_far_beyond_6m"], 100 * s["share_max_beyond_6m"]))
    print()
    print(table("Per-frame median depth (share of frames per bin, metres)", sets, "median_hist"))
    print(table("Per-frame far depth: 99th percentile (share of frames per bin, metres)", sets, "far_hist"))
    print(table("All pixels (share of valid pixels per bin, metres)", sets, "pixel_hist"))
    if real:
        print("Real frames, one by one (median / 99th percentile, m): " +
              "; ".join("%s %.2f / %.2f" % (n, s["median"], s["far"])
                        for (n, _), s in zip(real, sets[-1][1]["per_frame"])))
    if a.sheet:
        if not a.split:
            print("depth_stats: --sheet needs a --split", file=sys.stderr)
            return 2
        try:
            contact_sheet(a.sheet, a.real, a.split[0].split("=", 1)[1], a.sheet_frames)
        except (ValueError, OSError) as e:
            print("depth_stats: error: %s" % e, file=sys.stderr)
            return 2
    if a.json:
        with open(a.json, "w") as f:
            json.dump({name: s for name, s in sets}, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
