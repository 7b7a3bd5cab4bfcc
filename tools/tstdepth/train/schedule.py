# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
"""Learning-rate schedule of the TST paper (§IV-A): "customised cosine annealing warm restarts"
with T0 = 10, T_mult = 2, gamma = 0.5, lr 3e-4; "100 epochs and the scheduler for an additional
100 epochs".

Read here (doc/training.md §2) as two phases, both configurable:
1. ``constant_epochs`` (100) epochs at the constant base lr (3e-4);
2. then the schedule: cycle i (i = 0, 1, ...) lasts T0 * T_mult^i epochs (10, 20, 40, 80, ...), its
   peak is base_lr * gamma^i, and within the cycle the lr follows a half cosine from the peak down
   to ``min_lr``, optionally after a linear warm-up of ``warmup_epochs`` from ``min_lr``:
       lr = min_lr + (peak - min_lr) * (1 + cos(pi * t_cur / T_i)) / 2
   This is torch's CosineAnnealingWarmRestarts with the peak multiplied by gamma at every restart
   (the widespread "CosineAnnealingWarmupRestarts" variant). With 100 scheduled epochs the cycles
   start at scheduled epochs 0, 10, 30, 70 and the last (80-epoch) cycle is cut at 30/80.

The lr is a pure function of the (fractional) epoch, so resuming needs only the epoch counter;
``step_per`` = "iter" updates it every iteration (t = epoch + i / iters), "epoch" once per epoch.
"""

import math


class WarmRestartSchedule:
    def __init__(self, base_lr=3e-4, constant_epochs=100, t0=10, t_mult=2, gamma=0.5, min_lr=0.0,
                 warmup_epochs=0.0, step_per="iter"):
        if t0 <= 0 or t_mult < 1:
            raise ValueError("need T0 > 0 and T_mult >= 1")
        if step_per not in ("iter", "epoch"):
            raise ValueError("step_per must be 'iter' or 'epoch'")
        if not 0 <= warmup_epochs < t0:
            raise ValueError("warmup_epochs must be in [0, T0)")
        self.base_lr, self.constant_epochs = float(base_lr), float(constant_epochs)
        self.t0, self.t_mult, self.gamma = float(t0), float(t_mult), float(gamma)
        self.min_lr, self.warmup_epochs, self.step_per = float(min_lr), float(warmup_epochs), step_per

    def cycle(self, t):
        """(cycle index, epochs into the cycle, cycle length) at scheduled epoch t >= 0."""
        i, start, length = 0, 0.0, self.t0
        while t >= start + length:
            start += length
            length *= self.t_mult
            i += 1
        return i, t - start, length

    def lr_at(self, epoch, iteration=0, iters_per_epoch=1):
        """lr for ``iteration`` (0-based) of ``epoch`` (0-based, over the whole run)."""
        t = float(epoch)
        if self.step_per == "iter":
            t += float(iteration) / max(1, iters_per_epoch)
        if t < self.constant_epochs:
            return self.base_lr
        i, cur, length = self.cycle(t - self.constant_epochs)
        peak = self.base_lr * self.gamma ** i
        if cur < self.warmup_epochs:
            return self.min_lr + (peak - self.min_lr) * cur / self.warmup_epochs
        frac = (cur - self.warmup_epochs) / (length - self.warmup_epochs)
        return self.min_lr + (peak - self.min_lr) * 0.5 * (1.0 + math.cos(math.pi * frac))

    def apply(self, optimizer, epoch, iteration=0, iters_per_epoch=1):
        lr = self.lr_at(epoch, iteration, iters_per_epoch)
        for g in optimizer.param_groups:
            g["lr"] = lr
        return lr

    def state_dict(self):
        return dict(self.__dict__)

    def load_state_dict(self, state):
        self.__dict__.update(state)
