"""External pushes for the robustness setting: seeded force impulses on the torso.

``count`` pushes per episode, each a horizontal force of ``force_n`` newtons in a random
direction held for ``duration_s`` on the torso body (an impulse of force x duration;
60 N for 0.09 s is 5.4 N s, about 0.08 m/s of the 65 kg robot's momentum), at random
control steps between ``earliest_s`` and the reference's end.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from wolfvla.robot import rh5_constants as rh5


@dataclass(frozen=True)
class PushConfig:
    count: int = 0  # pushes per episode; 0: no pushes (the nominal setting)
    force_n: float = 60.0
    duration_s: float = 0.09
    earliest_s: float = 1.0

    def __post_init__(self):
        if self.count < 0 or self.force_n < 0 or self.duration_s <= 0 or self.earliest_s < 0:
            raise ValueError("pushes need count >= 0, force_n >= 0, duration_s > 0, earliest_s >= 0")

    @property
    def impulse_n_s(self) -> float:
        return self.force_n * self.duration_s

    def to_dict(self) -> dict:
        return {**asdict(self), "impulse_n_s": round(self.impulse_n_s, 3)}


@dataclass(frozen=True)
class Push:
    step: int  # first control step the force acts on
    steps: int  # how many control steps it lasts
    force: tuple[float, float, float]  # world frame [N]


def push_schedule(config: PushConfig, rng: np.random.Generator, reference_steps: int,
                  control_period_s: float = rh5.CONTROL_PERIOD_S) -> list[Push]:
    """The episode's pushes, sorted by time (none when ``count`` is 0)."""
    if config.count == 0:
        return []
    first = int(round(config.earliest_s / control_period_s))
    last = max(first + 1, reference_steps)
    steps = max(1, int(round(config.duration_s / control_period_s)))
    pushes = []
    for start in sorted(rng.integers(first, last, config.count)):
        angle = rng.uniform(-np.pi, np.pi)
        force = (config.force_n * float(np.cos(angle)), config.force_n * float(np.sin(angle)), 0.0)
        pushes.append(Push(int(start), steps, force))
    return pushes
