"""Trainer of TST / TST-S (issue 7): datasets, augmentations, loss, schedule, metrics, loop.

Entry point: tools/train.py; documentation: doc/training.md."""
