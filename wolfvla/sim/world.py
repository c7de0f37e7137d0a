"""MuJoCo physics of the robot in a scene, advanced one control period at a time.

The control period (30 ms, one OCP knot and one camera frame at 33.33 Hz) is split
into physics steps of the model's timestep (2 ms). Joint position servos receive
their targets once per control period.
"""

from __future__ import annotations

import mujoco
import numpy as np

from wolfvla.robot import rh5_constants as rh5
from wolfvla.robot.model import RobotModel
from wolfvla.robot.state import mujoco_to_pinocchio, pinocchio_to_mujoco


class World:
    """One robot in one MuJoCo scene. State in and out uses Pinocchio's convention."""

    def __init__(self, robot: RobotModel, control_period_s: float = rh5.CONTROL_PERIOD_S):
        self.robot = robot
        self.model = robot.mj_model
        self.data = mujoco.MjData(self.model)
        substeps = control_period_s / self.model.opt.timestep
        if abs(substeps - round(substeps)) > 1e-9:
            raise ValueError(
                f"control period {control_period_s} s is not a multiple of the physics "
                f"timestep {self.model.opt.timestep} s"
            )
        self.substeps = int(round(substeps))
        self.control_period_s = control_period_s
        self.reset()

    # -- state -------------------------------------------------------------------
    def reset(self, q: np.ndarray | None = None, v: np.ndarray | None = None) -> None:
        """Back to the standing keyframe, or to the given (q, v)."""
        mujoco.mj_resetDataKeyframe(self.model, self.data, self.model.key(rh5.STANDING_KEYFRAME).id)
        if q is not None:
            pinocchio_to_mujoco(self.robot, q, v if v is not None else np.zeros(self.robot.pin_model.nv),
                                self.data.qpos, self.data.qvel)
            self.data.ctrl[self.robot.mj_actuator_of_joint] = q[7:]
        mujoco.mj_forward(self.model, self.data)

    @property
    def time(self) -> float:
        return float(self.data.time)

    def state(self) -> tuple[np.ndarray, np.ndarray]:
        """(q, v): 32 + 31 values in Pinocchio's convention."""
        return mujoco_to_pinocchio(self.robot, self.data.qpos, self.data.qvel)

    def joint_positions(self) -> np.ndarray:
        return self.data.qpos[self.robot.mj_qpos_adr].copy()

    def joint_targets(self) -> np.ndarray:
        return self.data.ctrl[self.robot.mj_actuator_of_joint].copy()

    def site_position(self, name: str) -> np.ndarray:
        return self.data.site(name).xpos.copy()

    def com(self) -> np.ndarray:
        return self.data.subtree_com[self.model.body(rh5.ROOT_BODY).id].copy()

    # -- stepping ------------------------------------------------------------------
    def step(self, joint_targets: np.ndarray) -> None:
        """Hold the 25 servo targets (Pinocchio joint order) for one control period."""
        targets = np.asarray(joint_targets, dtype=float)
        if targets.shape != (len(self.robot.actuated_joints),) or not np.all(np.isfinite(targets)):
            raise ValueError(
                f"joint targets must be {len(self.robot.actuated_joints)} finite numbers, "
                f"got shape {targets.shape}"
            )
        self.data.ctrl[self.robot.mj_actuator_of_joint] = targets
        mujoco.mj_step(self.model, self.data, nstep=self.substeps)

    def push(self, body: str, force: np.ndarray | None) -> None:
        """Apply an external force [N, world frame] at the body's centre of mass until
        changed; None removes it."""
        self.data.xfrc_applied[self.model.body(body).id] = 0.0
        if force is not None:
            self.data.xfrc_applied[self.model.body(body).id, :3] = force

    def warnings(self) -> dict[str, int]:
        """MuJoCo warnings raised so far (name -> count), empty when all is well."""
        return {
            name.removeprefix("mjWARN_"): int(self.data.warning[int(value)].number)
            for name, value in mujoco.mjtWarning.__members__.items()
            if name != "mjNWARNING" and self.data.warning[int(value)].number > 0
        }
