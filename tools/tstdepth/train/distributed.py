# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
"""torch.distributed helpers. Started by torchrun (RANK / WORLD_SIZE / LOCAL_RANK set), the trainer
joins the process group (NCCL on CUDA, gloo on CPU); started plainly, it runs alone."""

import os

import torch
import torch.distributed as dist


class DistInfo:
    def __init__(self, rank=0, world=1, local_rank=0, device=torch.device("cpu")):
        self.rank, self.world, self.local_rank, self.device = rank, world, local_rank, device

    @property
    def main(self):
        return self.rank == 0

    @property
    def enabled(self):
        return self.world > 1


def setup(device="auto", backend=None):
    world = int(os.environ.get("WORLD_SIZE", "1"))
    rank = int(os.environ.get("RANK", "0"))
    local_rank = int(os.environ.get("LOCAL_RANK", "0"))
    use_cuda = torch.cuda.is_available() if device == "auto" else device == "cuda"
    if use_cuda:
        torch.cuda.set_device(local_rank)
        dev = torch.device("cuda", local_rank)
    else:
        dev = torch.device("cpu")
    if world > 1:
        if not dist.is_available():
            raise RuntimeError("WORLD_SIZE=%d but torch.distributed is not available" % world)
        dist.init_process_group(backend or ("nccl" if use_cuda else "gloo"))
    return DistInfo(rank, world, local_rank, dev)


def cleanup(info):
    if info.enabled and dist.is_initialized():
        dist.destroy_process_group()


def any_flag(info, flag):
    """True on every rank if ``flag`` is true on any rank."""
    if not info.enabled:
        return bool(flag)
    t = torch.tensor([1.0 if flag else 0.0], device=info.device)
    dist.all_reduce(t, op=dist.ReduceOp.MAX)
    return bool(t.item() > 0)


def mean_scalar(info, value, count):
    """Weighted mean of ``value`` (a per-rank mean over ``count`` items) over all ranks."""
    if not info.enabled:
        return value
    t = torch.tensor([value * count, float(count)], dtype=torch.float64, device=info.device)
    dist.all_reduce(t)
    return float(t[0] / t[1].clamp_min(1))


def barrier(info):
    if info.enabled:
        dist.barrier()
