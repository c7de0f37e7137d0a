"""Configuration of the clone baseline (no torch import here: presets read it)."""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class CloneConfig:
    """3 x 256 MLP: the size at which the clone of DART rollouts walks
    (``benchmarks/results/clone_feedback.md``); 2 x 64 and 2 x 128 nets stood still on a
    prototype's walks.

    It trains for ``steps`` Adam steps or ``epochs`` passes over the training frames,
    whichever is more (``steps_for``). A fixed step count underfits a dataset that grows:
    on `small` (158k frames) 8000 steps (13 epochs) gave 23.1% on the protocol's 210
    episodes and 24,000 steps 68.7%; on DAgger round 1's 213k frames 48.1% against 89.0%
    (one seed each, `benchmarks/results/dagger/clone-epochs/`). ``epochs=0`` trains exactly
    ``steps`` (what ``wolfvla train --steps`` asks for).

    ``clock`` adds the seconds since the episode's start to the features (the policy counts
    its own steps from ``reset``; nothing from the simulator). Without it the clone is
    memoryless, and a squat starts and ends in the same standing state, so "go down" and
    "stay up" are labels of one observation. On by default: on DAgger round 1's aggregate it
    gave 89.0% over the seven tasks against 80.3% without (three seeds, paired +98/-54;
    squat 84/90 against 38/90), on the DART data alone 76.8 and 78.8% against 75.3 and
    77.1% (two seeds; squat 21/60 against 8/60)
    (``benchmarks/results/dagger/clone-early/dagger.md``, ``.../clone-clock/README.md``).
    Checkpoints saved before the setting existed load as memoryless."""

    width: int = 256
    depth: int = 3
    steps: int = 8000
    epochs: float = 40.0
    batch: int = 256
    lr: float = 1e-3
    seed: int = 0
    nominal_only: bool = False
    clock: bool = True

    def __post_init__(self):
        if self.steps < 1 or self.batch < 1 or self.epochs < 0:
            raise ValueError(f"steps and batch must be at least 1 and epochs >= 0; got steps={self.steps}, "
                             f"batch={self.batch}, epochs={self.epochs}")

    def steps_for(self, frames: int) -> int:
        """Adam steps on a dataset of ``frames`` training frames."""
        return max(self.steps, math.ceil(self.epochs * frames / self.batch))
