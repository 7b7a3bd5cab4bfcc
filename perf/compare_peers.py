#!/usr/bin/python3
# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
"""Times the same TST / TST-S weights in cv::tstdepth and its peers, in one run, interleaved.

  /usr/bin/python3 perf/compare_peers.py [--build build] [--out build/peers] [--rounds 7] [--iters 3]
                                        [--variants TST,TST-S] [--sizes 240x320,480x640,...]

Engines (each a timing server process that loads its models once; see the protocol in
modules/tstdepth/samples/tstdepth_bench.cpp):
  tstdepth        cv::tstdepth DepthEstimator::estimate (8-bit image in, depth at image size out)
  tstdepth_fwd    the bare cv::dnn forward of the dnn-form model (the module's custom layers)
  tstdepth_bf16, tstdepth_fwd_bf16
                  the same two at PRECISION_BF16 (the convolutions' GEMMs in bfloat16; left out
                  where the CPU has no AVX512-BF16). Not FP32: not what the 0.8x goal is about
  tstdepth_int8, tstdepth_fwd_int8
                  the same two at PRECISION_INT8 (the 1x1 and im2col GEMMs in int8 on AVX512-VNNI;
                  left out where the CPU has none)
  tstdepth_avx2, tstdepth_fwd_avx2
                  the same two with TSTDEPTH_DISABLE_AVX512=1 (the kernels' AVX2 / Eigen path, as on a
                  CPU without AVX-512; ONNX Runtime keeps what this CPU has)
  tstdepth_plain  the same for the dnn form without the fused ops (--no-fused-ops: the state
                  before the fused InvertedResidual / SFF / DepthHead layers)
  ort             ONNX Runtime (onnxruntime-node, CPU EP) on the standard-op export
  ort_int8        the same on its int8 form (tools/tstdepth/onnx_int8.py: ConvInteger with
                  dynamically quantised activations, the peer of PRECISION_INT8)
  ort_qdq         the same on its static QDQ form (tools/tstdepth/onnx_qdq.py: activation ranges
                  calibrated on 4 bundled synthetic frames, run as QLinearConv: ONNX Runtime's
                  fastest int8)
  cvdnn_std       plain OpenCV cv::dnn on the same standard-op export
  torch           PyTorch eager (tools/tstdepth/model.py, torch form)
  torchscript     torch.jit.trace + torch.jit.freeze of the same module
All with --threads intra-op threads (default 2). One round runs every engine --iters times at
every size, one engine after the other (never two at once); the rounds repeat --rounds times, so
load from other processes hits all engines alike; the order is shuffled every round and each
batch runs one extra, dropped, iteration first (warm timings, as a camera stream runs). Before
each batch the machine idles --gap-ms (50): an engine's threads spin for a while after its last
call (ONNX Runtime's, TBB's, cv::tstdepth's pool), and without the gap they ran during the next
engine's batch (TST 480x640, alternating runs without the gap: ONNX Runtime 23.8-24.8 ms beside
cv::tstdepth's pool, 26.6-27.4 ms beside cv::tstdepth on TBB).
Reported: the median over all kept samples, and under each table the lowest and highest ratio to
ONNX Runtime of one round's medians (this VM changes speed within a run; README, speed section).

Weights: TST / TST-S with random weights (seed 0, tools/tstdepth/export.py build_model), saved as
a state_dict and exported to both ONNX forms, so every engine runs the same numbers.
Writes into --out: peers.md (the table), peers.json (all samples), peers_fps.png (FPS vs
resolution, like the paper's Fig. 1), complexity.txt (tstdepth_info: params, GMACs).
"""

import argparse
import datetime
import json
import os
import random
import platform
import shutil
import statistics
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, os.path.join(ROOT, "tools"))

ENGINES = ("tstdepth", "tstdepth_fwd", "tstdepth_bf16", "tstdepth_fwd_bf16", "tstdepth_int8", "tstdepth_fwd_int8",
           "tstdepth_avx2", "tstdepth_fwd_avx2",
           "tstdepth_plain", "ort", "ort_int8", "ort_qdq", "cvdnn_std", "torch", "torchscript")
LABELS = {"tstdepth": "cv::tstdepth estimate()", "tstdepth_fwd": "cv::tstdepth forward",
          "tstdepth_bf16": "cv::tstdepth estimate(), BF16", "tstdepth_fwd_bf16": "cv::tstdepth forward, BF16",
          "tstdepth_int8": "cv::tstdepth estimate(), INT8", "tstdepth_fwd_int8": "cv::tstdepth forward, INT8",
          "tstdepth_avx2": "cv::tstdepth estimate(), AVX-512 off",
          "tstdepth_fwd_avx2": "cv::tstdepth forward, AVX-512 off",
          "tstdepth_plain": "cv::tstdepth forward, --no-fused-ops",
          "ort": "ONNX Runtime 1.31", "ort_int8": "ONNX Runtime 1.31, INT8 (ConvInteger)",
          "ort_qdq": "ONNX Runtime 1.31, INT8 (static QDQ)",
          "cvdnn_std": "plain cv::dnn (std export)",
          "torch": "PyTorch eager", "torchscript": "TorchScript (frozen)"}
PREFIX = {"TST": "tst", "TST-S": "tst_s"}


class Server:
    """One engine process speaking the line protocol."""

    def __init__(self, name, argv, env=None):
        self.name = name
        self.p = subprocess.Popen(argv, stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, bufsize=1,
                                  env=env)

    def ask(self, line):
        self.p.stdin.write(line + "\n")
        self.p.stdin.flush()
        ans = self.p.stdout.readline().strip()
        if not ans:
            raise RuntimeError("%s: server exited (asked %r)" % (self.name, line))
        if ans.startswith("error"):
            raise RuntimeError("%s: %s (asked %r)" % (self.name, ans, line))
        return ans

    def close(self):
        try:
            self.p.stdin.write("quit\n")
            self.p.stdin.close()
            self.p.wait(timeout=30)
        except Exception:
            self.p.kill()


def export_qdq(std, path):
    """The static QDQ form of a standard export, calibrated on bundled synthetic frames (the
    weights are random, so any frames do: the timing does not depend on the ranges)."""
    if os.path.exists(path) and os.path.getmtime(path) >= os.path.getmtime(std):
        return path
    import quantize_onnx
    calib = os.path.join(ROOT, "test", "data", "heldout_synth_v2")
    quantize_onnx.main(["--model", std, "--calibration", calib, "--frames", "4", "--output", path])
    return path


def export_models(out, variants, sizes, log, qdq=False):
    import warnings
    warnings.filterwarnings("ignore")
    import torch
    torch.set_num_threads(2)
    import onnx
    from tstdepth.export import build_model, export_model
    from tstdepth.onnx_int8 import quantize_convs
    # An export older than the exporter's sources is stale (e.g. made before an op was added).
    src = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tools", "tstdepth")
    newest_source = max(os.path.getmtime(os.path.join(src, f)) for f in os.listdir(src) if f.endswith(".py"))

    def missing(path):
        return not os.path.exists(path) or os.path.getmtime(path) < newest_source

    files = {}
    for v in variants:
        p = PREFIX[v]
        pth, dnn = os.path.join(out, p + ".pth"), os.path.join(out, p + "_dnn.onnx")
        plain = os.path.join(out, p + "_plain_dnn.onnx")
        model = build_model(v, seed=0)
        if missing(pth):
            torch.save(model.state_dict(), pth)
        if missing(dnn):
            export_model(model, dnn, "dnn", fused=True)
        if missing(plain):
            export_model(model, plain, "dnn", fused=False)
        files[v] = {"pth": pth, "dnn": dnn, "plain": plain}
        for (h, w) in sizes:
            std = os.path.join(out, "%s_%dx%d.standard.onnx" % (p, h, w))
            if missing(std):
                export_model(model, std, "standard", size=(h, w))
            files[v][(h, w)] = std
            int8 = os.path.join(out, "%s_%dx%d.standard_int8.onnx" % (p, h, w))
            if missing(int8) or os.path.getmtime(int8) < os.path.getmtime(std):
                onnx.save(quantize_convs(onnx.load(std))[0], int8)
            files[v][("int8", h, w)] = int8
            if qdq:
                qdq_path = os.path.join(out, "%s_%dx%d.standard_qdq.onnx" % (p, h, w))
                files[v][("qdq", h, w)] = export_qdq(std, qdq_path)
        log("exported %s (dnn form + standard form at %d sizes) into %s" % (v, len(sizes), out))
    return files


def plot_png(path, results, variants, sizes, engines):
    """FPS vs input pixels, one line per engine and variant (cv2 drawing: no matplotlib here)."""
    import cv2
    import numpy as np
    W, H, L, R, T, B = 1200, 640, 90, 360, 60, 80
    img = np.full((H, W, 3), 255, np.uint8)
    px = [h * w for h, w in sizes]
    order = sorted(range(len(sizes)), key=lambda i: px[i])
    fps_max = max(r["fps"] for r in results.values()) * 1.1
    x0, x1 = min(px), max(px)

    def xy(p, f):
        return (int(L + (p - x0) / (x1 - x0 or 1) * (W - L - R)), int(H - B - f / fps_max * (H - T - B)))

    cv2.rectangle(img, (L, T), (W - R, H - B), (0, 0, 0), 1)
    for k in range(6):
        f = fps_max * k / 5
        y = xy(x0, f)[1]
        cv2.line(img, (L - 5, y), (W - R, y), (225, 225, 225), 1)
        cv2.putText(img, "%.0f" % f, (L - 55, y + 5), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (0, 0, 0), 1, cv2.LINE_AA)
    for i in order:
        x = xy(px[i], 0)[0]
        cv2.line(img, (x, H - B), (x, H - B + 5), (0, 0, 0), 1)
        cv2.putText(img, "%dx%d" % sizes[i], (x - 35, H - B + 22), cv2.FONT_HERSHEY_SIMPLEX, 0.45,
                    (0, 0, 0), 1, cv2.LINE_AA)
    cv2.putText(img, "input size (H x W), by pixel count", (L + 200, H - 25), cv2.FONT_HERSHEY_SIMPLEX,
                0.55, (0, 0, 0), 1, cv2.LINE_AA)
    cv2.putText(img, "FPS", (20, T - 12), cv2.FONT_HERSHEY_SIMPLEX, 0.6, (0, 0, 0), 1, cv2.LINE_AA)
    cv2.putText(img, "FPS vs resolution, %s, %d threads" % (platform.processor() or platform.machine(), 2),
                (L, 30), cv2.FONT_HERSHEY_SIMPLEX, 0.6, (0, 0, 0), 1, cv2.LINE_AA)
    colors = {"tstdepth": (0, 0, 220), "tstdepth_fwd": (0, 120, 255), "tstdepth_plain": (0, 200, 255), "ort": (200, 0, 0),
              "ort_int8": (230, 120, 60), "ort_qdq": (250, 170, 110),
              "tstdepth_bf16": (0, 90, 140), "tstdepth_fwd_bf16": (60, 170, 230),
              "tstdepth_int8": (0, 140, 60), "tstdepth_fwd_int8": (90, 220, 120),
              "tstdepth_avx2": (140, 0, 90), "tstdepth_fwd_avx2": (230, 60, 170),
              "cvdnn_std": (120, 120, 120), "torch": (0, 160, 0), "torchscript": (160, 0, 160)}
    ly = T + 10
    for v in variants:
        for e in engines:
            pts = [xy(px[i], results[(v, sizes[i], e)]["fps"]) for i in order if (v, sizes[i], e) in results]
            if not pts:
                continue
            c = colors[e]
            thick = 2 if v == "TST" else 1
            for a, b in zip(pts, pts[1:]):
                if v == "TST":
                    cv2.line(img, a, b, c, thick, cv2.LINE_AA)
                else:  # dashed for TST-S
                    n = max(1, int(np.hypot(b[0] - a[0], b[1] - a[1]) / 8))
                    for k in range(0, n, 2):
                        p0 = (int(a[0] + (b[0] - a[0]) * k / n), int(a[1] + (b[1] - a[1]) * k / n))
                        p1 = (int(a[0] + (b[0] - a[0]) * (k + 1) / n), int(a[1] + (b[1] - a[1]) * (k + 1) / n))
                        cv2.line(img, p0, p1, c, thick, cv2.LINE_AA)
            for p in pts:
                cv2.circle(img, p, 3, c, -1, cv2.LINE_AA)
            cv2.line(img, (W - R + 10, ly), (W - R + 35, ly), c, thick, cv2.LINE_AA)
            cv2.putText(img, "%s %s" % (v, LABELS[e]), (W - R + 40, ly + 4), cv2.FONT_HERSHEY_SIMPLEX,
                        0.4, (0, 0, 0), 1, cv2.LINE_AA)
            ly += 18
    cv2.imwrite(path, img)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.path.join(ROOT, "build"), help="build dir with bin/tstdepth_bench")
    ap.add_argument("--out", default=None, help="work/output dir (default BUILD/peers)")
    ap.add_argument("--variants", default="TST,TST-S")
    ap.add_argument("--sizes", default="240x320,480x640,192x640,384x1280")
    ap.add_argument("--engines", default=",".join(ENGINES))
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--iters", type=int, default=3)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--gap-ms", type=float, default=50.0,
                    help="idle time before each engine's batch (default 50)")
    args = ap.parse_args(argv)
    out = args.out or os.path.join(args.build, "peers")
    os.makedirs(out, exist_ok=True)
    variants = args.variants.split(",")
    sizes = [tuple(int(v) for v in s.split("x")) for s in args.sizes.split(",")]
    engines = [e for e in args.engines.split(",") if e]
    bench = os.path.join(args.build, "bin", "tstdepth_bench")
    info = os.path.join(args.build, "bin", "tstdepth_info")
    node = shutil.which("node")
    ort_dir = os.path.join(ROOT, "tools", "ort", "node_modules", "onnxruntime-node")
    ort_engines = ("ort", "ort_int8", "ort_qdq")
    if any(e in engines for e in ort_engines) and (node is None or not os.path.isdir(ort_dir)):
        print("compare_peers: node / onnxruntime-node missing (scripts/install_deps.sh installs them): "
              "ONNX Runtime is left out", file=sys.stderr)
        engines = [e for e in engines if e not in ort_engines]
    if not os.access(bench, os.X_OK):
        sys.exit("compare_peers: %s not found: build first (README: bash scripts/demo.sh)" % bench)
    log = lambda s: print(s, flush=True)  # noqa: E731

    files = export_models(out, variants, sizes, log, qdq="ort_qdq" in engines)
    with open(os.path.join(out, "complexity.txt"), "w") as f:
        for v in variants:
            r = subprocess.run([info, "--model=" + files[v]["dnn"], "--size=" + args.sizes],
                               capture_output=True, text=True)
            f.write("## %s\n%s\n" % (v, r.stdout + r.stderr))
    complexity = open(os.path.join(out, "complexity.txt")).read()

    th = str(args.threads)
    servers = {}
    cv_server = Server("tstdepth_bench", [bench, "--threads=" + th])
    if any(e in engines for e in ort_engines):
        ort_server = Server("ort", [node, os.path.join(ROOT, "tools", "ort", "bench_ort.js"), "--threads", th])
        for e in ort_engines:
            servers[e] = ort_server
    torch_server = None
    if "torch" in engines or "torchscript" in engines:
        torch_server = Server("torch", [sys.executable, os.path.join(HERE, "bench_torch.py"), "--threads", th])
    if "tstdepth_avx2" in engines or "tstdepth_fwd_avx2" in engines:
        # a second bench process whose kernels take the AVX2 / Eigen path, as on a CPU without AVX-512
        avx2_server = Server("tstdepth_bench (AVX-512 off)", [bench, "--threads=" + th],
                             env=dict(os.environ, TSTDEPTH_DISABLE_AVX512="1"))
        servers["tstdepth_avx2"] = servers["tstdepth_fwd_avx2"] = avx2_server
    for e in engines:
        servers.setdefault(e, torch_server if e in ("torch", "torchscript") else cv_server)

    samples = {}
    dropped = set()  # BF16 / INT8 engines where the CPU cannot run them
    load_before = os.getloadavg()[0]
    t_start = time.time()
    try:
        for (h, w) in sizes:
            cases = []
            for v in variants:
                for e in engines:
                    key = "%s_%dx%d_%s" % (PREFIX[v], h, w, e)
                    if e in ("tstdepth", "tstdepth_avx2"):
                        cmd = "load %s estimate %s %d %d" % (key, files[v]["dnn"], h, w)
                    elif e in ("tstdepth_fwd", "tstdepth_fwd_avx2"):
                        cmd = "load %s net %s %d %d" % (key, files[v]["dnn"], h, w)
                    elif e in ("tstdepth_bf16", "tstdepth_int8"):
                        cmd = "load %s estimate %s %d %d %s" % (key, files[v]["dnn"], h, w, e[-4:])
                    elif e in ("tstdepth_fwd_bf16", "tstdepth_fwd_int8"):
                        cmd = "load %s net %s %d %d %s" % (key, files[v]["dnn"], h, w, e[-4:])
                    elif e == "tstdepth_plain":
                        cmd = "load %s net %s %d %d" % (key, files[v]["plain"], h, w)
                    elif e == "cvdnn_std":
                        cmd = "load %s net %s %d %d" % (key, files[v][(h, w)], h, w)
                    elif e == "ort":
                        cmd = "load %s %s %d %d" % (key, files[v][(h, w)], h, w)
                    elif e in ("ort_int8", "ort_qdq"):
                        cmd = "load %s %s %d %d" % (key, files[v][(e[4:], h, w)], h, w)
                    else:
                        cmd = "load %s %s %s %s %d %d" % (key, "eager" if e == "torch" else "script",
                                                          files[v]["pth"], v, h, w)
                    if e in dropped:
                        continue
                    try:
                        servers[e].ask(cmd)
                    except RuntimeError as err:
                        needs = {"_bf16": "AVX512-BF16", "_int8": "AVX512-VNNI"}.get(e[-5:])
                        if not needs or needs not in str(err):
                            raise
                        log("%s left out: this CPU has no %s" % (e, needs))
                        dropped.add(e)
                        continue
                    servers[e].ask("run %s 1" % key)   # one more warm-up
                    cases.append(((v, (h, w), e), key))
            for r in range(args.rounds):
                # A new order every round (seeded), and each batch's first run dropped: the engine
                # that ran right after ONNX Runtime used to pay 2-3 ms per forward at 240x320
                # (the previous engine's threads and caches), and the order rotated by one case
                # per round kept that neighbour fixed.
                order = list(cases)
                random.Random(r).shuffle(order)
                for (case, key) in order:
                    # Idle first, so that the threads the previous engine left spinning (ONNX
                    # Runtime's, TBB's, the module's pool) are asleep before this one is timed.
                    time.sleep(args.gap_ms / 1000.0)
                    ans = servers[case[2]].ask("run %s %d" % (key, args.iters + 1))
                    samples.setdefault(case, []).extend(float(t) for t in ans.split()[2:])
            log("%dx%d done (%.0f s)" % (h, w, time.time() - t_start))
    finally:
        for s in {id(s): s for s in servers.values()}.values():
            s.close()

    engines = [e for e in engines if e not in dropped]
    results = {}
    for case, ts in samples.items():
        med = statistics.median(ts)
        results[case] = {"median_ms": med, "fps": 1000.0 / med, "min_ms": min(ts), "n": len(ts)}
    # The ratio to ONNX Runtime round by round (each round adds --iters samples per case, in
    # order): this VM changes speed within a run, and the range shows how far the ratio moves.
    for (v, s, e), r in results.items():
        ort = samples.get((v, s, "ort"))
        if e == "ort" or not ort:
            continue
        mine = samples[(v, s, e)]
        k = args.iters
        per_round = [statistics.median(mine[i:i + k]) / statistics.median(ort[i:i + k])
                     for i in range(0, min(len(mine), len(ort)) - k + 1, k)]
        if per_round:
            r["round_ratio_min"], r["round_ratio_max"] = min(per_round), max(per_round)
    cpu = "?"
    try:
        for ln in open("/proc/cpuinfo"):
            if ln.startswith("model name"):
                cpu = ln.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    load = os.getloadavg()
    when = datetime.datetime.now().strftime("%Y-%m-%d %H:%M")
    lines = ["Measured %s on %s, %d logical CPUs, %d threads per engine; load average before/after "
             "%.1f / %.1f; %d rounds x %d iterations, interleaved, %g ms idle before each batch; median ms (FPS) "
             "and time / ONNX Runtime's."
             % (when, cpu, os.cpu_count(), args.threads, load_before, load[0], args.rounds, args.iters,
                args.gap_ms), ""]
    for v in variants:
        hdr = "| %s | " % v + " | ".join("%dx%d" % s for s in sizes) + " |"
        lines += [hdr, "|---" * (len(sizes) + 1) + "|"]
        for e in engines:
            cells = []
            for s in sizes:
                r = results.get((v, s, e))
                o = results.get((v, s, "ort"))
                if r is None:
                    cells.append("-")
                    continue
                ratio = " %.2fx" % (r["median_ms"] / o["median_ms"]) if o else ""
                cells.append("%.1f ms (%.0f)%s" % (r["median_ms"], r["fps"], ratio))
            lines.append("| %s | " % LABELS[e] + " | ".join(cells) + " |")
        spans = []
        for e in engines:
            rs = [(s, results[(v, s, e)]) for s in sizes if "round_ratio_min" in results.get((v, s, e), {})]
            cells = ["%dx%d %.2f-%.2f" % (s + (r["round_ratio_min"], r["round_ratio_max"])) for s, r in rs]
            if cells:
                spans.append("%s: %s" % (LABELS[e], ", ".join(cells)))
        if spans:
            lines += ["", "Per-round time / ONNX Runtime's, lowest-highest: " + "; ".join(spans) + "."]
        lines.append("")
    table = "\n".join(lines)
    print(table)
    with open(os.path.join(out, "peers.md"), "w") as f:
        f.write(table + "\n\n```\n" + complexity + "```\n")
    with open(os.path.join(out, "peers.json"), "w") as f:
        json.dump({"cpu": cpu, "when": when, "threads": args.threads, "rounds": args.rounds,
                   "iters": args.iters, "gap_ms": args.gap_ms,
                   "results": [{"variant": c[0], "size": "%dx%d" % c[1], "engine": c[2], **results[c],
                                "samples_ms": samples[c]} for c in results]}, f, indent=1)
    plot_png(os.path.join(out, "peers_fps.png"), results, variants, sizes, engines)
    log("wrote %s/peers.md, peers.json, peers_fps.png, complexity.txt" % out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
