"""Skills: each task family is a parameter dataclass that writes a phase plan.

All plans start from the standing robot with its feet midpoint at the origin, facing
+x (the scenes place targets relative to that). Footsteps respect what RH5 can do: at
most 45 degrees of yaw per step pair (its hip yaw range is +-0.73 rad, its torso yaw
effort 23 Nm, ``robots/rh5/rh5.xml``), stairs of at most 0.20 m rise (the knees reach
their 325 Nm limit there; ``wolfvla.ocp.terrain.Staircase`` refuses higher ones,
``tests/ocp/test_skills.py``), both feet on every tread (step-to gait on stairs).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields

import numpy as np

from wolfvla.ocp.phases import CoMMove, DoubleSupport, FootPose, Hold, Phase, Step
from wolfvla.ocp.terrain import FlatGround, Staircase, Terrain

# Sole centre to the front edge of the foot box (robots/rh5: box half length 0.11 m).
FOOT_FRONT = 0.11


@dataclass(frozen=True)
class Gait:
    """Timing in 30 ms knots and footstep geometry shared by the skills."""

    step_knots: int = 25
    double_support_knots: int = 6
    start_knots: int = 10
    hold_knots: int = 15
    stair_step_knots: int = 36
    clearance: float = 0.06
    stair_clearance: float = 0.05
    feet_width: float = 0.2209  # standing distance between the soles (the keyframe's)
    standing_com_height: float = 1.0968  # the keyframe's CoM above the soles


class Skill:
    """Base of the family parameter classes: ``plan()`` gives phases and terrain."""

    family: str = ""

    def plan(self, gait: Gait = Gait()) -> tuple[list[Phase], Terrain]:
        raise NotImplementedError

    def params(self) -> dict:
        return asdict(self)


def _check(condition: bool, message: str) -> None:
    if not condition:
        raise ValueError(message)


# -- footstep helpers -------------------------------------------------------------------------
def _feet_at(mid: np.ndarray, heading: float, width: float, z: float = 0.0) -> dict[str, FootPose]:
    side = np.array([-np.sin(heading), np.cos(heading)]) * width / 2
    return {
        "left": FootPose(mid[0] + side[0], mid[1] + side[1], z, heading),
        "right": FootPose(mid[0] - side[0], mid[1] - side[1], z, heading),
    }


def _walk(phases: list[Phase], start_mid: np.ndarray, heading: float, distance: float,
          step_length: float, gait: Gait, first: str = "right") -> np.ndarray:
    """Alternating steps along ``heading``: each step puts the swing foot ``step_length``
    ahead of the other; a last step closes the feet side by side. Returns the new midpoint."""
    if distance <= 1e-9:
        return start_mid
    n = max(1, math.ceil(distance / step_length - 1e-9))
    length = distance / n
    direction = np.array([np.cos(heading), np.sin(heading)])
    swing = first
    for i in range(1, n + 1):
        mid = start_mid + direction * length * i
        target = _feet_at(mid, heading, gait.feet_width)[swing]
        if phases and not isinstance(phases[-1], DoubleSupport):
            phases.append(DoubleSupport(gait.double_support_knots))
        phases += [Step(swing, target, gait.step_knots, gait.clearance)]
        swing = "left" if swing == "right" else "right"
    end = start_mid + direction * distance
    phases += [DoubleSupport(gait.double_support_knots),
               Step(swing, _feet_at(end, heading, gait.feet_width)[swing], gait.step_knots, gait.clearance)]
    return end


def _turn(phases: list[Phase], mid: np.ndarray, heading: float, angle: float, gait: Gait) -> float:
    """Turn in place by ``angle`` in step pairs of at most 45 degrees. Returns the heading."""
    if abs(angle) < 1e-9:
        return heading
    pairs = max(1, math.ceil(abs(angle) / math.radians(45.0) - 1e-9))
    first, second = ("left", "right") if angle > 0 else ("right", "left")
    for k in range(1, pairs + 1):
        new_heading = heading + angle * k / pairs
        targets = _feet_at(mid, new_heading, gait.feet_width)
        for swing in (first, second):
            if phases and not isinstance(phases[-1], DoubleSupport):
                phases.append(DoubleSupport(gait.double_support_knots))
            phases.append(Step(swing, targets[swing], gait.step_knots, gait.clearance))
    return heading + angle


def _step_to(phases: list[Phase], mid: np.ndarray, z: float, gait: Gait) -> None:
    """Right foot to the new level, left foot joins it (both feet on every tread)."""
    targets = _feet_at(mid, 0.0, gait.feet_width, z)
    for swing in ("right", "left"):
        phases += [DoubleSupport(gait.double_support_knots),
                   Step(swing, targets[swing], gait.stair_step_knots, gait.stair_clearance)]


def _climb(phases: list[Phase], stairs: Staircase, gait: Gait) -> None:
    """Step-to gait over every level of the staircase, in walking order."""
    for x_center, z in stairs.tread_centers():
        _step_to(phases, np.array([x_center, stairs.center_y]), z, gait)


def _approach(phases: list[Phase], stairs: Staircase, gait: Gait) -> None:
    """Walk up to the first riser, stopping with the toes 5 cm before it."""
    approach = stairs.start_x - FOOT_FRONT - 0.05
    if approach > 0.05:
        _walk(phases, np.zeros(2), 0.0, approach, 0.25, gait)


def _start(gait: Gait) -> list[Phase]:
    return [DoubleSupport(gait.start_knots)]


def _stop(phases: list[Phase], gait: Gait) -> list[Phase]:
    return phases + [Hold(gait.hold_knots)]


# -- the families ------------------------------------------------------------------------------
@dataclass(frozen=True)
class WalkForward(Skill):
    """Walk ``distance`` metres straight ahead and stop, feet side by side."""

    distance: float = 1.0
    step_length: float = 0.25
    family = "walk_forward"

    def __post_init__(self):
        _check(0.1 <= self.distance <= 6.0, f"distance {self.distance} m outside [0.1, 6.0]")
        _check(0.05 <= self.step_length <= 0.3, f"step_length {self.step_length} m outside [0.05, 0.3]")

    def plan(self, gait: Gait = Gait()):
        phases = _start(gait)
        _walk(phases, np.zeros(2), 0.0, self.distance, self.step_length, gait)
        return _stop(phases, gait), FlatGround()


@dataclass(frozen=True)
class SideWalk(Skill):
    """Side-step ``distance`` metres to the left or right: the lead foot steps out,
    the other follows."""

    direction: str = "left"
    distance: float = 0.6
    step_width: float = 0.15
    family = "side_walk"

    def __post_init__(self):
        _check(self.direction in ("left", "right"), f"direction must be left or right, got {self.direction!r}")
        _check(0.05 <= self.distance <= 3.0, f"distance {self.distance} m outside [0.05, 3.0]")
        _check(0.05 <= self.step_width <= 0.2, f"step_width {self.step_width} m outside [0.05, 0.2]")

    def plan(self, gait: Gait = Gait()):
        phases = _start(gait)
        sign = 1.0 if self.direction == "left" else -1.0
        lead, trail = (("left", "right") if sign > 0 else ("right", "left"))
        n = max(1, math.ceil(self.distance / self.step_width - 1e-9))
        for i in range(1, n + 1):
            mid = np.array([0.0, sign * self.distance * i / n])
            targets = _feet_at(mid, 0.0, gait.feet_width)
            for swing in (lead, trail):
                if not isinstance(phases[-1], DoubleSupport):
                    phases.append(DoubleSupport(gait.double_support_knots))
                phases.append(Step(swing, targets[swing], gait.step_knots, gait.clearance))
        return _stop(phases, gait), FlatGround()


@dataclass(frozen=True)
class StairsUp(Skill):
    """Walk ``distance`` metres to a staircase (its first riser) and climb its ``n_steps``;
    ``lateral``: the staircase's centre line is that far to the left (the first step up
    takes the offset)."""

    rise: float = 0.10
    tread: float = 0.30
    n_steps: int = 3
    distance: float = 0.6
    lateral: float = 0.0
    family = "stairs_up"

    def __post_init__(self):
        _check(0.3 <= self.distance <= 6.0, f"distance {self.distance} m to the stairs outside [0.3, 6.0]")
        _check(abs(self.lateral) <= 0.15, f"lateral offset {self.lateral} m of the stairs outside [-0.15, 0.15]")
        self.staircase()  # validates rise, tread, n_steps

    def staircase(self) -> Staircase:
        return Staircase(start_x=self.distance, rise=self.rise, tread=self.tread, n_up=self.n_steps,
                         n_down=0, landing=max(0.6, self.tread), center_y=self.lateral)

    def plan(self, gait: Gait = Gait()):
        stairs = self.staircase()
        phases = _start(gait)
        _approach(phases, stairs, gait)
        _climb(phases, stairs, gait)
        return _stop(phases, gait), stairs


@dataclass(frozen=True)
class StairsUpDown(StairsUp):
    """Walk to a double staircase, climb its ``n_steps`` up, cross the top and go down again."""

    family = "stairs_up_down"

    def staircase(self) -> Staircase:
        return Staircase(start_x=self.distance, rise=self.rise, tread=self.tread, n_up=self.n_steps,
                         n_down=self.n_steps, landing=self.tread, center_y=self.lateral)

    def plan(self, gait: Gait = Gait()):
        stairs = self.staircase()
        phases = _start(gait)
        _approach(phases, stairs, gait)
        _climb(phases, stairs, gait)
        # off the last riser onto the floor, the heels 5 cm clear of it
        _step_to(phases, np.array([stairs.end_x + 0.05 + FOOT_FRONT, stairs.center_y]), 0.0, gait)
        return _stop(phases, gait), stairs


@dataclass(frozen=True)
class Turn(Skill):
    """Turn in place by ``angle`` radians (positive: to the left)."""

    angle: float = math.pi
    family = "turn"

    def __post_init__(self):
        _check(math.radians(10) <= abs(self.angle) <= 2 * math.pi,
               f"turn angle {self.angle} rad outside 10 degrees .. 2 pi in magnitude")

    def plan(self, gait: Gait = Gait()):
        phases = _start(gait)
        _turn(phases, np.zeros(2), 0.0, self.angle, gait)
        return _stop(phases, gait), FlatGround()


@dataclass(frozen=True)
class Squat(Skill):
    """Lower the CoM to ``height`` metres above the floor, hold, stand up again."""

    height: float = 0.90
    down_knots: int = 40
    bottom_knots: int = 15
    family = "squat"

    def __post_init__(self):
        _check(0.80 <= self.height <= 1.05, f"squat CoM height {self.height} m outside [0.80, 1.05] "
                                            "(standing: 1.097 m)")

    def plan(self, gait: Gait = Gait()):
        phases: list[Phase] = _start(gait) + [
            CoMMove(self.down_knots, com_height=self.height),
            CoMMove(self.bottom_knots, com_height=self.height),  # hold the bottom
            CoMMove(self.down_knots, com_height=gait.standing_com_height),
        ]
        return _stop(phases, gait), FlatGround()


@dataclass(frozen=True)
class WalkAround(Skill):
    """Reach (x, y) on the floor: turn toward it, walk there, stop."""

    x: float = 1.0
    y: float = 1.0
    step_length: float = 0.25
    family = "walk_around"

    def __post_init__(self):
        distance = math.hypot(self.x, self.y)
        _check(0.3 <= distance <= 6.0, f"target at {distance:.2f} m outside [0.3, 6.0]")

    def plan(self, gait: Gait = Gait()):
        phases = _start(gait)
        heading = math.atan2(self.y, self.x)
        if abs(heading) > math.radians(5):  # smaller offsets are taken by the walk's first step
            _turn(phases, np.zeros(2), 0.0, heading, gait)
        _walk(phases, np.zeros(2), heading, math.hypot(self.x, self.y), self.step_length, gait)
        return _stop(phases, gait), FlatGround()


SKILLS: dict[str, type[Skill]] = {
    cls.family: cls for cls in (WalkForward, SideWalk, StairsUp, StairsUpDown, Turn, Squat, WalkAround)
}


# Quick instances of every family (seconds to solve): tests, notebooks in smoke mode.
SMALL_PARAMS: dict[str, dict] = {
    "walk_forward": {"distance": 0.5},
    "side_walk": {"direction": "left", "distance": 0.15},
    "stairs_up": {"n_steps": 1, "distance": 0.3},
    "stairs_up_down": {"n_steps": 1, "distance": 0.3},
    "turn": {"angle": math.pi / 4},
    "squat": {"height": 0.95},
    "walk_around": {"x": 0.5, "y": 0.3},
}


def make_skill(family: str, **params) -> Skill:
    """The family's parameter object; unknown families or parameters raise ValueError."""
    if family not in SKILLS:
        raise ValueError(f"unknown task family {family!r}; choose one of {', '.join(SKILLS)}")
    cls = SKILLS[family]
    names = {f.name: f for f in fields(cls)}
    unknown = set(params) - set(names)
    if unknown:
        raise ValueError(f"unknown parameter(s) {sorted(unknown)} for {family}; "
                         f"parameters are {sorted(names)}")
    converted = {}
    for name, value in params.items():
        kind = type(names[name].default)
        try:
            converted[name] = kind(value) if not isinstance(value, kind) else value
        except (TypeError, ValueError):
            raise ValueError(f"{family}: parameter {name}={value!r} is not a {kind.__name__}") from None
    return cls(**converted)
