"""A task is a list of typed phases; ``builder.py`` turns the list into a shooting problem.

Phases describe *what* happens (which foot moves where, where the CoM goes); the
builder decides *how* (contact models, cost terms, references), so a skill is only a
phase plan. Foot poses are planar: position (x, y, z) of the sole and yaw.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

FEET = ("left", "right")


@dataclass(frozen=True)
class FootPose:
    """Sole frame placement: position of the sole centre and heading (rad)."""

    x: float
    y: float
    z: float = 0.0
    yaw: float = 0.0

    @property
    def position(self) -> np.ndarray:
        return np.array([self.x, self.y, self.z])

    def rotation(self) -> np.ndarray:
        c, s = np.cos(self.yaw), np.sin(self.yaw)
        return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


@dataclass(frozen=True)
class DoubleSupport:
    """Both feet on the ground for ``knots`` x 30 ms; the CoM moves to its next target.

    ``com_height``: CoM height above the mean sole height at the end of the phase
    (None keeps the previous target). The horizontal target is chosen by the builder:
    toward the next stance foot if a step follows, else between the feet.
    """

    knots: int
    com_height: float | None = None


@dataclass(frozen=True)
class CoMMove(DoubleSupport):
    """Both feet down while the CoM moves to ``com_height`` (a squat going down or up)."""

    def __post_init__(self):
        if self.com_height is None:
            raise ValueError("a CoM move needs a target com_height")


@dataclass(frozen=True)
class Step:
    """Single support: ``swing`` foot travels to ``target`` in ``knots`` x 30 ms, lifted
    ``clearance`` above the higher of its start and end; a touchdown impulse closes it."""

    swing: str
    target: FootPose
    knots: int
    clearance: float = 0.06

    def __post_init__(self):
        if self.knots < 4:
            raise ValueError("a step needs at least 4 knots")
        if self.swing not in FEET:
            raise ValueError(f"swing foot must be one of {FEET}, got {self.swing!r}")

    @property
    def stance(self) -> str:
        return "right" if self.swing == "left" else "left"


@dataclass(frozen=True)
class Hold:
    """Both feet down, the robot brought to rest with its CoM between the feet; ends a plan."""

    knots: int


Phase = DoubleSupport | CoMMove | Step | Hold


def total_knots(phases: list[Phase]) -> int:
    return sum(p.knots for p in phases)
