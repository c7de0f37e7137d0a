"""When a task is accomplished: success rules judged on the measured MuJoCo state.

Each family states a goal against the episode's OC reference:

* walk_forward, side_walk, walk_around: the feet midpoint within ``position_tol_m`` of
  the reference's end and the feet's heading within ``yaw_tol_deg`` of its end heading;
* turn: the same (heading and place of the reference's end);
* squat: down to ``squat_depth_fraction`` of the reference's depth first, then up again
  within ``stand_tol_m`` of the start height;
* stairs_up: every level reached in order (both soles on a tread, inside its x *and*
  y extent, at its height), both soles on the top tread now; stairs_up_down: the same
  and then both soles on the floor past the stairs.

A goal *counts* when it is met while the robot is upright (base no more than
``upright_drop_m`` below its standing height over the ground under it, torso tilt
below ``upright_tilt_deg``) and still (base linear and angular speed and every joint
speed below their bounds); the task is *solved* once the goal, having counted, keeps
holding (within the tolerances, upright) for ``dwell_s``, or until the episode ends
without a fall. A robot that meets the goal and then falls, or only starts to, fails.
Soft success (the paper's SSR) is the fraction of the stair levels reached.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from wolfvla.ocp.feasibility import terrain_from_dict
from wolfvla.ocp.terrain import Staircase
from wolfvla.robot import rh5_constants as rh5
from wolfvla.robot.model import RobotModel
from wolfvla.robot.state import yaw_of
from wolfvla.sim.falls import FallCriteria
from wolfvla.trajectory import Trajectory


PLACE_GOALS = ("walk_forward", "side_walk", "walk_around", "turn")  # a place and a heading to end at


@dataclass(frozen=True)
class SuccessCriteria:
    """Tolerances of the goals, of being still, and the dwell that makes success hold."""

    position_tol_m: float = 0.15
    yaw_tol_deg: float = 15.0
    still_speed_m_s: float = 0.15
    still_angular_rad_s: float = 0.3
    still_joint_rad_s: float = 0.5
    sole_tol_m: float = 0.03
    squat_depth_fraction: float = 0.8
    stand_tol_m: float = 0.03
    upright_drop_m: float = 0.10
    upright_tilt_deg: float = 20.0
    dwell_s: float = 1.0
    falls: FallCriteria = field(default_factory=FallCriteria)

    def __post_init__(self):
        if self.dwell_s < 0 or self.position_tol_m <= 0 or self.yaw_tol_deg <= 0:
            raise ValueError("need dwell_s >= 0 and positive tolerances")


def heading_of_feet(rotations: list[np.ndarray]) -> float:
    yaws = [yaw_of(r) for r in rotations]
    return float(math.atan2(np.mean(np.sin(yaws)), np.mean(np.cos(yaws))))


def stair_levels(stairs: Staircase, family: str) -> list[tuple[float, float, float]]:
    """The objectives of a stair task: (x0, x1, height) of each level, the floor past the
    stairs last for up-and-down."""
    levels = list(stairs.blocks())
    if family == "stairs_up_down":
        levels.append((stairs.end_x, stairs.end_x + 5.0, 0.0))
    return levels


class _Sole(NamedTuple):
    """A sole's place in the world: its position and the first column of its rotation
    (``r00``, ``r10``: what its heading needs), as floats."""

    x: float
    y: float
    z: float
    r00: float
    r10: float


def is_still(v: np.ndarray, criteria: SuccessCriteria) -> bool:
    """Base linear and angular speed and every joint speed below their bounds."""
    return bool(np.linalg.norm(v[:3]) < criteria.still_speed_m_s
                and np.linalg.norm(v[3:6]) < criteria.still_angular_rad_s
                and np.max(np.abs(v[6:])) < criteria.still_joint_rad_s)


class SuccessTracker:
    """Feed it the measured state every control step (``update``) and ``finish`` it when
    the episode ends; ``succeeded`` says whether the task was solved."""

    def __init__(self, robot: RobotModel, reference: Trajectory, criteria: SuccessCriteria = SuccessCriteria(),
                 control_period_s: float = rh5.CONTROL_PERIOD_S):
        self.model = robot.pin_model
        self.data = self.model.createData()
        self.criteria = criteria
        self.family = reference.family
        self.terrain = terrain_from_dict(reference.terrain)
        self.goal_mid = reference.feet_ref[-1, :, :2].mean(axis=0)
        self._goal_xy = tuple(self.goal_mid.tolist())
        self.goal_yaw = float(np.arctan2(np.mean(np.sin(reference.feet_ref[-1, :, 3])),
                                         np.mean(np.cos(reference.feet_ref[-1, :, 3]))))
        self.start_z = float(reference.q[0, 2])
        self.squat_z = float(reference.q[:, 2].min())
        self.levels = stair_levels(self.terrain, self.family) if isinstance(self.terrain, Staircase) else []
        self.dwell_steps = int(round(criteria.dwell_s / control_period_s))
        self.feet_ids = [self.model.getFrameId(rh5.FEET_SITES[f]) for f in ("left", "right")]
        # the terrain's numbers, taken once (update runs every control step)
        stairs = self.terrain if isinstance(self.terrain, Staircase) else None
        self._blocks = stairs.blocks() if stairs is not None else []
        self._half_width = stairs.width / 2 if stairs is not None else math.inf
        self._center_y = stairs.center_y if stairs is not None else 0.0
        self.steps = 0
        self.reached = 0  # stair levels reached in order
        self.squatted = False
        self.fell = False
        self.succeeded = False
        self.goal_counted_at: int | None = None  # first step the goal counted (met while still)
        self.holding_since: int | None = None  # start of the current hold, None when not holding
        self._last_state: tuple[np.ndarray, np.ndarray] | None = None  # the last judged (q, v)

    # -- geometry ------------------------------------------------------------------------------
    def _ground(self, x: float, y: float) -> float:
        """``self.terrain.height`` at one point, with floats instead of arrays (the same
        number: the height of the last level whose x extent holds the point, 0 beside the
        stairs)."""
        height = 0.0
        for x0, x1, z in self._blocks:
            if x0 <= x < x1:
                height = z
        return height if abs(y - self._center_y) <= self._half_width else 0.0

    def _soles(self, q) -> list[_Sole]:
        """The left and right sole from Pinocchio's forward kinematics (the two frames
        only: their placements are those framesForwardKinematics gives)."""
        pin.forwardKinematics(self.model, self.data, q)
        soles = []
        for i in self.feet_ids:
            placement = pin.updateFramePlacement(self.model, self.data, i).homogeneous.tolist()
            (r00, _, _, x), (r10, _, _, y), (_, _, _, z), _ = placement
            soles.append(_Sole(x, y, z, r00, r10))
        return soles

    def _on(self, soles, x0, x1, z) -> bool:
        tol = self.criteria.sole_tol_m
        return all(x0 - 0.02 <= s.x <= x1 + 0.02 and abs(s.y - self._center_y) <= self._half_width
                   and abs(s.z - z) < tol for s in soles)

    def _heading_offset_deg(self, soles) -> float:
        """The feet's heading (``heading_of_feet``) less the goal's, wrapped (``wrap_angle``),
        in degrees: the same formulas on floats, with math's functions instead of numpy's
        (which may differ from them in the last bit)."""
        left, right = soles
        yaw_left, yaw_right = math.atan2(left.r10, left.r00), math.atan2(right.r10, right.r00)
        yaw = math.atan2((math.sin(yaw_left) + math.sin(yaw_right)) / 2,
                         (math.cos(yaw_left) + math.cos(yaw_right)) / 2)
        error = yaw - self.goal_yaw
        return math.degrees(math.atan2(math.sin(error), math.cos(error)))

    def _heading_error_deg(self, soles) -> float:
        """How far the feet's heading is from the goal's, in degrees."""
        return abs(self._heading_offset_deg(soles))

    def _distance_to_goal(self, soles) -> float:
        """How far the feet midpoint is from the goal's [m]."""
        left, right = soles
        goal_x, goal_y = self._goal_xy
        return math.hypot((left.x + right.x) / 2 - goal_x, (left.y + right.y) / 2 - goal_y)

    def _goal(self, q, soles) -> bool:
        """Is the family's goal met at this instant (tolerances only, not stillness)?"""
        c = self.criteria
        if self.family in PLACE_GOALS:
            return bool(self._heading_error_deg(soles) < c.yaw_tol_deg
                        and self._distance_to_goal(soles) < c.position_tol_m)
        if self.family == "squat":
            return self.squatted and abs(q[2] - self.start_z) < c.stand_tol_m
        if self.family in ("stairs_up", "stairs_up_down"):
            return self.reached == len(self.levels) and self._on(soles, *self.levels[-1])
        raise ValueError(f"unknown task family {self.family!r}")

    # -- per step ------------------------------------------------------------------------------
    def update(self, q: np.ndarray, v: np.ndarray) -> bool:
        """Judge one measured state; True once the task is solved (the episode may end)."""
        c = self.criteria
        self.steps += 1
        if self.fell or self.succeeded:
            return self.succeeded
        self._last_state = (q, v)
        base = q[:7].tolist()  # the free flyer's pose as floats, quicker to read than numpy's
        ground = self._ground(base[0], base[1])
        tilt = c.falls.tilt_deg(base)
        if c.falls.fallen(base, ground, tilt):
            self.fell = True
            self.holding_since = None
            return False
        soles = self._soles(q)
        while self.reached < len(self.levels) and self._on(soles, *self.levels[self.reached]):
            self.reached += 1
        if self.family == "squat":
            depth = self.start_z - self.squat_z
            self.squatted = self.squatted or q[2] <= self.start_z - c.squat_depth_fraction * depth
        upright = base[2] - ground >= self.start_z - c.upright_drop_m and tilt < c.upright_tilt_deg
        goal = upright and self._goal(q, soles)
        if self.holding_since is None:
            if goal and is_still(v, c):
                self.holding_since = self.steps
                self.goal_counted_at = self.goal_counted_at or self.steps
        elif not goal:
            self.holding_since = None
        if self.holding_since is not None and self.steps - self.holding_since >= self.dwell_steps:
            self.succeeded = True
        return self.succeeded

    def finish(self) -> bool:
        """The episode ended (time limit): a goal still holding since it counted, without
        a fall, is a success."""
        if not self.fell and self.holding_since is not None:
            self.succeeded = True
        return self.succeeded

    def end_state(self) -> dict | None:
        """Where the last judged state (at a fall, at success or at the time limit) left
        the goal: the feet midpoint's distance to the goal [m] and its offset from it in
        the goal's heading frame (ahead, left: a negative first one stopped short of a
        walk's goal), the heading error and the signed heading offset [deg], whether it
        was still, the base height below the start [m] and whether it had
        squatted deep enough (squat only; False elsewhere). Says *why* an
        upright episode failed (stopped short, overshot, turned wrong, never stood still);
        None before the first update."""
        if self._last_state is None:
            return None
        q, v = self._last_state
        soles = self._soles(q)
        left, right = soles
        dx, dy = (left.x + right.x) / 2 - self._goal_xy[0], (left.y + right.y) / 2 - self._goal_xy[1]
        c, s = math.cos(self.goal_yaw), math.sin(self.goal_yaw)
        heading = self._heading_offset_deg(soles)
        return {"goal_distance_m": round(self._distance_to_goal(soles), 4),
                "goal_offset_m": [round(c * dx + s * dy, 4), round(-s * dx + c * dy, 4)],
                "heading_error_deg": round(abs(heading), 2), "heading_offset_deg": round(heading, 2),
                "still": is_still(v, self.criteria),
                "base_drop_m": round(self.start_z + self._ground(float(q[0]), float(q[1])) - float(q[2]), 4),
                "squatted": bool(self.squatted)}

    @property
    def soft_success(self) -> float | None:
        """SSR: fraction of the stair levels reached (None for tasks without stairs)."""
        return self.reached / len(self.levels) if self.levels else None
