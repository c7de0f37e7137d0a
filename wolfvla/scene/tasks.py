"""Tasks: a scene and the skill parameters that solve it, sampled from a seed.

The target is placed in a cell of a 40 x 40 grid of (x, y) cells over a range that
fits the family (uniformly within the cell); the skill's parameters follow from the
placement (walk to 0.8 m in front of the target, side-step until it is straight
ahead, climb the staircase, turn to face it, ...). Horizon classes S, M, L split each
family's range of its main parameter (distance, angle, depth) into thirds.

Splits: the training and evaluation splits differ in the object-colour pairs that can
be targets (``splits.py``) *and* in the motions: a task's parameters must lie in its
split's region of ``parameter_split`` (interleaved bands with empty margins), so no
evaluation reference repeats a training plan. The parameters come from ``seed``; the
target's type and colour and the distractors from ``scene_seed`` (default: the same),
so one motion can be posed with and without distractors.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from wolfvla.ocp.skills import SKILLS, Skill, make_skill
from wolfvla.ocp.terrain import Staircase
from wolfvla.scene.objects import OBJECT_TYPES, SceneObject
from wolfvla.scene.parameter_split import region_of
from wolfvla.scene.spec import SceneSpec
from wolfvla.scene.splits import allowed, check_split, target_colours

GRID = 40
STANDOFF = 0.8  # feet midpoint to the target's centre at the end of a walk [m]; nearer, the
# target leaves the ego view (the 120 degree camera sees the floor from 1.07 m ahead)
HORIZONS = ("S", "M", "L")


@dataclass(frozen=True)
class Placement:
    """The family's placement ranges (target centre; first riser for stairs)."""

    x: tuple[float, float]
    y: tuple[float, float]
    target_types: tuple[str, ...]
    min_radius: float = 0.0  # cells nearer the robot than this are not used
    min_abs_y: float = 0.0

    def cell_position(self, i: int, j: int) -> tuple[float, float]:
        xs = np.linspace(*self.x, GRID)
        ys = np.linspace(*self.y, GRID)
        return float(xs[i]), float(ys[j])

    def position_in_cell(self, i: int, j: int, rng: np.random.Generator) -> tuple[float, float]:
        """A point drawn uniformly in cell (i, j) (cells are centred on the grid points;
        the outer half cells are clipped to the range)."""
        x, y = self.cell_position(i, j)
        hx, hy = (self.x[1] - self.x[0]) / (2 * (GRID - 1)), (self.y[1] - self.y[0]) / (2 * (GRID - 1))
        return (float(np.clip(x + rng.uniform(-hx, hx), *self.x)),
                float(np.clip(y + rng.uniform(-hy, hy), *self.y)))

    def usable(self, i: int, j: int) -> bool:
        x, y = self.cell_position(i, j)
        return math.hypot(x, y) >= self.min_radius and abs(y) >= self.min_abs_y


PLACEMENTS: dict[str, Placement] = {
    "walk_forward": Placement((1.1, 4.1), (-0.15, 0.15), OBJECT_TYPES),
    "side_walk": Placement((1.5, 3.0), (-1.5, 1.5), OBJECT_TYPES, min_abs_y=0.3),
    "stairs_up": Placement((0.4, 2.4), (-0.1, 0.1), ("single_staircase",)),
    "stairs_up_down": Placement((0.4, 2.4), (-0.1, 0.1), ("double_staircase",)),
    "turn": Placement((-3.0, -1.0), (-1.2, 1.2), OBJECT_TYPES),
    "squat": Placement((0.9, 2.0), (-0.4, 0.4), OBJECT_TYPES),
    "walk_around": Placement((-3.0, 3.0), (-3.0, 3.0), OBJECT_TYPES, min_radius=1.2),
}
assert set(PLACEMENTS) == set(SKILLS)


@dataclass(frozen=True)
class Task:
    scene: SceneSpec
    params: dict

    @property
    def family(self) -> str:
        return self.scene.family

    def skill(self) -> Skill:
        return make_skill(self.family, **self.params)

    @property
    def horizon(self) -> str:
        return horizon_of(self.family, self.params)

    def to_dict(self) -> dict:
        return {"scene": self.scene.to_dict(), "params": self.params, "horizon": self.horizon}


# -- horizons -------------------------------------------------------------------------------
def _main_quantity(family: str, params: dict) -> float:
    if family in ("walk_forward", "side_walk", "stairs_up", "stairs_up_down"):
        return float(params.get("distance", 0.0))
    if family == "turn":
        return abs(float(params.get("angle", math.pi)))
    if family == "squat":
        return 1.0968 - float(params.get("height", 0.9))  # how deep
    return math.hypot(params.get("x", 0.0), params.get("y", 0.0))


HORIZON_EDGES: dict[str, tuple[float, float]] = {
    # thirds of each family's range of its main quantity
    "walk_forward": (1.3, 2.3),  # distance [m], range 0.3..3.3
    "side_walk": (0.7, 1.1),  # distance [m], range 0.3..1.5
    "stairs_up": (1.07, 1.73),  # distance to the stairs [m], range 0.4..2.4
    "stairs_up_down": (1.07, 1.73),
    "turn": (2.557, 2.850),  # |angle| [rad], range 2.266..3.142 (targets behind: 130-180 deg)
    "squat": (0.147, 0.197),  # depth [m], range 0.097..0.247
    "walk_around": (1.4, 2.4),  # distance [m], range 0.4..3.4
}


def horizon_of(family: str, params: dict) -> str:
    low, high = HORIZON_EDGES[family]
    value = _main_quantity(family, params)
    return "S" if value < low else "M" if value < high else "L"


# -- sampling -------------------------------------------------------------------------------
def _params_for(family: str, x: float, y: float, rng: np.random.Generator) -> tuple[dict, Staircase | None]:
    if family == "walk_forward":
        return {"distance": round(x - STANDOFF, 4)}, None
    if family == "side_walk":
        return {"direction": "left" if y > 0 else "right", "distance": round(abs(y), 4)}, None
    if family in ("stairs_up", "stairs_up_down"):
        rise = round(float(rng.uniform(0.08, 0.15)), 3)
        tread = round(float(rng.uniform(0.28, 0.34)), 3)
        params = {"rise": rise, "tread": tread, "n_steps": 3, "distance": round(x, 4), "lateral": round(y, 4)}
        skill = make_skill(family, **params)
        return params, skill.staircase()
    if family == "turn":
        return {"angle": round(math.atan2(y, x), 4)}, None
    if family == "squat":
        return {"height": round(float(rng.uniform(0.85, 1.0)), 3)}, None
    if family == "walk_around":
        r = math.hypot(x, y)
        return {"x": round(x * (1 - STANDOFF / r), 4), "y": round(y * (1 - STANDOFF / r), 4)}, None
    raise ValueError(f"unknown task family {family!r}")


def _path(family: str, params: dict, target: SceneObject) -> np.ndarray:
    """Polyline (n x 2) the robot sweeps; distractors keep clear of it."""
    end = {"walk_forward": (params.get("distance", 0.0), 0.0),
           "side_walk": (0.0, math.copysign(params.get("distance", 0.0), 1 if params.get("direction") == "left" else -1)),
           "walk_around": (params.get("x", 0.0), params.get("y", 0.0))}.get(family, (0.0, 0.0))
    points = [(0.0, 0.0), end, (target.x, target.y)]
    if family in ("stairs_up", "stairs_up_down"):
        points.append((target.x + 2.5, target.y))
    return np.array(points)


def _distance_to_path(point: np.ndarray, path: np.ndarray) -> float:
    best = np.inf
    for a, b in zip(path[:-1], path[1:]):
        ab = b - a
        s = np.clip(np.dot(point - a, ab) / max(np.dot(ab, ab), 1e-12), 0.0, 1.0)
        best = min(best, float(np.linalg.norm(point - (a + s * ab))))
    return best


def sample_distractors(rng: np.random.Generator, count: int, target: SceneObject, path: np.ndarray,
                       split: str, clearance: float = 0.8, spacing: float = 0.7) -> tuple[SceneObject, ...]:
    """``count`` objects of other type/colour combinations, clear of the path and each other."""
    from wolfvla.scene.objects import COLOURS

    combos = [(k, c) for k in OBJECT_TYPES for c in COLOURS
              if (k, c) != target.combination and allowed(k, c, split, as_target=False)]
    placed: list[SceneObject] = []
    for _ in range(count):
        for _attempt in range(200):
            x, y = float(rng.uniform(-3.5, 4.5)), float(rng.uniform(-3.0, 3.0))
            point = np.array([x, y])
            if _distance_to_path(point, path) < clearance or np.hypot(x, y) < 1.0:
                continue
            if any(np.hypot(x - o.x, y - o.y) < spacing for o in (target, *placed)):
                continue
            kind, colour = combos[int(rng.integers(len(combos)))]
            placed.append(SceneObject(kind, colour, round(x, 3), round(y, 3)))
            break
    return tuple(placed)


def sample_task(family: str, seed: int, split: str = "train", distractors: int | None = None,
                horizon: str | None = None, scene_seed: int | None = None) -> Task:
    """A task of the family: from ``seed`` the grid cell, the point in it and the skill's
    parameters (in the split's parameter region, of horizon ``horizon`` if given); from
    ``scene_seed`` (default ``seed``) the target's type and colour (the split's pairs)
    and ``distractors`` objects (None: 0-3 at random)."""
    if family not in PLACEMENTS:
        raise ValueError(f"unknown task family {family!r}; choose one of {', '.join(PLACEMENTS)}")
    check_split(split)
    if horizon is not None and horizon not in HORIZONS:
        raise ValueError(f"unknown horizon {horizon!r}; horizons are {HORIZONS}")
    rng = np.random.default_rng(seed)
    placement = PLACEMENTS[family]
    for _ in range(20_000):
        i, j = int(rng.integers(GRID)), int(rng.integers(GRID))
        if not placement.usable(i, j):
            continue
        x, y = placement.position_in_cell(i, j, rng)
        params, staircase = _params_for(family, x, y, rng)
        if region_of(family, params) != split:
            continue
        if horizon is None or horizon_of(family, params) == horizon:
            break
    else:
        raise RuntimeError(f"no task of {family} in horizon {horizon} and the {split} region")
    scene_rng = np.random.default_rng(seed if scene_seed is None else scene_seed)
    kind = placement.target_types[int(scene_rng.integers(len(placement.target_types)))]
    colours = target_colours(kind, split)
    colour = colours[int(scene_rng.integers(len(colours)))]
    target = SceneObject(kind, colour, round(x, 4), round(y, 4))
    count = int(scene_rng.integers(0, 4)) if distractors is None else int(distractors)
    others = sample_distractors(scene_rng, count, target, _path(family, params, target), split)
    scene = SceneSpec(family=family, target=target, distractors=others, staircase=staircase, split=split,
                      seed=seed, grid_cell=(i, j))
    return Task(scene, params)


def scene_for_params(family: str, params: dict, seed: int = 0, split: str = "train",
                     distractors: int = 0) -> SceneSpec:
    """A scene consistent with given skill parameters (target where the motion leads);
    the target's type and colour and the distractors come from the seed."""
    skill = make_skill(family, **params)
    p = skill.params()
    rng = np.random.default_rng(seed)
    placement = PLACEMENTS[family]
    kind = placement.target_types[int(rng.integers(len(placement.target_types)))]
    colour = target_colours(kind, split)[int(rng.integers(len(target_colours(kind, split))))]
    staircase = None
    if family == "walk_forward":
        x, y = p["distance"] + STANDOFF, 0.0
    elif family == "side_walk":
        x, y = 2.0, p["distance"] * (1 if p["direction"] == "left" else -1)
    elif family in ("stairs_up", "stairs_up_down"):
        staircase = skill.staircase()
        x, y = staircase.start_x, staircase.center_y
    elif family == "turn":
        x, y = 2.0 * math.cos(p["angle"]), 2.0 * math.sin(p["angle"])
    elif family == "squat":
        x, y = 1.2, 0.0
    else:
        r = math.hypot(p["x"], p["y"])
        x, y = p["x"] * (1 + STANDOFF / r), p["y"] * (1 + STANDOFF / r)
    target = SceneObject(kind, colour, round(x, 4), round(y, 4))
    others = sample_distractors(rng, distractors, target, _path(family, p, target), split)
    return SceneSpec(family=family, target=target, distractors=others, staircase=staircase, split=split, seed=seed)


def showcase_scene(kind: str, colour: str, distance: float = 1.6) -> SceneSpec:
    """One object (or a staircase with its first riser at ``distance`` - 0.3 m) straight
    ahead of the robot: the scene of a catalogue picture."""
    if kind in ("single_staircase", "double_staircase"):
        family = "stairs_up" if kind == "single_staircase" else "stairs_up_down"
        staircase = make_skill(family, distance=distance - 0.3).staircase()
        return SceneSpec(family, SceneObject(kind, colour, staircase.start_x, 0.0), staircase=staircase)
    return SceneSpec("walk_forward", SceneObject(kind, colour, distance, 0.0))
