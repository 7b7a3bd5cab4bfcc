# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
"""Trainer of TST / TST-S: datasets, augmentations, loss, schedule, metrics, loop.

Entry point: tools/train.py; documentation: doc/training.md."""
