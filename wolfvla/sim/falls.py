"""Fall detection: the base dropped too low or the torso tilted too far."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class FallCriteria:
    """A state counts as fallen below ``min_base_height_m`` (relative to the ground
    under the robot) or beyond ``max_tilt_deg`` between the base z axis and vertical."""

    min_base_height_m: float = 0.55
    max_tilt_deg: float = 45.0

    def tilt_deg(self, q: np.ndarray) -> float:
        # the (2, 2) entry of pin.Quaternion(q[3:7]).toRotationMatrix() as Eigen computes it,
        # without building the quaternion (this runs every control step)
        x, y = float(q[3]), float(q[4])
        return math.degrees(math.acos(min(max(1.0 - (2.0 * x * x + 2.0 * y * y), -1.0), 1.0)))

    def fallen(self, q: np.ndarray, ground_height_m: float = 0.0, tilt_deg: float | None = None) -> bool:
        """``tilt_deg``: ``self.tilt_deg(q)`` when the caller has it already."""
        if q[2] - ground_height_m < self.min_base_height_m:
            return True
        return bool((self.tilt_deg(q) if tilt_deg is None else tilt_deg) > self.max_tilt_deg)
