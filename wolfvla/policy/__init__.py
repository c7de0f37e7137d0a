"""Policies learned from the dataset: the clone baseline (and, later, the VLA)."""
