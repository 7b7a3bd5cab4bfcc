#!/usr/bin/python3
# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
"""PyTorch side of perf/compare_peers.sh: a timing server with the protocol of tstdepth_bench.

  load KEY eager|script WEIGHTS.pth VARIANT H W  ->  ok
  run KEY ITERS                                  ->  ms T1 T2 ...
  quit

"eager" runs tools/tstdepth/model.py's TST (torch form) under torch.inference_mode();
"script" runs the same module traced at 1 x 3 x H x W with torch.jit.trace and then
torch.jit.freeze (Conv+BN folding, constant propagation), the usual TorchScript deployment path.
Threads: --threads (torch.set_num_threads), one inter-op thread.
"""

import argparse
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "tools"))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--threads", type=int, default=2)
    args = ap.parse_args()
    import warnings
    warnings.filterwarnings("ignore")
    import torch
    torch.set_num_threads(args.threads)
    try:
        torch.set_num_interop_threads(1)
    except RuntimeError:
        pass
    from tstdepth.model import TST

    engines = {}
    for line in sys.stdin:
        f = line.split()
        if not f or f[0] == "quit":
            break
        try:
            if f[0] == "load":
                key, kind, weights, variant, h, w = f[1], f[2], f[3], f[4], int(f[5]), int(f[6])
                model = TST(variant)
                model.load_state_dict(torch.load(weights, map_location="cpu"))
                model.eval()
                x = torch.rand(1, 3, h, w) * 4 - 2
                with torch.inference_mode():
                    if kind == "script":
                        with torch.no_grad():
                            model = torch.jit.freeze(torch.jit.trace(model, x))
                    elif kind != "eager":
                        raise ValueError("kind must be eager or script")
                    model(x)
                    model(x)     # the profiling executor optimises on the first runs
                engines[key] = (model, x)
                print("ok", flush=True)
            elif f[0] == "run":
                model, x = engines[f[1]]
                times = []
                with torch.inference_mode():
                    for _ in range(int(f[2])):
                        t0 = time.perf_counter()
                        model(x)
                        times.append("%.3f" % ((time.perf_counter() - t0) * 1e3))
                print("ms " + " ".join(times), flush=True)
            else:
                raise ValueError("unknown command %r" % f[0])
        except Exception as e:  # answered, not fatal: the driver reports it
            print("error %s" % str(e).replace("\n", " "), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
