"""Configuration of the clone baseline (no torch import here: presets read it)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class CloneConfig:
    """3 x 256 MLP, 8000 Adam steps (FACTS.md: smaller nets or shorter training stood still)."""

    width: int = 256
    depth: int = 3
    steps: int = 8000
    batch: int = 256
    lr: float = 1e-3
    seed: int = 0
    nominal_only: bool = False
