"""Trainer of TST / TST-S: datasets, augmentations, loss, schedule, metrics, loop.

Entry point: tools/train.py; documentation: doc/training.md."""
