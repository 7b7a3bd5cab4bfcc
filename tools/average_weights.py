#!/usr/bin/python3
# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
"""Average the weights of several TST checkpoints into one state_dict (a "model soup", Wortsman
et al. 2022: fine-tunes of one starting point often lie in one basin, and their mean can beat
each of them). Only meaningful for checkpoints trained from the same initial weights; the result
is exported and measured like any checkpoint (doc/training.md §10):

  /usr/bin/python3 tools/average_weights.py --output soup.pt runs/a/epoch_0001.pt runs/b/epoch_0002.pt
  bash scripts/evaluate_checkpoint.sh TST soup.pt runs/eval_soup

Floating-point tensors (weights, BatchNorm statistics) are averaged in double precision; other
tensors (BatchNorm's batch counters) must be equal in every input and are copied.
"""

import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import torch  # noqa: E402

from tstdepth.train import checkpoint as ckpt  # noqa: E402


def load_weights(path):
    """The model's state_dict from a training checkpoint (under 'model') or a bare state_dict."""
    try:
        sd = ckpt.load_weights(path)
    except Exception as e:  # torch raises several types for unreadable files
        raise ValueError("cannot read checkpoint '%s': %s" % (path, e))
    if not isinstance(sd, dict) or not sd or not all(torch.is_tensor(v) for v in sd.values()):
        raise ValueError("'%s' holds no state_dict of tensors" % path)
    return sd


def average(state_dicts, names=None):
    """Element-wise mean of state_dicts with the same keys and shapes."""
    if not state_dicts:
        raise ValueError("nothing to average")
    names = names or ["input %d" % i for i in range(len(state_dicts))]
    first = state_dicts[0]
    for sd, name in zip(state_dicts[1:], names[1:]):
        if set(sd) != set(first):
            diff = sorted(set(sd) ^ set(first))
            raise ValueError("%s has other tensors than %s (e.g. %s): not the same architecture"
                             % (name, names[0], diff[0]))
        for k, v in sd.items():
            if v.shape != first[k].shape:
                raise ValueError("%s: '%s' has shape %s, %s has %s" % (name, k, tuple(v.shape), names[0],
                                                                      tuple(first[k].shape)))
    out = {}
    for k, v in first.items():
        if v.is_floating_point():
            out[k] = (sum(sd[k].double() for sd in state_dicts) / len(state_dicts)).to(v.dtype)
        else:
            for sd, name in zip(state_dicts[1:], names[1:]):
                if not torch.equal(sd[k], v):
                    raise ValueError("%s: integer tensor '%s' differs from %s's" % (name, k, names[0]))
            out[k] = v.clone()
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--output", required=True, help="the averaged state_dict (.pt)")
    ap.add_argument("checkpoints", nargs="+", help="two or more checkpoints or state_dicts")
    args = ap.parse_args(argv)
    if len(args.checkpoints) < 2:
        print("average_weights: give at least two checkpoints", file=sys.stderr)
        return 2
    try:
        soup = average([load_weights(p) for p in args.checkpoints], args.checkpoints)
    except ValueError as e:
        print("average_weights: %s" % e, file=sys.stderr)
        return 2
    ckpt.save(args.output, soup)
    print("wrote %s: the mean of %d checkpoints" % (args.output, len(args.checkpoints)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
