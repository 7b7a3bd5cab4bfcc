#!/usr/bin/python3
# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
"""Independent reference numbers for cv::tstdepth's evaluation and dataset-reader tests.

Run with Debian's interpreter (it has NumPy):  /usr/bin/python3 tools/eval_reference.py [--write]

--write (re)creates test/data/eval/ from ../shared/data/real/ (copies and a subsampled KITTI scan).
It then prints the values that modules/tstdepth/test/test_evaluation*.cpp and test_datasets*.cpp
pin. Everything here is plain NumPy written from the protocol's definition (doc/evaluation.md):
the BTS compute_errors() formulas, numpy.median, a hand-written half-pixel bilinear upsampling,
and the Monodepth generate_depth_map projection. OpenCV (cv2) is used only to decode PNG files.
"""
import os
import shutil
import sys

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
REAL = os.path.join(os.path.dirname(ROOT), "shared", "data", "real")
OUT = os.path.join(ROOT, "test", "data", "eval")


def metrics(pred, gt, valid, dmin, dmax, median_scaling=False):
    g = gt[valid].astype(np.float64)
    d = pred[valid].astype(np.float64)
    scale = 1.0
    if median_scaling:
        scale = np.median(g) / np.median(d)
        d = d * scale
    d = np.clip(d, dmin, dmax)
    thresh = np.maximum(g / d, d / g)
    e = np.log(d) - np.log(g)
    return dict(delta1=(thresh < 1.25).mean(), delta2=(thresh < 1.25 ** 2).mean(),
                delta3=(thresh < 1.25 ** 3).mean(), absRel=np.mean(np.abs(d - g) / g),
                sqRel=np.mean((d - g) ** 2 / g), rmse=np.sqrt(np.mean((d - g) ** 2)),
                rmseLog=np.sqrt(np.mean(e ** 2)), log10=np.mean(np.abs(np.log10(d) - np.log10(g))),
                silog=np.sqrt(np.mean(e ** 2) - np.mean(e) ** 2) * 100, validPixels=int(valid.sum()),
                scale=scale)


def show(title, m):
    print("//", title)
    keys = ["delta1", "delta2", "delta3", "absRel", "sqRel", "rmse", "rmseLog", "log10", "silog"]
    print("{" + ", ".join("%.12g" % m[k] for k in keys) + ", %d, %.12g}" % (m["validPixels"], m["scale"]))


def bilinear_up(src, h, w):
    """Half-pixel-centre bilinear resize with edge clamping (cv::resize INTER_LINEAR's definition)."""
    sh, sw = src.shape
    def axis(n_dst, n_src):
        s = (np.arange(n_dst) + 0.5) * (n_src / n_dst) - 0.5
        s = np.clip(s, 0, n_src - 1)
        i0 = np.floor(s).astype(int)
        i1 = np.minimum(i0 + 1, n_src - 1)
        return i0, i1, s - i0
    y0, y1, fy = axis(h, sh)
    x0, x1, fx = axis(w, sw)
    s = src.astype(np.float64)
    top = s[y0][:, x0] * (1 - fx) + s[y0][:, x1] * fx
    bot = s[y1][:, x0] * (1 - fx) + s[y1][:, x1] * fx
    return top * (1 - fy)[:, None] + bot * fy[:, None]


def nyu_canvas(depth, pred):
    """The 480x640 frame test_evaluation.cpp builds: the 224x224 frame pasted at (row 100, col 200)
    inside the Eigen crop, plus pixels that only a correct crop / cap removes."""
    gt = np.zeros((480, 640), np.float32)
    pr = np.ones((480, 640), np.float32)
    gt[100:324, 200:424] = depth
    pr[100:324, 200:424] = pred
    gt[44, :] = 3.0; pr[44, :] = 1.0        # row 44: just above the crop (rows 45..470)
    gt[471, :] = 3.0                        # row 471: just below
    gt[200, 40] = 3.0                       # col 40: just left of the crop (cols 41..600)
    gt[200, 601] = 3.0                      # col 601: just right
    gt[45, 41] = 2.0; pr[45, 41] = 2.5      # the crop's corners are inside
    gt[470, 600] = 2.0; pr[470, 600] = 1.5
    gt[400, 300:310] = 10.0                 # at the 10 m cap: excluded (gt < 10 strictly)
    gt[401, 300:310] = 9.5; pr[401, 300:310] = 20.0   # pred clamped to 10
    return gt, pr


def nyu_valid(gt):
    v = np.zeros(gt.shape, bool)
    v[45:471, 41:601] = True
    return v & (gt > 1e-3) & (gt < 10)


def crop_fraction(h, w, r0, r1, c0, c1):
    return int(r0 * h), int(r1 * h), int(c0 * w), int(c1 * w)


def kitti_calib(path):
    vals = {}
    for line in open(path):
        if ":" in line:
            k, v = line.split(":", 1)
            try:
                vals[k] = np.array([float(x) for x in v.split()])
            except ValueError:
                pass
    return vals


def project(velo, P, R, T, shape):
    R4 = np.eye(4); R4[:3, :3] = R
    T4 = np.eye(4); T4[:3, :4] = T
    M = P @ R4 @ T4
    velo = velo[velo[:, 0] >= 0].astype(np.float64).copy()
    velo[:, 3] = 1
    im = (M @ velo.T).T
    im[:, :2] = im[:, :2] / im[:, 2:3]
    im[:, 0] = np.round(im[:, 0]) - 1
    im[:, 1] = np.round(im[:, 1]) - 1
    ok = (im[:, 0] >= 0) & (im[:, 1] >= 0) & (im[:, 0] < shape[1]) & (im[:, 1] < shape[0])
    im = im[ok]
    depth = np.full(shape, np.inf)
    for x, y, z in zip(im[:, 0].astype(int), im[:, 1].astype(int), im[:, 2]):
        depth[y, x] = min(depth[y, x], z)
    depth[np.isinf(depth)] = 0
    depth[depth < 0] = 0
    return depth.astype(np.float32)


def stats(title, m):
    v = m[m > 0].astype(np.float64)
    print("// %s: valid %d of %d (%.4f), min %.9g, max %.9g, mean %.12g" %
          (title, v.size, m.size, v.size / m.size, v.min(), v.max(), v.mean()))


def write_testdata():
    os.makedirs(OUT, exist_ok=True)
    copies = [("nyu_fastdepth/depth.npy", "nyu_fastdepth/depth.npy"),
              ("nyu_fastdepth/pred.npy", "nyu_fastdepth/pred.npy"),
              ("nyu_fastdepth/rgb.png", "nyu_fastdepth/rgb.png"),
              ("open3d_other_formats/NYU_depth.pgm", "open3d/NYU_depth.pgm"),
              ("open3d_other_formats/TUM_depth.png", "open3d/TUM_depth.png"),
              ("open3d_other_formats/SUN_depth.png", "open3d/SUN_depth.png"),
              ("sunrgbd_esanet/sample_depth.png", "sunrgbd_esanet/sample_depth.png"),
              ("kitti_object/calib/000000.txt", "kitti_object/calib/000000.txt")]
    for src, dst in copies:
        os.makedirs(os.path.dirname(os.path.join(OUT, dst)), exist_ok=True)
        shutil.copyfile(os.path.join(REAL, src), os.path.join(OUT, dst))
    # Every 10th point of the scan keeps the test data small; the projection is per point.
    velo = np.fromfile(os.path.join(REAL, "kitti_object/velodyne/000000.bin"), np.float32).reshape(-1, 4)
    os.makedirs(os.path.join(OUT, "kitti_object/velodyne"), exist_ok=True)
    np.ascontiguousarray(velo[::10]).tofile(os.path.join(OUT, "kitti_object/velodyne/000000.bin"))


def write_tiny_layouts():
    """Tiny files in each reader's layout, with values the tests check by hand."""
    import cv2
    lst = os.path.join(OUT, "list")
    for sub in ["rgb/bathroom", "depth/bathroom", "kitti"]:
        os.makedirs(os.path.join(lst, sub), exist_ok=True)
    rgb = np.zeros((6, 8, 3), np.uint8); rgb[..., 2] = 200            # red in BGR
    cv2.imwrite(os.path.join(lst, "rgb/bathroom/rgb_00045.png"), rgb)
    cv2.imwrite(os.path.join(lst, "rgb/rgb_00046.png"), rgb)
    mm = np.full((6, 8), 1500, np.uint16); mm[0, 0] = 0; mm[5, 7] = 65535  # 1.5 m, a hole, 65.535 m
    cv2.imwrite(os.path.join(lst, "depth/bathroom/sync_depth_00045.png"), mm)
    cv2.imwrite(os.path.join(lst, "depth/sync_depth_00046.png"), np.full((6, 8), 2250, np.uint16))
    kitti = np.zeros((6, 8), np.uint16); kitti[3, 4] = 3200                 # 12.5 m, rest no point
    cv2.imwrite(os.path.join(lst, "kitti/depth.png"), kitti)
    open(os.path.join(lst, "kitti/corrupt.png"), "w").write("not a png\n")
    with open(os.path.join(lst, "nyu_list.txt"), "w") as f:
        f.write("# BTS layout: image depth focal\n\nrgb/bathroom/rgb_00045.png depth/bathroom/sync_depth_00045.png 518.8579\n"
                "rgb/rgb_00046.png depth/sync_depth_00046.png\n")
    with open(os.path.join(lst, "kitti_list.txt"), "w") as f:
        f.write("rgb/rgb_00046.png kitti/depth.png 721.5377\nrgb/rgb_00046.png None 721.5377\n")
    with open(os.path.join(lst, "missing_list.txt"), "w") as f:
        f.write("rgb/rgb_00046.png depth/sync_depth_00046.png\nrgb/nothere.png depth/nothere.png\n")
    with open(os.path.join(lst, "corrupt_list.txt"), "w") as f:
        f.write("rgb/rgb_00046.png kitti/corrupt.png\n")
    with open(os.path.join(lst, "one_column_list.txt"), "w") as f:
        f.write("rgb/rgb_00046.png\n")
    # FastDepth's frame as a list entry (.npy image and depth) for tstdepth_eval's smoke run.
    with open(os.path.join(OUT, "nyu_fastdepth/list.txt"), "w") as f:
        f.write("rgb.png depth.npy\n")

    # KITTI raw layout with a made-up calibration: P = [10 0 10 0; 0 10 5 0; 0 0 1 0], R_rect = I,
    # Velodyne (x fwd, y left, z up) -> camera (x right, y down, z fwd), T = 0.
    date = os.path.join(OUT, "kitti_raw/2011_09_26")
    drive = os.path.join(date, "2011_09_26_drive_0001_sync")
    os.makedirs(os.path.join(drive, "velodyne_points/data"), exist_ok=True)
    os.makedirs(os.path.join(drive, "image_02/data"), exist_ok=True)
    with open(os.path.join(date, "calib_cam_to_cam.txt"), "w") as f:
        f.write("calib_time: 09-Jan-2012 13:57:47\ncorner_dist: 9.950000e-02\n"
                "R_rect_00: 1 0 0 0 1 0 0 0 1\n"
                "P_rect_02: 10 0 10 0 0 10 5 0 0 0 1 0\n"
                "P_rect_03: 10 0 10 -10 0 10 5 0 0 0 1 0\n")
    with open(os.path.join(date, "calib_velo_to_cam.txt"), "w") as f:
        f.write("calib_time: 15-Mar-2012 11:37:16\nR: 0 -1 0 0 0 -1 1 0 0\nT: 0 0 0\n"
                "delta_f: 0 0\ndelta_c: 0 0\n")
    pts = np.array([[5, 0, 0, 0.1],        # pixel (row 4, col 9), 5 m ...
                    [4, 0, 0, 0.2],        # ... same pixel, nearer: 4 m wins
                    [-3, 0, 0, 0.3],       # behind the scanner: dropped
                    [10, -1, 0.5, 0.4],    # u = 11, v = 4.5 -> round half even 4 -> (row 3, col 10), 10 m
                    [2, 0.25, 0, 0.5],     # u = 8.75 -> (row 4, col 8), 2 m
                    [1, -5, 0, 0.6],       # u = 60: outside the 20x10 image
                    [2.5, -0.125, -0.5, 0.7]],  # u = 10.5 -> 10, v = 7 -> (row 6, col 9), 2.5 m
                   np.float32)
    pts.tofile(os.path.join(drive, "velodyne_points/data/0000000000.bin"))
    cv2.imwrite(os.path.join(drive, "image_02/data/0000000000.png"), np.zeros((10, 20, 3), np.uint8))
    with open(os.path.join(OUT, "kitti_raw/list.txt"), "w") as f:
        f.write("2011_09_26/2011_09_26_drive_0001_sync/image_02/data/0000000000.png "
                "2011_09_26/2011_09_26_drive_0001_sync/velodyne_points/data/0000000000.bin\n")
    # The object benchmark layout needs the real image size next to the real (subsampled) scan.
    os.makedirs(os.path.join(OUT, "kitti_object/image_2"), exist_ok=True)
    cv2.imwrite(os.path.join(OUT, "kitti_object/image_2/000000.png"), np.zeros((370, 1224, 3), np.uint8))


def main():
    import cv2  # PNG decoding only
    if "--write" in sys.argv:
        write_testdata()
        write_tiny_layouts()

    depth = np.load(os.path.join(OUT, "nyu_fastdepth/depth.npy"))
    pred = np.load(os.path.join(OUT, "nyu_fastdepth/pred.npy")).reshape(224, 224)  # saved 1x1x224x224
    all_valid = (depth > 1e-3) & np.isfinite(depth)
    show("nyu_fastdepth, EVAL_NONE", metrics(pred, depth, all_valid, 1e-3, np.inf))
    show("nyu_fastdepth, EVAL_NONE, median scaling", metrics(pred, depth, all_valid, 1e-3, np.inf, True))
    up = bilinear_up(pred[::2, ::2], 224, 224)
    show("nyu_fastdepth, EVAL_NONE, pred[::2, ::2] upsampled to 224x224", metrics(up, depth, all_valid, 1e-3, np.inf))
    gt, pr = nyu_canvas(depth, pred)
    show("NYU canvas 480x640, EVAL_NYU", metrics(pr, gt, nyu_valid(gt), 1e-3, 10.0))

    for h, w in [(375, 1242), (370, 1224), (352, 1216)]:
        print("// KITTI %dx%d Garg rows [%d, %d) cols [%d, %d)" % ((h, w) + crop_fraction(h, w, 0.40810811, 0.99189189, 0.03594771, 0.96405229)))
        print("// KITTI %dx%d Eigen rows [%d, %d) cols [%d, %d)" % ((h, w) + crop_fraction(h, w, 0.3324324, 0.91351351, 0.0359477, 0.96405229)))

    raw = open(os.path.join(OUT, "open3d/NYU_depth.pgm"), "rb").read()
    d = np.frombuffer(raw[-640 * 480 * 2:], "<u2").reshape(480, 640).astype(np.float64)
    nyu = np.where((d >= 2047) | (d >= 1092.5), 0, 351.3 / np.maximum(1092.5 - d, 1e-9)).astype(np.float32)
    stats("NYU_depth.pgm metres", nyu)
    tum = cv2.imread(os.path.join(OUT, "open3d/TUM_depth.png"), -1)
    stats("TUM_depth.png metres", (tum.astype(np.float64) / 5000).astype(np.float32))
    sun = cv2.imread(os.path.join(OUT, "open3d/SUN_depth.png"), -1).astype(np.uint16)
    sun = ((sun >> 3) | (sun << 13)).astype(np.uint16)
    stats("SUN_depth.png metres", (sun.astype(np.float64) / 1000).astype(np.float32))
    esa = cv2.imread(os.path.join(OUT, "sunrgbd_esanet/sample_depth.png"), -1)
    stats("sample_depth.png (ESANet) metres", (esa.astype(np.float64) / 10000).astype(np.float32))

    c = kitti_calib(os.path.join(OUT, "kitti_object/calib/000000.txt"))
    velo = np.fromfile(os.path.join(OUT, "kitti_object/velodyne/000000.bin"), np.float32).reshape(-1, 4)
    kd = project(velo, c["P2"].reshape(3, 4), c["R0_rect"].reshape(3, 3), c["Tr_velo_to_cam"].reshape(3, 4), (370, 1224))
    stats("KITTI 000000 (every 10th point) projected, 370x1224", kd)
    ys, xs = np.nonzero(kd)
    for i in [0, len(ys) // 2, len(ys) - 1]:
        print("// KITTI pixel (row %d, col %d) = %.9g" % (ys[i], xs[i], kd[ys[i], xs[i]]))


if __name__ == "__main__":
    main()
