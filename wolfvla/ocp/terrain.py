"""Ground geometry shared by the OCP (foot targets, clearance checks) and the scenes.

A staircase here is the same object the scene builder turns into MuJoCo boxes, so the
stairs the robot plans on are the stairs it walks on.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np


@dataclass(frozen=True)
class Staircase:
    """Steps along +x starting at ``start_x`` (the first riser).

    n_up steps of ``rise`` and ``tread``; for a double staircase a top landing of
    ``landing`` metres, then n_down steps down again. The last step up extends
    ``landing`` metres when there is no way down (a platform to stand on).
    """

    start_x: float
    rise: float = 0.10
    tread: float = 0.30
    n_up: int = 3
    n_down: int = 0
    landing: float = 0.60
    width: float = 1.2
    center_y: float = 0.0

    def __post_init__(self):
        if not 0.0 < self.rise <= 0.20:
            raise ValueError(f"stair rise {self.rise} m outside (0, 0.20]: RH5's knees reach "
                             "their torque limit at 0.20 m")
        if not 0.24 <= self.tread <= 0.6:
            raise ValueError(f"stair tread {self.tread} m outside [0.24, 0.6]: the foot is 0.22 m long")
        if self.n_up < 1 or self.n_down < 0:
            raise ValueError("need n_up >= 1 and n_down >= 0")
        if self.start_x < 0.2:
            raise ValueError("the first riser must be at least 0.2 m ahead")

    # -- geometry ----------------------------------------------------------------------
    def blocks(self) -> list[tuple[float, float, float]]:
        """(x_start, x_end, height) of every level above the floor, in walking order."""
        out = []
        x = self.start_x
        for i in range(1, self.n_up + 1):
            length = self.tread if (i < self.n_up) else self.landing
            out.append((x, x + length, i * self.rise))
            x += length
        for i in range(self.n_down - 1, 0, -1):
            out.append((x, x + self.tread, i * self.rise))
            x += self.tread
        return out

    @property
    def end_x(self) -> float:
        return self.blocks()[-1][1]

    def tread_centers(self) -> list[tuple[float, float]]:
        """(x, z) of the middle of every tread, the landing's first tread-length included."""
        out = []
        for x0, x1, z in self.blocks():
            length = min(x1 - x0, self.tread)
            out.append((x0 + length / 2, z))
        return out

    def height(self, x, y=None) -> np.ndarray:
        """Ground height under (x, y) (vectorised over x; y ignored beyond the width)."""
        x = np.asarray(x, dtype=float)
        h = np.zeros_like(x)
        for x0, x1, z in self.blocks():
            h = np.where((x >= x0) & (x < x1), z, h)
        if y is not None:
            h = np.where(np.abs(np.asarray(y) - self.center_y) <= self.width / 2, h, 0.0)
        return h

    def to_dict(self) -> dict:
        return asdict(self)


@dataclass(frozen=True)
class FlatGround:
    def height(self, x, y=None) -> np.ndarray:
        return np.zeros_like(np.asarray(x, dtype=float))

    def to_dict(self) -> dict:
        return {}


Terrain = FlatGround | Staircase
