"""Train/evaluation split over the *motions*: task parameters the other split never uses.

The object-colour split (``splits.py``) holds out what the robot sees; this one holds
out what it must do, so that no evaluation reference equals a training plan (the
paper scores against *unseen* OC reference trajectories).

Each family's parameters that shape its motion span a box, cut along every axis into
bands of a stated width. A parameter vector's band indices sum to an even number in
the training region and to an odd one in the evaluation region (a checkerboard), and
any vector within ``MARGIN`` of a band edge (a quarter of the band on each side)
belongs to neither. Two vectors of different regions then differ, along at least one
axis, by at least ``2 * MARGIN`` bands: ``TOLERANCE`` is that bound, and the
Chebyshev distance in band units (``parameter_distance``) measures it.

Band widths (each a motion one would call different):

=================  =====================================================
walk_forward       distance 0.2 m
side_walk          signed distance (left +) 0.2 m
stairs_up(_down)   distance to the stairs 0.3 m, rise 0.02 m, tread 0.03 m
turn               signed angle 0.1 rad (5.7 deg)
squat              CoM height 0.02 m
walk_around        goal x 0.5 m, goal y 0.5 m
=================  =====================================================
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

MARGIN = 0.25  # of a band, kept empty on each side of every band edge
TOLERANCE = 2 * MARGIN  # the least distance (in bands) between an eval and a train task
REGIONS = ("train", "eval")


@dataclass(frozen=True)
class Axis:
    """One banded coordinate of a family's parameters: ``value(params)`` in ``band`` units."""

    name: str
    band: float
    origin: float = 0.0
    unit: str = "m"

    def value(self, params: dict) -> float:
        if self.name == "signed_distance":
            return float(params["distance"]) * (1.0 if params.get("direction", "left") == "left" else -1.0)
        return float(params[self.name])

    def coordinate(self, params: dict) -> float:
        return (self.value(params) - self.origin) / self.band


AXES: dict[str, tuple[Axis, ...]] = {
    "walk_forward": (Axis("distance", 0.2),),
    "side_walk": (Axis("signed_distance", 0.2),),
    "stairs_up": (Axis("distance", 0.3), Axis("rise", 0.02, 0.08), Axis("tread", 0.03, 0.28)),
    "stairs_up_down": (Axis("distance", 0.3), Axis("rise", 0.02, 0.08), Axis("tread", 0.03, 0.28)),
    "turn": (Axis("angle", 0.1, unit="rad"),),
    "squat": (Axis("height", 0.02, 0.85),),
    "walk_around": (Axis("x", 0.5), Axis("y", 0.5)),
}


def coordinates(family: str, params: dict) -> np.ndarray:
    """The parameters' position in band units along each of the family's axes."""
    if family not in AXES:
        raise ValueError(f"unknown task family {family!r}; families are {list(AXES)}")
    return np.array([axis.coordinate(params) for axis in AXES[family]])


def region_of(family: str, params: dict) -> str | None:
    """``"train"``, ``"eval"``, or None inside a margin (used by neither split)."""
    c = coordinates(family, params)
    fraction = c - np.floor(c)
    if np.any(fraction < MARGIN) or np.any(fraction > 1.0 - MARGIN):
        return None
    return REGIONS[int(np.sum(np.floor(c))) % 2]


def parameter_distance(family: str, a: dict, b: dict) -> float:
    """Chebyshev distance in band units: the largest per-axis difference."""
    return float(np.max(np.abs(coordinates(family, a) - coordinates(family, b))))


def nearest_distance(family: str, params: dict, others: list[dict]) -> float:
    """Distance (band units) from ``params`` to the nearest of ``others`` (inf if none)."""
    if not others:
        return math.inf
    here = coordinates(family, params)
    there = np.array([coordinates(family, o) for o in others])
    return float(np.min(np.max(np.abs(there - here), axis=1)))
