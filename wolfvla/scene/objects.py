"""Target and distractor objects: six types of thing, six colours."""

from __future__ import annotations

from dataclasses import asdict, dataclass

TARGET_TYPES = ("box", "cylinder", "sphere", "ground_marker", "single_staircase", "double_staircase")
OBJECT_TYPES = TARGET_TYPES[:4]  # free-standing objects (distractors are drawn from these)
STAIR_TYPES = TARGET_TYPES[4:]

COLOURS: dict[str, tuple[float, float, float, float]] = {
    "red": (0.85, 0.12, 0.12, 1.0),
    "green": (0.12, 0.68, 0.2, 1.0),
    "blue": (0.12, 0.28, 0.88, 1.0),
    "yellow": (0.95, 0.82, 0.08, 1.0),
    "purple": (0.58, 0.2, 0.75, 1.0),
    "orange": (1.0, 0.48, 0.05, 1.0),
}

# Sizes [m]: box edge, cylinder radius/height, sphere radius, marker radius.
BOX_HALF = 0.15
CYLINDER_RADIUS, CYLINDER_HALF_HEIGHT = 0.14, 0.25
SPHERE_RADIUS = 0.16
MARKER_RADIUS, MARKER_HALF_HEIGHT = 0.22, 0.002


@dataclass(frozen=True)
class SceneObject:
    """An object standing on the floor at (x, y)."""

    type: str
    colour: str
    x: float
    y: float

    def __post_init__(self):
        if self.type not in TARGET_TYPES:
            raise ValueError(f"unknown object type {self.type!r}; types are {TARGET_TYPES}")
        if self.colour not in COLOURS:
            raise ValueError(f"unknown colour {self.colour!r}; colours are {tuple(COLOURS)}")

    @property
    def combination(self) -> tuple[str, str]:
        return self.type, self.colour

    @property
    def footprint_radius(self) -> float:
        return {"box": BOX_HALF * 1.42, "cylinder": CYLINDER_RADIUS, "sphere": SPHERE_RADIUS,
                "ground_marker": MARKER_RADIUS}.get(self.type, 0.0)

    def to_dict(self) -> dict:
        return asdict(self)
