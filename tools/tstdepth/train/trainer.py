# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
"""The training loop: data, model, optimiser, schedule, validation, checkpoints, exports.

``Trainer(cfg)`` takes the namespace of tools/train.py (``config.default_config()`` gives the
defaults). Resume is exact: the model, the optimiser, the schedule, the epoch and the position in
the epoch, the RNG states and the history are saved; the epoch's sample order comes from
(seed, epoch) and every sample's augmentation from (seed, epoch, index), so a run stopped and resumed
(same world size and batch size) sees exactly the batches of an uninterrupted one.
"""

import copy
import json
import math
import os
import signal
import sys
import threading
import time

import cv2
import numpy as np
import torch

from .. import model as tst_model
from ..bn_statistics import batchnorm_layers
from . import checkpoint as ckpt
from . import distributed as ddp
from .augment import AugmentConfig, EvalTransform, RandConvConfig, Sim2RealConfig, TrainTransform
from .registration import RegistrationConfig
from .curves import plot_curves
from .datasets import FrameDataset, open_dataset
from .loss import make_loss
from .metrics import MetricsAccumulator, image_metrics
from .progress import Progress
from .schedule import WarmRestartSchedule


class EpochSampler(torch.utils.data.Sampler):
    """This rank's indices of an epoch: DistributedSampler's permutation for (seed, epoch), padded
    to a multiple of the world size, cut to whole batches; ``start_batch`` skips the batches already
    done (resume). Yields (epoch, index) so persistent workers know the epoch; with
    ``scale_weights`` (multi-scale training) (epoch, index, scale), one scale per batch, drawn from
    (seed, epoch, batch) so that a resumed epoch repeats it and every rank agrees."""

    def __init__(self, n, batch_size, rank=0, world=1, seed=0, shuffle=True, scale_weights=None):
        self.n, self.batch_size, self.rank, self.world = n, batch_size, rank, world
        self.seed, self.shuffle = seed, shuffle
        self.scale_weights = None
        if scale_weights is not None:
            w = np.asarray(scale_weights, dtype=np.float64)
            self.scale_weights = w / w.sum()
        self.epoch, self.start_batch = 0, 0
        self._base = torch.utils.data.DistributedSampler(range(n), num_replicas=world, rank=rank,
                                                         shuffle=shuffle, seed=seed, drop_last=False)

    def batches_per_epoch(self):
        return len(self._base) // self.batch_size

    def set_epoch(self, epoch, start_batch=0):
        self.epoch, self.start_batch = int(epoch), int(start_batch)

    def indices(self):
        self._base.set_epoch(self.epoch)
        idx = list(iter(self._base))[:self.batches_per_epoch() * self.batch_size]
        return idx[self.start_batch * self.batch_size:]

    def batch_scale(self, batch):
        rng = np.random.default_rng([int(self.seed), self.epoch, int(batch), 7])
        return int(rng.choice(len(self.scale_weights), p=self.scale_weights))

    def __iter__(self):
        if self.scale_weights is None:
            return iter([(self.epoch, i) for i in self.indices()])
        return iter([(self.epoch, i, self.batch_scale(self.start_batch + k // self.batch_size))
                     for k, i in enumerate(self.indices())])

    def __len__(self):
        return (self.batches_per_epoch() - self.start_batch) * self.batch_size


def _worker_init(_):
    signal.signal(signal.SIGINT, signal.SIG_IGN)    # Ctrl-C: the main process stops cleanly
    torch.set_num_threads(1)
    cv2.setNumThreads(1)


def _val_collate(batch):
    return torch.stack([b[0] for b in batch]), [b[1][0] for b in batch], [b[2] for b in batch]


def parse_hw(s):
    """'HxW' -> (H, W); of a list 'HxW,HxW' the first; None / '' -> None."""
    if s is None or s == "" or isinstance(s, tuple):
        return s or None
    h, w = str(s).lower().split(",")[0].split("x")
    return int(h), int(w)


def parse_hw_list(s):
    return [parse_hw(p) for p in str(s).split(",")] if s else []


def parse_scales(s):
    """'240x320:224x288,480x640' -> [((240, 320), (224, 288)), ((480, 640), None)]."""
    out = []
    for part in str(s).split(",") if s else []:
        size, _, crop = part.partition(":")
        out.append((parse_hw(size), parse_hw(crop) if crop else None))
    return out


class Trainer:
    def __init__(self, cfg, dist_info=None, log=None):
        self.cfg = cfg
        self.dist = dist_info or ddp.DistInfo()
        self.log = log or (lambda *a: print(*a, flush=True) if self.dist.main else None)
        self.out = cfg.output
        if self.dist.main:
            os.makedirs(self.out, exist_ok=True)
        torch.manual_seed(cfg.seed)
        np.random.seed(cfg.seed % 2 ** 32)

        self.model = tst_model.TST(cfg.variant, max_depth=cfg.max_depth, attention=cfg.attention,
                                   attn_scale=cfg.attn_scale).to(self.dist.device)
        # --channels-last: NHWC for oneDNN's convolutions (same numbers, possibly faster)
        self.memory_format = torch.channels_last if getattr(cfg, "channels_last", False) else torch.contiguous_format
        self.model.to(memory_format=self.memory_format)
        if cfg.init_weights:
            self.model.load_state_dict(ckpt.load_weights(cfg.init_weights))
            self.log("initial weights from %s" % cfg.init_weights)
        if self.dist.enabled:
            self.net = torch.nn.parallel.DistributedDataParallel(
                self.model, device_ids=[self.dist.local_rank] if self.dist.device.type == "cuda" else None)
        else:
            self.net = self.model
        self.optimizer = torch.optim.Adam(self.model.parameters(), lr=cfg.lr, betas=(cfg.beta1, cfg.beta2),
                                          eps=cfg.adam_eps, weight_decay=cfg.weight_decay)
        self.schedule = WarmRestartSchedule(cfg.lr, cfg.constant_epochs, cfg.t0, cfg.t_mult, cfg.gamma,
                                            cfg.min_lr, cfg.warmup_epochs, cfg.lr_step)
        self.criterion = make_loss(cfg.loss, cfg.loss_lambda, cfg.loss_scale, cfg.loss_min_depth, cfg.max_depth)

        self.state = dict(epoch=0, batch=0, global_step=0, loss_sum=0.0, loss_n=0, history=[],
                          best_d1=None, train_seconds=0.0)
        self._build_data()

    # ------------------------------------------------------------------ data
    def _build_data(self):
        c = self.cfg
        if c.train_list:
            src = open_dataset(c.train_list, c.data_root, c.gt_root, c.depth_encoding, c.train_indices)
            aug = AugmentConfig() if not c.no_augment else AugmentConfig.none()
            aug.p_cutdepth = c.cutdepth_p if not c.no_augment else 0.0
            scales = parse_scales(getattr(c, "scales", None))
            tf = TrainTransform(c.max_depth, crop=parse_hw(c.crop), resize=parse_hw(c.resize),
                                train_size=parse_hw(c.train_size), config=aug, scales=scales or None,
                                sim2real=Sim2RealConfig(exposure=getattr(c, "exposure_stops", None))
                                if getattr(c, "sim2real_augment", False) else None,
                                rand_conv=RandConvConfig(p=c.rand_conv) if getattr(c, "rand_conv", 0) > 0 else None,
                                registration=RegistrationConfig(p=c.registration)
                                if getattr(c, "registration", 0) > 0 else None)
            self.train_set = FrameDataset(src, tf, c.seed)
            weights = None
            if scales:
                weights = getattr(c, "scale_weights", None) or [1.0] * len(scales)
            self.sampler = EpochSampler(len(src), c.batch_size, self.dist.rank, self.dist.world, c.seed,
                                        scale_weights=weights)
            if self.sampler.batches_per_epoch() == 0:
                raise ValueError("%d training frames over %d process(es) make no batch of %d"
                                 % (len(src), self.dist.world, c.batch_size))
            self.train_loader = torch.utils.data.DataLoader(
                self.train_set, batch_size=c.batch_size, sampler=self.sampler, num_workers=c.workers,
                drop_last=True, pin_memory=self.dist.device.type == "cuda", worker_init_fn=_worker_init,
                persistent_workers=c.workers > 0, collate_fn=self._train_collate)
        else:
            self.train_set = self.sampler = self.train_loader = None
        self.val_loaders = []  # (size, loader): one per validation size
        if c.val_list:
            vsrc = open_dataset(c.val_list, c.val_data_root or c.data_root, c.val_gt_root or c.gt_root,
                                c.depth_encoding, c.val_indices)
            vsizes = parse_hw_list(c.val_size) or [parse_hw(c.train_size) or parse_hw(c.resize)]
            shard = list(range(self.dist.rank, len(vsrc), self.dist.world))
            for vsize in vsizes:
                vset = FrameDataset(vsrc, EvalTransform(vsize), c.seed)
                self.val_loaders.append((vsize, torch.utils.data.DataLoader(
                    torch.utils.data.Subset(vset, shard), batch_size=c.val_batch_size, shuffle=False,
                    num_workers=min(c.workers, 1), collate_fn=_val_collate, worker_init_fn=_worker_init)))
            self.val_count = len(vsrc)

    @staticmethod
    def _train_collate(batch):
        return torch.stack([b[0] for b in batch]), torch.stack([b[1] for b in batch]), [b[2] for b in batch]

    # ------------------------------------------------------------------ state
    def state_dict(self):
        return {
            "format": "tstdepth-train-1",
            "model": self.model.state_dict(),
            "optimizer": self.optimizer.state_dict(),
            "schedule": self.schedule.state_dict(),
            "trainer": copy.deepcopy(self.state),
            "rng": ckpt.capture_rng(),
            "world_size": self.dist.world,
            "batch_size": self.cfg.batch_size,
            "config": {k: v for k, v in vars(self.cfg).items()},
            "variant": self.cfg.variant, "max_depth": self.cfg.max_depth, "attention": self.cfg.attention,
            "attn_scale": self.model.attn_scale,
        }

    def load_state_dict(self, s):
        self.model.load_state_dict(s["model"])
        self.optimizer.load_state_dict(s["optimizer"])
        # The schedule is a pure function of (epoch, batch) and its options; the options come from
        # the command line (a resumed run may extend or shorten the schedule), the checkpoint's
        # copy is a record only.
        if s.get("schedule") and s["schedule"] != self.schedule.state_dict():
            self.log("note: schedule options differ from the checkpoint's %s; using the command line's %s"
                     % (s["schedule"], self.schedule.state_dict()))
        self.state = copy.deepcopy(s["trainer"])
        ckpt.restore_rng(s["rng"])
        if s.get("world_size") != self.dist.world or s.get("batch_size") != self.cfg.batch_size:
            self.log("warning: checkpoint from world size %s, batch %s; now %d, %d: the epoch in "
                     "progress continues by batch count, not sample-exact"
                     % (s.get("world_size"), s.get("batch_size"), self.dist.world, self.cfg.batch_size))

    def save(self, name="last.pt"):
        if self.dist.main:
            path = os.path.join(self.out, name)
            ckpt.save(path, self.state_dict())
            return path
        return None

    def resume(self, path):
        s = ckpt.load(path)
        if s.get("variant") != self.cfg.variant:
            raise ValueError("checkpoint %s is %s, not %s" % (path, s.get("variant"), self.cfg.variant))
        self.load_state_dict(s)
        self.log("resumed %s: epoch %d, batch %d, step %d" % (path, self.state["epoch"], self.state["batch"],
                                                                self.state["global_step"]))

    # ------------------------------------------------------------------ steps
    def autocast(self):
        """bfloat16 autocast of the training forward with --bf16 (no-op context otherwise)."""
        enabled = bool(getattr(self.cfg, "bf16", False))
        return torch.autocast(self.dist.device.type, dtype=torch.bfloat16, enabled=enabled)

    def set_train_mode(self):
        """Training mode; with --freeze-bn the BatchNorm layers stay in eval mode (running statistics
        used and left unchanged, their affine weights still trained)."""
        self.net.train()
        if getattr(self.cfg, "freeze_bn", False):
            for m in batchnorm_layers(self.net):
                m.eval()

    def train_step(self, x, d, lr):
        x = x.to(self.dist.device, non_blocking=True).contiguous(memory_format=self.memory_format)
        d = d.to(self.dist.device, non_blocking=True)
        self.set_train_mode()
        with self.autocast():
            pred = self.net(x)
        loss = self.criterion(pred.float(), d)
        self.optimizer.zero_grad(set_to_none=True)
        loss.backward()
        if self.cfg.clip_grad > 0:
            torch.nn.utils.clip_grad_norm_(self.model.parameters(), self.cfg.clip_grad)
        self.optimizer.step()
        return float(loss.detach())

    @torch.no_grad()
    def validate(self):
        """Metrics on the validation frames; with several validation sizes, the mean of each metric
        over the sizes (what chooses the best model) and the per-size metrics under "by_size"."""
        if not self.val_loaders:
            return {}
        if len(self.val_loaders) == 1:
            return self._validate_at(self.val_loaders[0][1])
        by = {"%dx%d" % size: self._validate_at(loader, "%dx%d" % size) for size, loader in self.val_loaders}
        out = {k: float(np.mean([m[k] for m in by.values()])) for k in next(iter(by.values())) if k != "images"}
        out["images"] = next(iter(by.values()))["images"]
        out["by_size"] = by
        return out

    def _validate_at(self, loader, label=""):
        self.model.eval()
        acc = MetricsAccumulator()
        prog = Progress(len(loader), "  val " + label, enabled=self.dist.main and self.cfg.progress)
        for x, depths, _ in loader:
            pred = self.model(x.to(self.dist.device).contiguous(memory_format=self.memory_format)).float().cpu()
            for p, g in zip(pred, depths):
                acc.add(image_metrics(p[0], g, self.cfg.eval_protocol, self.cfg.eval_min_depth,
                                      self.cfg.eval_max_depth or self.cfg.max_depth))
            prog.update()
        prog.close()
        acc.all_reduce()
        return acc.result()

    # ------------------------------------------------------------------ loop
    def train(self, max_steps=None, time_budget_s=None):
        """Runs until cfg.epochs are done, ``max_steps`` steps were made in this call, the time
        budget is spent or SIGINT / SIGTERM arrives (then a checkpoint is written after the current
        step and "stopped" is returned)."""
        self._signalled = False
        old = {}
        if threading.current_thread() is threading.main_thread():
            def handler(signum, frame):
                self._signalled = True
            for sig in (signal.SIGINT, signal.SIGTERM):
                old[sig] = signal.signal(sig, handler)
        try:
            return self._train(max_steps, time_budget_s)
        finally:
            for sig, h in old.items():
                signal.signal(sig, h)

    def _train(self, max_steps, time_budget_s):
        c, st = self.cfg, self.state
        if self.train_loader is None:
            raise ValueError("no training list")
        t_start = time.time()
        steps_here = 0
        nb = self.sampler.batches_per_epoch()
        while st["epoch"] < c.epochs:
            epoch = st["epoch"]
            self.sampler.set_epoch(epoch, st["batch"])
            prog = Progress(nb, "epoch %d/%d" % (epoch + 1, c.epochs), start=st["batch"],
                            enabled=self.dist.main and c.progress)
            t_epoch, imgs = time.time(), 0
            stop = False
            for x, d, _ in self.train_loader:
                lr = self.schedule.apply(self.optimizer, epoch, st["batch"], nb)
                loss = self.train_step(x, d, lr)
                if not math.isfinite(loss):
                    raise FloatingPointError("loss is %s at epoch %d batch %d" % (loss, epoch, st["batch"]))
                st["batch"] += 1
                st["global_step"] += 1
                st["loss_sum"] += loss
                st["loss_n"] += 1
                steps_here += 1
                imgs += x.shape[0] * self.dist.world
                rate = imgs / max(1e-9, time.time() - t_epoch)
                prog.update(st["batch"], loss=st["loss_sum"] / st["loss_n"], lr="%.2e" % lr, img_s=rate)
                every = getattr(c, "log_every", 0) or 0
                if every > 0 and st["batch"] % every == 0 and self.dist.main:
                    self.log("epoch %d/%d batch %d/%d loss %.4f lr %.3g %.1f img/s"
                             % (epoch + 1, c.epochs, st["batch"], nb, st["loss_sum"] / st["loss_n"], lr, rate))
                over_time = time_budget_s is not None and time.time() - t_start > time_budget_s
                over_steps = max_steps is not None and steps_here >= max_steps or self._signalled
                if ddp.any_flag(self.dist, over_time or over_steps) and st["batch"] < nb:
                    stop = True
                    break
            prog.close()
            st["train_seconds"] += time.time() - t_epoch
            if stop:
                self.save()
                self.log("stopped in epoch %d at batch %d/%d; continue with --resume %s"
                         % (epoch + 1, st["batch"], nb, os.path.join(self.out, "last.pt")))
                return "stopped"
            self._end_epoch(epoch, imgs, time.time() - t_epoch)
            over_time = time_budget_s is not None and time.time() - t_start > time_budget_s
            over_steps = max_steps is not None and steps_here >= max_steps or self._signalled
            if ddp.any_flag(self.dist, over_time or over_steps) and st["epoch"] < c.epochs:
                self.log("stopped after epoch %d; continue with --resume %s"
                         % (epoch + 1, os.path.join(self.out, "last.pt")))
                return "stopped"
        return "done"

    def _end_epoch(self, epoch, imgs, seconds):
        c, st = self.cfg, self.state
        loss = ddp.mean_scalar(self.dist, st["loss_sum"] / max(1, st["loss_n"]), st["loss_n"])
        row = {"epoch": epoch + 1, "loss": loss, "lr": self.optimizer.param_groups[0]["lr"],
               "images_per_s": imgs / max(1e-9, seconds), "seconds": seconds}
        last = epoch + 1 == c.epochs
        if self.val_loaders and ((epoch + 1) % c.val_every == 0 or last):
            m = self.validate()
            row.update({k: m[k] for k in ("d1", "abs_rel", "rmse") if k in m})
            row["val"] = m
        st["history"].append(row)
        st["epoch"] += 1
        st["batch"], st["loss_sum"], st["loss_n"] = 0, 0.0, 0
        msg = "epoch %d/%d loss %.4f lr %.3g %.1f img/s" % (epoch + 1, c.epochs, loss, row["lr"], row["images_per_s"])
        if "d1" in row:
            msg += " | val d1 %.4f abs_rel %.4f rmse %.4f" % (row["d1"], row["abs_rel"], row["rmse"])
            for size, m in row["val"].get("by_size", {}).items():
                msg += " | %s d1 %.4f" % (size, m["d1"])
        self.log(msg)
        # best.pt before last.pt: a kill between the two resumes from the previous last.pt and
        # redoes this epoch (and best.pt) exactly, where the other order could leave best.pt stale.
        if self.dist.main and "d1" in row and (st["best_d1"] is None or row["d1"] > st["best_d1"]):
            st["best_d1"] = row["d1"]
            self.save("best.pt")
        self.save()
        if self.dist.main:
            if c.keep_every and (epoch + 1) % c.keep_every == 0:
                self.save("epoch_%04d.pt" % (epoch + 1))
            with open(os.path.join(self.out, "history.json"), "w") as f:
                json.dump(st["history"], f, indent=1)
            plot_curves(st["history"], os.path.join(self.out, "curves.png"))

    # ------------------------------------------------------------------ outputs
    def export(self):
        """model.pt (plain state_dict) + both ONNX forms; main rank only. Returns the paths."""
        if not self.dist.main:
            return []
        from ..export import KITTI_FOCAL_PER_SIZE, NYU_FOCAL_PER_SIZE, export_model
        from .datasets import PRESETS
        c = self.cfg
        focal = KITTI_FOCAL_PER_SIZE if PRESETS[c.dataset]["camera"] == "kitti" else NYU_FOCAL_PER_SIZE
        name = c.export_name or c.variant.lower()
        m = copy.deepcopy(self.model).cpu().eval().to(memory_format=torch.contiguous_format)
        paths = [os.path.join(self.out, name + ".pt")]
        torch.save(m.state_dict(), paths[0])
        size = parse_hw(c.export_size) or parse_hw(c.val_size) or parse_hw(c.train_size) \
            or parse_hw(c.resize) or parse_hw(c.crop) or tst_model.TRAIN_SIZE
        # the dnn form serves any size; its default (tstdepth.input_size) is the resolution the
        # model was validated at: the network ties depth to the apparent size of things
        default = parse_hw(c.val_size) or parse_hw(c.train_size) or size
        dnn_path = os.path.join(self.out, name + ".onnx")
        export_model(m, dnn_path, "dnn", size=size, train_size=default, fused=True, focal_per_size=focal)
        std_path = os.path.join(self.out, "%s_standard_%dx%d.onnx" % (name, size[0], size[1]))
        export_model(m, std_path, "standard", size=size, train_size=size, focal_per_size=focal)
        paths += [dnn_path, std_path]
        self.log("exported " + ", ".join(paths))
        return paths


def log_to_stderr(*a):
    print(*a, file=sys.stderr, flush=True)
