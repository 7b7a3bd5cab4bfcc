# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
"""Checkpoints: atomic save, RNG capture/restore, loading weights into a plain TST."""

import os
import random

import numpy as np
import torch


def capture_rng():
    state = {"torch": torch.get_rng_state(), "numpy": np.random.get_state(), "python": random.getstate()}
    if torch.cuda.is_available():
        state["cuda"] = torch.cuda.get_rng_state_all()
    return state


def restore_rng(state):
    torch.set_rng_state(state["torch"])
    np.random.set_state(state["numpy"])
    random.setstate(state["python"])
    if "cuda" in state and torch.cuda.is_available():
        torch.cuda.set_rng_state_all(state["cuda"])


def save(path, state):
    """Writes to a temporary file and renames it: an interrupted save never leaves a torn file."""
    d = os.path.dirname(os.path.abspath(path))
    os.makedirs(d, exist_ok=True)
    tmp = path + ".tmp%d" % os.getpid()
    torch.save(state, tmp)
    os.replace(tmp, path)


def load(path):
    return torch.load(path, map_location="cpu")


def strip_module(sd):
    """state_dict of a DDP-wrapped model -> plain TST keys."""
    return {k[len("module."):] if k.startswith("module.") else k: v for k, v in sd.items()}


def load_weights(path):
    """The model's weights from a training checkpoint (under 'model'), a checkpoint that keeps
    them under 'state_dict', or a bare state_dict; DDP's 'module.' prefixes removed."""
    sd = load(path)
    for key in ("model", "state_dict"):
        if isinstance(sd, dict) and isinstance(sd.get(key), dict):
            sd = sd[key]
    return strip_module(sd) if isinstance(sd, dict) else sd
