"""Load the one RH5 model file into Pinocchio (OCP side) and MuJoCo (simulation side).

Both engines read ``robots/rh5/rh5.xml``. What Pinocchio's MJCF parser does not
read (joint velocity limits) is filled in here from the file's ``<custom>``
section, so the two models carry the same limits.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import mujoco
import numpy as np
import pinocchio as pin

from wolfvla.robot import rh5_constants as rh5

VELOCITY_LIMIT_PREFIX = "velocity_limit/"


def velocity_limits_from_mjcf(path: Path) -> dict[str, float]:
    """Joint name -> velocity limit [rad/s] from ``<numeric name="velocity_limit/J">``."""
    limits = {}
    for numeric in ET.parse(path).getroot().iter("numeric"):
        name = numeric.get("name", "")
        if name.startswith(VELOCITY_LIMIT_PREFIX):
            limits[name[len(VELOCITY_LIMIT_PREFIX):]] = float(numeric.get("data"))
    return limits


def load_pinocchio(model_xml: Path = rh5.MODEL_XML) -> pin.Model:
    """Pinocchio model of the robot with a free flyer named ``root_joint``."""
    model = pin.buildModelFromMJCF(str(model_xml))
    if model.names[1] != rh5.ROOT_JOINT or model.joints[1].shortname() != "JointModelFreeFlyer":
        raise ValueError(f"{model_xml}: the first joint must be a free joint named {rh5.ROOT_JOINT!r}")
    velocity = model.velocityLimit.copy()
    for joint, limit in velocity_limits_from_mjcf(model_xml).items():
        velocity[model.joints[model.getJointId(joint)].idx_v] = limit
    model.velocityLimit = velocity
    return model


def load_mujoco(xml: Path = rh5.SCENE_XML) -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_path(str(xml))


@dataclass
class RobotModel:
    """The robot in both engines plus the index maps between them.

    ``mj_model`` is loaded from the scene (floor, lights) unless another MJCF is given;
    ``pin_model`` always from the bare robot file.
    """

    pin_model: pin.Model
    mj_model: mujoco.MjModel

    @classmethod
    def load(cls, scene_xml: Path | str = rh5.SCENE_XML, model_xml: Path = rh5.MODEL_XML) -> "RobotModel":
        return cls(load_pinocchio(model_xml), load_mujoco(Path(scene_xml)))

    @classmethod
    def from_mujoco(cls, mj_model: mujoco.MjModel, model_xml: Path = rh5.MODEL_XML) -> "RobotModel":
        return cls(load_pinocchio(model_xml), mj_model)

    # -- names -----------------------------------------------------------------
    @cached_property
    def actuated_joints(self) -> tuple[str, ...]:
        return tuple(self.pin_model.names[2:])

    @cached_property
    def mj_qpos_adr(self) -> np.ndarray:
        """MuJoCo qpos address of each actuated joint, in Pinocchio's order."""
        return np.array([self.mj_model.joint(j).qposadr[0] for j in self.actuated_joints])

    @cached_property
    def mj_dof_adr(self) -> np.ndarray:
        return np.array([self.mj_model.joint(j).dofadr[0] for j in self.actuated_joints])

    @cached_property
    def mj_root_qpos_adr(self) -> int:
        return int(self.mj_model.joint(rh5.ROOT_JOINT).qposadr[0])

    @cached_property
    def mj_root_dof_adr(self) -> int:
        return int(self.mj_model.joint(rh5.ROOT_JOINT).dofadr[0])

    @cached_property
    def mj_actuator_of_joint(self) -> np.ndarray:
        """Index of the actuator driving each actuated joint, in Pinocchio's order."""
        by_joint = {
            self.mj_model.joint(self.mj_model.actuator_trnid[a, 0]).name: a
            for a in range(self.mj_model.nu)
        }
        return np.array([by_joint[j] for j in self.actuated_joints])

    def joint_indices(self, names) -> np.ndarray:
        """Positions of the given actuated joints in the 25-vector."""
        return np.array([self.actuated_joints.index(n) for n in names])

    # -- limits (25-vectors, Pinocchio order) --------------------------------------
    @property
    def lower_position_limit(self) -> np.ndarray:
        return self.pin_model.lowerPositionLimit[7:].copy()

    @property
    def upper_position_limit(self) -> np.ndarray:
        return self.pin_model.upperPositionLimit[7:].copy()

    @property
    def velocity_limit(self) -> np.ndarray:
        return self.pin_model.velocityLimit[6:].copy()

    @property
    def effort_limit(self) -> np.ndarray:
        return self.pin_model.effortLimit[6:].copy()

    @cached_property
    def servo_kp(self) -> np.ndarray:
        """Position-servo stiffness of each joint's actuator [Nm/rad]."""
        return self.mj_model.actuator_gainprm[self.mj_actuator_of_joint, 0].copy()

    @cached_property
    def servo_kv(self) -> np.ndarray:
        return -self.mj_model.actuator_biasprm[self.mj_actuator_of_joint, 2].copy()

    # -- the standing posture ----------------------------------------------------
    @cached_property
    def standing_qpos(self) -> np.ndarray:
        """MuJoCo qpos of the standing keyframe (length of the scene's nq)."""
        key = self.mj_model.key(rh5.STANDING_KEYFRAME)
        return key.qpos.copy()

    @cached_property
    def standing_q(self) -> np.ndarray:
        """Pinocchio configuration of the standing keyframe (nq = 32)."""
        from wolfvla.robot.state import mujoco_to_pinocchio_q

        return mujoco_to_pinocchio_q(self, self.standing_qpos)
