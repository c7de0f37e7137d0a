"""Where an episode starts: the standing pose, perturbed a little and seeded per episode.

Every plan starts from the standing keyframe at the origin facing +x. An evaluation
episode starts near it instead, so that a policy cannot succeed by replaying one
memorised sequence of actions: the base is moved by up to ``base_xy_m`` and turned by
up to ``base_yaw_deg`` about the feet midpoint, every upper-body joint (torso, arms)
is offset by up to ``upper_body_rad`` and every leg joint by up to ``leg_rad``; the base
height is then set so that the lower sole rests on the floor. Offsets are uniform.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
import pinocchio as pin

from wolfvla.robot import rh5_constants as rh5
from wolfvla.robot.model import RobotModel


@dataclass(frozen=True)
class StartPerturbation:
    base_xy_m: float = 0.02
    base_yaw_deg: float = 2.0
    upper_body_rad: float = 0.03
    leg_rad: float = 0.01

    def __post_init__(self):
        if min(asdict(self).values()) < 0:
            raise ValueError("start perturbations are magnitudes: none may be negative")

    @property
    def off(self) -> bool:
        return max(asdict(self).values()) == 0

    def to_dict(self) -> dict:
        return asdict(self)


NO_PERTURBATION = StartPerturbation(0.0, 0.0, 0.0, 0.0)


def perturbed_start(robot: RobotModel, q0: np.ndarray, rng: np.random.Generator,
                    perturbation: StartPerturbation) -> tuple[np.ndarray, dict]:
    """A start configuration near ``q0`` and the offsets drawn (for the record)."""
    q = np.array(q0, dtype=float)
    if perturbation.off:
        return q, {"dx": 0.0, "dy": 0.0, "dyaw_deg": 0.0, "max_joint_rad": 0.0}
    model = robot.pin_model
    legs = set(rh5.LEG_JOINTS)
    scale = np.array([perturbation.leg_rad if name in legs else perturbation.upper_body_rad
                      for name in robot.actuated_joints])
    offsets = rng.uniform(-1.0, 1.0, len(scale)) * scale
    q[7:] = np.clip(q[7:] + offsets, model.lowerPositionLimit[7:], model.upperPositionLimit[7:])
    dx, dy = rng.uniform(-1.0, 1.0, 2) * perturbation.base_xy_m
    dyaw = np.radians(rng.uniform(-1.0, 1.0) * perturbation.base_yaw_deg)
    turn = pin.utils.rpyToMatrix(0.0, 0.0, dyaw)
    base = pin.XYZQUATToSE3(q[:7])
    moved = pin.SE3(turn @ base.rotation, turn @ base.translation + np.array([dx, dy, 0.0]))
    q[:7] = pin.SE3ToXYZQUAT(moved)
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    lowest = min(data.oMf[model.getFrameId(rh5.FEET_SITES[f])].translation[2] for f in ("left", "right"))
    q[2] -= lowest
    return q, {"dx": float(dx), "dy": float(dy), "dyaw_deg": float(np.degrees(dyaw)),
               "max_joint_rad": float(np.max(np.abs(offsets)))}
