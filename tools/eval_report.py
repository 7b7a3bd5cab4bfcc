#!/usr/bin/python3
# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
"""Turns the output folder of scripts/evaluate_models.sh into OUT/report.md (markdown tables of
d1 / AbsRel / RMSE, the README's accuracy section) and OUT/real_frames.png (one row per real frame:
input | prediction | prediction x median(gt) / median(pred) | ground truth, one colour scale per row).

  /usr/bin/python3 tools/eval_report.py OUT [--models tst tst-s] [--figure-model tst]
"""
import argparse
import json
import os

import cv2
import numpy as np

NAMES = {"nyu_fastdepth": "NYU Depth V2 (FastDepth's val. frame)",
         "nyu_fastdepth_nocam": "NYU Depth V2 (FastDepth's val. frame), its camera not given",
         "nyu_raw": "NYU raw (Open3D; unregistered)",
         "tum": "TUM RGB-D (Open3D)", "sun_open3d": "SUN RGB-D (Open3D)", "sun_esanet": "SUN RGB-D (ESANet)",
         "kitti": "KITTI object (Velodyne)"}
MODEL_NAMES = {"tst": "TST", "tst-s": "TST-S", "tst_kitti": "TST (outdoor)", "tst-s_kitti": "TST-S (outdoor)"}
STREET_SIZES = ("192x640", "384x1280")
INDOOR = ("nyu_fastdepth", "nyu_raw", "tum", "sun_open3d", "sun_esanet")
HI = "_2x"  # a real set run at twice the pixel scale (480x640 for the 640x480 frames)


def model_name(m):
    return MODEL_NAMES.get(m, m)


def base_name(name):
    """The frame a set runs: its name without the 2x suffix."""
    return name[:-len(HI)] if name.endswith(HI) else name


def set_name(name):
    return NAMES.get(base_name(name), name)


def load(path):
    with open(path) as f:
        return json.load(f)


def row(m):
    return "%.3f | %.3f | %.3f" % (m["delta1"], m["absRel"], m["rmse"])


def real_sets(out):
    """(name, protocol, network size, camera) per line of sets.txt; camera is "-" when the frames
    were run as the training camera's, else the --fx / --fy given ("fx=..,fy=..")."""
    sets = []
    with open(os.path.join(out, "real_lists", "sets.txt")) as f:
        for line in f:
            fields = line.split()
            sets.append(tuple(fields) if len(fields) == 4 else tuple(fields) + ("-",))
    return sets


def input_label(size, camera):
    return size if camera == "-" else "%s, told %s px" % (size, camera.replace("=", " ").replace(",", ", "))


def tables(out, models):
    lines = ["### Held-out synthetic test split (tstdepth_synth seed 900002, 200 frames, rendered at each size)",
             "", "| model | input | images | d1 | AbsRel | RMSE (m) |", "|---|---|---|---|---|---|"]
    for m in models:
        for size in ("240x320", "480x640"):
            j = load(os.path.join(out, m, "synth_%s.json" % size))
            lines.append("| %s | %s | %d | %s |" % (model_name(m), size, j["images"], row(j)))
    lines += ["", "### Real frames (`../shared/data/real/`; a handful of frames, not a benchmark)", "",
              "| frames | protocol | net input | model | d1 | AbsRel | RMSE (m) | median-scaled d1 | AbsRel | RMSE (m) | scale |",
              "|---|---|---|---|---|---|---|---|---|---|---|"]
    for name, protocol, size, camera in real_sets(out):
        for m in models:
            a = load(os.path.join(out, m, "real_%s.json" % name))
            b = load(os.path.join(out, m, "real_%s_median.json" % name))
            lines.append("| %s (%d) | %s | %s | %s | %s | %s | %.2f |" % (
                set_name(name), a["images"], protocol, input_label(size, camera), model_name(m), row(a), row(b),
                b["meanScale"]))
    lines += ["", "### The five real indoor frames, summarised (the sim-to-real goals)", "",
              "| model | pixel scale | raw d1 mean | median-scaled d1 mean | median scale, min-max |",
              "|---|---|---|---|---|"]
    sets = {n for n, _, _, _ in real_sets(out)}
    for m in models:
        for suffix, label in (("", "1x (e.g. 240x320)"), (HI, "2x (e.g. 480x640)")):
            names = [n + suffix for n in INDOOR if n + suffix in sets]
            if not names:
                continue
            raw = [load(os.path.join(out, m, "real_%s.json" % n))["delta1"] for n in names]
            med = [load(os.path.join(out, m, "real_%s_median.json" % n)) for n in names]
            scales = [j["meanScale"] for j in med]
            lines.append("| %s | %s | %.3f | %.3f | %.2f-%.2f |" % (model_name(m), label, np.mean(raw),
                                                                    np.mean([j["delta1"] for j in med]), min(scales), max(scales)))
    told = ["%s (%s)" % (set_name(n), input_label(size, camera)) for n, _, size, camera in real_sets(out)
            if camera != "-" and base_name(n) in INDOOR]
    if told:
        lines += ["", "Run with their camera's focal lengths (as a user with that camera would): " + "; ".join(told) +
                  ". The rest as the training camera's."]
    return "\n".join(lines) + "\n"


def street_tables(out, models):
    """The outdoor models: the street world's held-out split and the real KITTI frames."""
    lines = ["", "### Outdoor models: held-out street split (tstdepth_synth --world=street, seed 910002, 200 frames, "
             "rendered at each size; Garg crop, 80 m)", "",
             "| model | input | images | d1 | AbsRel | RMSE (m) |", "|---|---|---|---|---|---|"]
    for m in models:
        for size in STREET_SIZES:
            j = load(os.path.join(out, m, "street_%s.json" % size))
            lines.append("| %s | %s | %d | %s |" % (model_name(m), size, j["images"], row(j)))
    lines += ["", "### Outdoor models on the real KITTI frames (`../shared/data/real/kitti_object`, Velodyne, "
              "Garg crop, 80 m)", "",
              "| model | net input | frames | d1 | AbsRel | RMSE (m) | median-scaled d1 | AbsRel | RMSE (m) | scale |",
              "|---|---|---|---|---|---|---|---|---|---|"]
    for m in models:
        for size in STREET_SIZES:
            a = load(os.path.join(out, m, "real_kitti_%s.json" % size))
            b = load(os.path.join(out, m, "real_kitti_%s_median.json" % size))
            lines.append("| %s | %s | %d | %s | %s | %.2f |" % (model_name(m), size, a["images"], row(a), row(b),
                                                               b["meanScale"]))
    return "\n".join(lines) + "\n"


def colorize(depth, lo, hi, valid=None):
    t = np.clip((depth - lo) / max(hi - lo, 1e-6), 0, 1)
    c = cv2.applyColorMap((255 * (1 - t)).astype(np.uint8), cv2.COLORMAP_TURBO)   # near = red
    if valid is not None:
        c[~valid] = 0
    return c


def fit(img, w):
    return cv2.resize(img, (w, int(round(img.shape[0] * w / img.shape[1]))), interpolation=cv2.INTER_NEAREST)


def figure(out, model, path, width=240):
    rows = []
    shown = set(INDOOR) | {"kitti"}  # one row a frame, as the summary counts it
    for name, _, _, _ in real_sets(out):
        if name not in shown:
            continue
        lists = os.path.join(out, "real_lists", name)
        first = open(os.path.join(lists, "list.txt")).readline().split()
        frame = os.path.splitext(first[0])[0]
        image = cv2.imread(os.path.join(lists, first[0]), cv2.IMREAD_COLOR)
        pred = np.load(os.path.join(out, model, "pred_" + name, frame + ".npy"))
        gt = np.load(os.path.join(out, "gt_" + name, frame + ".npy"))
        valid = gt > 0
        if name == "kitti":   # sparse LiDAR points: grow them so that they show at figure size
            grown = cv2.dilate(gt, np.ones((5, 5), np.uint8))
            valid, gt = grown > 0, grown
        lo, hi = np.percentile(gt[valid], 2), np.percentile(gt[valid], 98)
        scale = np.median(gt[gt > 0]) / np.median(pred[gt > 0])
        tiles = [fit(image, width), fit(colorize(pred, lo, hi), width), fit(colorize(pred * scale, lo, hi), width),
                 fit(colorize(gt, lo, hi, valid), width)]
        h = tiles[0].shape[0]
        strip = np.concatenate([np.concatenate([t, np.full((h, 6, 3), 255, np.uint8)], 1) for t in tiles], 1)
        label = "%s   colour range %.1f-%.1f m, median scale %.2f" % (set_name(name), lo, hi, scale)
        band = np.full((22, strip.shape[1], 3), 255, np.uint8)
        cv2.putText(band, label, (4, 16), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (0, 0, 0), 1, cv2.LINE_AA)
        rows.append(np.concatenate([band, strip], 0))
    width = max(r.shape[1] for r in rows)
    rows = [np.pad(r, ((0, 0), (0, width - r.shape[1]), (0, 0)), constant_values=255) for r in rows]
    head = np.full((26, width, 3), 255, np.uint8)
    cv2.putText(head, "input | %s prediction (trained on synthetic scenes only) | x median scale | ground truth"
                % model_name(model), (4, 18), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (0, 0, 0), 1, cv2.LINE_AA)
    cv2.imwrite(path, np.concatenate([head] + rows, 0))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out")
    ap.add_argument("--models", nargs="+", default=["tst", "tst-s"])
    ap.add_argument("--figure-model", help="the model of the real-frame figure (default: tst if measured, "
                                           "else the first of --models)")
    ap.add_argument("--street-models", nargs="*", default=[], help="outdoor models (scripts/evaluate_models.sh part 3)")
    a = ap.parse_args()
    if a.figure_model is None:
        a.figure_model = "tst" if "tst" in a.models else a.models[0]
    elif a.figure_model not in a.models:
        ap.error("--figure-model %s is not one of --models (%s)" % (a.figure_model, " ".join(a.models)))
    with open(os.path.join(a.out, "report.md"), "w") as f:
        f.write(tables(a.out, a.models) + (street_tables(a.out, a.street_models) if a.street_models else ""))
    figure(a.out, a.figure_model, os.path.join(a.out, "real_frames.png"))
    print(open(os.path.join(a.out, "report.md")).read())


if __name__ == "__main__":
    main()
