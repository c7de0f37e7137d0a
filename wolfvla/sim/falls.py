"""Fall detection: the base dropped too low or the torso tilted too far."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin


@dataclass(frozen=True)
class FallCriteria:
    """A state counts as fallen below ``min_base_height_m`` (relative to the ground
    under the robot) or beyond ``max_tilt_deg`` between the base z axis and vertical."""

    min_base_height_m: float = 0.55
    max_tilt_deg: float = 45.0

    def tilt_deg(self, q: np.ndarray) -> float:
        rot = pin.Quaternion(np.asarray(q[3:7])).toRotationMatrix()
        return float(np.degrees(np.arccos(np.clip(rot[2, 2], -1.0, 1.0))))

    def fallen(self, q: np.ndarray, ground_height_m: float = 0.0) -> bool:
        return bool(q[2] - ground_height_m < self.min_base_height_m or self.tilt_deg(q) > self.max_tilt_deg)
