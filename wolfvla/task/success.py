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

A goal *counts* when it is met while the robot is still (base linear and angular
speed and every joint speed below their bounds); the task is *solved* once the goal,
having counted, keeps holding (within the tolerances, not fallen) for ``dwell_s``, or
until the episode ends without a fall. A robot that meets the goal and then falls
fails. Soft success (the paper's SSR) is the fraction of the stair levels reached.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from wolfvla.ocp.feasibility import terrain_from_dict
from wolfvla.ocp.terrain import Staircase
from wolfvla.robot import rh5_constants as rh5
from wolfvla.robot.model import RobotModel
from wolfvla.robot.state import wrap_angle, yaw_of
from wolfvla.sim.falls import FallCriteria
from wolfvla.trajectory import Trajectory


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
        self.goal_yaw = float(np.arctan2(np.mean(np.sin(reference.feet_ref[-1, :, 3])),
                                         np.mean(np.cos(reference.feet_ref[-1, :, 3]))))
        self.start_z = float(reference.q[0, 2])
        self.squat_z = float(reference.q[:, 2].min())
        self.levels = stair_levels(self.terrain, self.family) if isinstance(self.terrain, Staircase) else []
        self.dwell_steps = int(round(criteria.dwell_s / control_period_s))
        self.feet_ids = [self.model.getFrameId(rh5.FEET_SITES[f]) for f in ("left", "right")]
        self.steps = 0
        self.reached = 0  # stair levels reached in order
        self.squatted = False
        self.fell = False
        self.succeeded = False
        self.goal_counted_at: int | None = None  # first step the goal counted (met while still)
        self.holding_since: int | None = None  # start of the current hold, None when not holding

    # -- geometry ------------------------------------------------------------------------------
    def _soles(self, q):
        pin.framesForwardKinematics(self.model, self.data, q)
        return [self.data.oMf[i] for i in self.feet_ids]

    def _on(self, soles, x0, x1, z) -> bool:
        tol = self.criteria.sole_tol_m
        half_width = self.terrain.width / 2 if isinstance(self.terrain, Staircase) else math.inf
        center_y = self.terrain.center_y if isinstance(self.terrain, Staircase) else 0.0
        return all(x0 - 0.02 <= s.translation[0] <= x1 + 0.02 and abs(s.translation[1] - center_y) <= half_width
                   and abs(s.translation[2] - z) < tol for s in soles)

    def _goal(self, q, soles) -> bool:
        """Is the family's goal met at this instant (tolerances only, not stillness)?"""
        c = self.criteria
        mid = np.mean([s.translation[:2] for s in soles], axis=0)
        if self.family in ("walk_forward", "side_walk", "walk_around", "turn"):
            yaw = heading_of_feet([s.rotation for s in soles])
            error = abs(math.degrees(wrap_angle(yaw - self.goal_yaw)))
            return bool(error < c.yaw_tol_deg and np.linalg.norm(mid - self.goal_mid) < c.position_tol_m)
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
        ground = float(self.terrain.height(np.array([q[0]]), np.array([q[1]]))[0])
        if c.falls.fallen(q, ground):
            self.fell = True
            self.holding_since = None
            return False
        soles = self._soles(q)
        while self.reached < len(self.levels) and self._on(soles, *self.levels[self.reached]):
            self.reached += 1
        if self.family == "squat":
            depth = self.start_z - self.squat_z
            self.squatted = self.squatted or q[2] <= self.start_z - c.squat_depth_fraction * depth
        goal = self._goal(q, soles)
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

    @property
    def soft_success(self) -> float | None:
        """SSR: fraction of the stair levels reached (None for tasks without stairs)."""
        return self.reached / len(self.levels) if self.levels else None
