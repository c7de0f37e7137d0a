"""Benchmark metrics: per-family success, the soft success rate on stairs, ROM and delta-ROM.

Success is judged on the measured MuJoCo state against the episode's OC reference
(where its feet end, its heading, its squat depth, the stairs it climbs):

* walk_forward, side_walk, walk_around: the feet midpoint within ``position_tol_m`` of
  the reference's end, standing still, not fallen;
* turn: the heading within ``yaw_tol_deg`` of the reference's, near the start, still;
* squat: down to 80% of the reference's depth, then up again within 3 cm, still;
* stairs_up: both soles on the top tread, still; stairs_up_down: the top reached, then
  both soles on the floor past the stairs, still.

Soft success (paper, eq. SSR): the fraction of the N stairs (levels) that both soles
reached, in order. ROM of a joint = |theta_max - theta_min| over an episode (paper,
eq. ROM); delta-ROM_{t,m} = |mu_A - mu_R| / max_t' mu_R(t', m).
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

ROM_METRICS = ("hip", "knee", "ankle")


@dataclass(frozen=True)
class SuccessCriteria:
    position_tol_m: float = 0.15
    yaw_tol_deg: float = 15.0
    still_speed_m_s: float = 0.15
    sole_tol_m: float = 0.03
    squat_depth_fraction: float = 0.8
    stand_tol_m: float = 0.03
    falls: FallCriteria = field(default_factory=FallCriteria)


def heading_of_feet(rotations: list[np.ndarray]) -> float:
    yaws = [yaw_of(r) for r in rotations]
    return float(math.atan2(np.mean(np.sin(yaws)), np.mean(np.cos(yaws))))


def _levels(stairs: Staircase, family: str) -> list[tuple[float, float, float]]:
    """The objectives of a stair task: (x0, x1, height) of each level, the floor past the
    stairs last for up-and-down."""
    levels = list(stairs.blocks())
    if family == "stairs_up_down":
        levels.append((stairs.end_x, stairs.end_x + 5.0, 0.0))
    return levels


class SuccessTracker:
    """Feed it the measured state every control step; it says when the task is done."""

    def __init__(self, robot: RobotModel, reference: Trajectory, criteria: SuccessCriteria = SuccessCriteria()):
        self.robot = robot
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
        self.levels = _levels(self.terrain, self.family) if isinstance(self.terrain, Staircase) else []
        self.reached = 0  # stair levels reached in order
        self.squatted = False
        self.fell = False
        self.succeeded = False
        self.feet_ids = [self.model.getFrameId(rh5.FEET_SITES[f]) for f in ("left", "right")]

    def _soles(self, q):
        pin.framesForwardKinematics(self.model, self.data, q)
        return [self.data.oMf[i] for i in self.feet_ids]

    def _on(self, soles, x0, x1, z) -> bool:
        tol = self.criteria.sole_tol_m
        return all(x0 - 0.02 <= s.translation[0] <= x1 + 0.02 and abs(s.translation[2] - z) < tol for s in soles)

    def update(self, q: np.ndarray, v: np.ndarray) -> bool:
        """True once the task is accomplished (stays True); sets ``fell``."""
        c = self.criteria
        ground = float(self.terrain.height(np.array([q[0]]), np.array([q[1]]))[0])
        if c.falls.fallen(q, ground):
            self.fell = True
        if self.fell or self.succeeded:
            return self.succeeded
        soles = self._soles(q)
        still = float(np.linalg.norm(v[:3])) < c.still_speed_m_s
        mid = np.mean([s.translation[:2] for s in soles], axis=0)
        while self.reached < len(self.levels) and self._on(soles, *self.levels[self.reached]):
            self.reached += 1
        if self.family in ("walk_forward", "side_walk", "walk_around"):
            ok = np.linalg.norm(mid - self.goal_mid) < c.position_tol_m
        elif self.family == "turn":
            yaw = heading_of_feet([s.rotation for s in soles])
            error = abs(math.degrees(wrap_angle(yaw - self.goal_yaw)))
            ok = error < c.yaw_tol_deg and np.linalg.norm(mid - self.goal_mid) < c.position_tol_m
        elif self.family == "squat":
            depth = self.start_z - self.squat_z
            if q[2] <= self.start_z - c.squat_depth_fraction * depth:
                self.squatted = True
            ok = self.squatted and abs(q[2] - self.start_z) < c.stand_tol_m
        elif self.family in ("stairs_up", "stairs_up_down"):
            ok = self.reached == len(self.levels)
        else:
            raise ValueError(f"unknown task family {self.family!r}")
        self.succeeded = bool(ok and still)
        return self.succeeded

    @property
    def soft_success(self) -> float | None:
        """SSR: fraction of the stair levels reached (None for tasks without stairs)."""
        return self.reached / len(self.levels) if self.levels else None


# -- range of motion ---------------------------------------------------------------------------
def rom(q: np.ndarray, robot: RobotModel) -> dict[str, float]:
    """ROM of hip, knee and ankle (sagittal joints, mean of both legs) over a trajectory of q."""
    out = {}
    for metric in ROM_METRICS:
        idx = 7 + robot.joint_indices(rh5.ROM_JOINTS[metric])
        angles = q[:, idx]
        out[metric] = float(np.mean(angles.max(axis=0) - angles.min(axis=0)))
    return out


def delta_rom(actual: dict[str, dict[str, float]], reference: dict[str, dict[str, float]]) -> dict[str, dict[str, float]]:
    """Delta-ROM_{t,m} for every task t and joint metric m, in percent.

    ``actual[t][m]`` and ``reference[t][m]`` are the mean ROMs of task t; the denominator
    is the largest mean reference ROM of metric m over all tasks.
    """
    out: dict[str, dict[str, float]] = {}
    for m in ROM_METRICS:
        scale = max(reference[t][m] for t in reference)
        for t in reference:
            value = abs(actual[t][m] - reference[t][m]) / scale if scale > 0 else float("nan")
            out.setdefault(t, {})[m] = 100.0 * value
    return out
