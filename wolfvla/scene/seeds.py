"""Seeds derived from names, so that any process reproduces a draw from where it sits.

A dataset's tasks, noise and phrasings all come from its config's seed: slot ``slot`` of
a family tries the task of ``training_task_seed(seed, family, slot, attempt)`` on each
attempt. The generator draws its tasks with it and the benchmark lists every training
task a generation may solve with it (``wolfvla.benchmark.unseen``): one rule, read by both.
"""

from __future__ import annotations

import hashlib


def derive_seed(*parts) -> int:
    """A 32-bit seed from the parts' text (the same in every process and platform)."""
    text = "/".join(str(p) for p in parts)
    return int.from_bytes(hashlib.sha256(text.encode()).digest()[:4], "little")


def training_task_seed(dataset_seed: int, family: str, slot: int, attempt: int) -> int:
    """The seed of the task a dataset's slot samples on its ``attempt``-th try (0: first)."""
    return derive_seed(dataset_seed, family, slot, attempt)
