#!/usr/bin/python3
# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
"""Train TST / TST-S with the paper's recipe; see doc/training.md.

  /usr/bin/python3 tools/train.py --dataset synth --train-list data/synth/train/list.txt \
      --val-list data/synth/val/list.txt --train-size 240x320 --output runs/tst_synth
  /usr/bin/python3 tools/train.py ... --resume auto             # continue an interrupted run
  /usr/bin/python3 -m torch.distributed.run --standalone --nproc_per_node=2 tools/train.py ...   # DDP
  /usr/bin/python3 tools/train.py --benchmark 10 --train-size 240x320 --batch-size 8 --threads 2
"""

import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import cv2  # noqa: E402
import torch  # noqa: E402

from tstdepth.train import distributed as ddp  # noqa: E402
from tstdepth.train.config import parse  # noqa: E402
from tstdepth.train.trainer import Trainer, parse_hw  # noqa: E402


def benchmark(args, info):
    """Training steps on random tensors: the model + loss + Adam cost alone, no data loading."""
    from tstdepth.model import TST
    from tstdepth.train.loss import make_loss
    h, w = parse_hw(args.train_size) or (240, 320)
    torch.manual_seed(args.seed)
    model = TST(args.variant, max_depth=args.max_depth).to(info.device).train()
    opt = torch.optim.Adam(model.parameters(), lr=args.lr, betas=(args.beta1, args.beta2))
    crit = make_loss(args.loss)
    fmt = torch.channels_last if args.channels_last else torch.contiguous_format
    model.to(memory_format=fmt)
    x = torch.randn(args.batch_size, 3, h, w, device=info.device).contiguous(memory_format=fmt)
    d = torch.rand(args.batch_size, 1, h, w, device=info.device) * (args.max_depth - 0.5) + 0.5
    times, cpu = [], []
    for i in range(args.benchmark + 2):         # 2 warm-up steps
        t, c = time.time(), time.process_time()
        with torch.autocast(info.device.type, dtype=torch.bfloat16, enabled=args.bf16):
            pred = model(x)
        loss = crit(pred.float(), d)
        opt.zero_grad()
        loss.backward()
        opt.step()
        if info.device.type == "cuda":
            torch.cuda.synchronize()
        times.append(time.time() - t)
        cpu.append(time.process_time() - c)
    times, cpu = sorted(times[2:]), sorted(cpu[2:])
    med, cmed = times[len(times) // 2], cpu[len(cpu) // 2]
    nt = torch.get_num_threads()
    # CPU seconds per step (all threads) next to the wall time: on a shared machine the wall time
    # also counts the other processes' turns
    print("benchmark %s %dx%d batch %d threads %d%s: median step %.3f s wall -> %.2f images/s; best %.3f s -> "
          "%.2f images/s; median CPU %.3f s/step (%d steps)"
          % (args.variant, h, w, args.batch_size, nt, " bf16" if args.bf16 else "", med, args.batch_size / med,
             times[0], args.batch_size / times[0], cmed, len(times)))
    return 0


def main(argv=None):
    args = parse(argv)
    info = ddp.setup(args.device)
    threads = args.threads or max(1, (os.cpu_count() or 1) // info.world)
    torch.set_num_threads(threads)
    cv2.setNumThreads(1)
    try:
        if args.benchmark:
            return benchmark(args, info)
        if not args.train_list:
            raise SystemExit("--train-list is required")
        t = Trainer(args, info)
        if info.main:
            print("training %s on %d frames (%d process(es) x batch %d, %d batches/epoch, %d threads each, %s), "
                  "output %s" % (args.variant, len(t.train_set), info.world, args.batch_size,
                                 t.sampler.batches_per_epoch(), threads, "bfloat16 forward" if args.bf16 else "float32",
                                 args.output), flush=True)
        if args.resume:
            t.resume(args.resume)
        budget = args.time_budget_minutes * 60.0 if args.time_budget_minutes else None
        status = t.train(max_steps=args.max_steps, time_budget_s=budget)
        if status == "done" and not args.no_export:
            t.export()
        ddp.barrier(info)
        return 0
    finally:
        ddp.cleanup(info)


if __name__ == "__main__":
    sys.exit(main())
