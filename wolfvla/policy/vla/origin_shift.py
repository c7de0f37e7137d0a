"""``origin_shift_m``: training samples whose episode seems to have started elsewhere.

Why: the default reads the raw world pose and the tags' numbers, and what a walk needs is
their difference (how far the goal still is). On `small` it stops a step short where the
clone, handed the offset, does not; the guess this tests is that with 20 plans per family
the head learns a stop for each training distance instead of the difference. It did not
bear out: with 1 m of shifts walk-forward still stopped short, 56.4% over the seven tasks
against 57.2% (``benchmarks/results/small/vla_small.md``). Locomotion on this ground
does not change when the start moves along the task's own axis, so a sample may say the
robot started ``s`` metres behind where it did, and its goal ``s`` metres further: its
world position and its number both grow by ``s`` and the action stays the same. The head
then sees each state beside many numbers, and only the difference predicts the action.

Per family (the tags' semantics, ``processor_clone.Goal``): walk forward and both stairs
shift along x with ``distance``; side-walk along y with ``lateral``; walk-around along the
goal's bearing with ``distance``; turn and squat have no distance and shift freely in the
plane, with no number changed. ``s`` is drawn uniformly within ``+-origin_shift_m`` and so
that the number stays within its family's training range (and keeps its sign). Images
are untouched (the scene is where it was relative to the robot), and so are the words:
the plain numbers are the channel this teaches. Training only; closed loop is unchanged.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import torch

from wolfvla.policy.vla.language import NUMERIC_FIELDS, NUMERIC_SCALES, numeric_tag_values

ALONG = {"walk_forward": ("distance", None), "stairs_up": ("distance", None), "stairs_up_down": ("distance", None),
         "side_walk": ("lateral", math.pi / 2), "walk_around": ("distance", "bearing")}
FREE = ("turn", "squat")


@dataclass(frozen=True)
class OriginShifts:
    """Per sample row: the shift's direction in the world plane [N, 2] (unit, or zero for a
    free family), the numeric field it moves (-1: none), the allowed range of ``s`` [N, 2]
    and whether the family shifts freely in the plane."""

    direction: np.ndarray
    field: np.ndarray
    bounds: np.ndarray
    free: np.ndarray

    @classmethod
    def for_rows(cls, families: list[str], texts: list[str], limit: float) -> "OriginShifts":
        n = len(families)
        values = {t: numeric_tag_values(t) for t in dict.fromkeys(texts)}
        direction, field = np.zeros((n, 2)), np.full(n, -1)
        bounds, free = np.zeros((n, 2)), np.zeros(n, dtype=bool)
        ranges: dict[tuple[str, int], tuple[float, float]] = {}
        for family, text in zip(families, texts):
            if family in ALONG:
                k = NUMERIC_FIELDS.index(ALONG[family][0])
                low, high = ranges.get((family, k), (np.inf, -np.inf))
                ranges[family, k] = (min(low, values[text][k]), max(high, values[text][k]))
        for i, (family, text) in enumerate(zip(families, texts)):
            if family in FREE:
                free[i], bounds[i] = True, (-limit, limit)
                continue
            if family not in ALONG:
                continue
            name, angle = ALONG[family]
            k = NUMERIC_FIELDS.index(name)
            if angle == "bearing":
                angle = values[text][NUMERIC_FIELDS.index("angle")]
            angle = angle or 0.0
            direction[i], field[i] = (math.cos(angle), math.sin(angle)), k
            v = values[text][k]
            low, high = ranges[family, k]
            if v > 0:
                low = max(low, 0.0)
            elif v < 0:
                high = min(high, 0.0)
            bounds[i] = (max(-limit, low - v), min(limit, high - v))
        return cls(direction, field, bounds, free)

    def draw(self, rows: np.ndarray) -> tuple[torch.Tensor, torch.Tensor]:
        """(world-plane shift [B, 2] in metres, change of each numeric field's plain value
        [B, len(NUMERIC_FIELDS)]) for sample rows, drawn with torch's generator (so that a
        resumed run draws as an uninterrupted one)."""
        low, high = self.bounds[rows, 0], self.bounds[rows, 1]
        u = torch.rand(len(rows), 2, dtype=torch.float64).numpy()
        s = low + (high - low) * u[:, 0]
        plane = self.direction[rows] * s[:, None]
        free = self.free[rows]
        plane[free] = np.stack([s[free], low[free] + (high[free] - low[free]) * u[free, 1]], axis=1)
        numbers = np.zeros((len(rows), len(NUMERIC_FIELDS)))
        moved = self.field[rows] >= 0
        numbers[moved, self.field[rows][moved]] = s[moved] / np.asarray(NUMERIC_SCALES)[self.field[rows][moved]]
        return torch.from_numpy(plane).float(), torch.from_numpy(numbers).float()
