"""Configuration of the clone baseline (no torch import here: presets read it)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class CloneConfig:
    """3 x 256 MLP, 8000 Adam steps: the size at which the clone of DART rollouts walks
    (``benchmarks/results/clone_feedback.md``: every unseen walk_forward episode); 2 x 64
    and 2 x 128 nets, or shorter training, stood still on a prototype's walks."""

    width: int = 256
    depth: int = 3
    steps: int = 8000
    batch: int = 256
    lr: float = 1e-3
    seed: int = 0
    nominal_only: bool = False
