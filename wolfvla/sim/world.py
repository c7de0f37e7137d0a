"""MuJoCo physics of the robot in a scene, advanced one control period at a time.

The control period (30 ms, one OCP knot and one camera frame at 33.33 Hz) is split
into physics steps of the model's timestep (2 ms). Joint position servos receive
their targets once per control period.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from wolfvla.robot import rh5_constants as rh5
from wolfvla.robot.model import RobotModel
from wolfvla.robot.state import pinocchio_to_mujoco


def all_finite(values: np.ndarray) -> bool:
    """``np.isfinite(values).all()`` for a float vector, in a quarter of the time: a dot
    product with zeros is 0 unless a value is infinite or NaN (then it is NaN)."""
    return bool(values.dot(np.zeros(len(values))) == 0.0)


class StateReader:
    """``wolfvla.robot.state.mujoco_to_pinocchio`` for one robot with its index maps made
    once: the same numbers, bit for bit, in a fraction of the time (the environment reads
    the state every control step). Call it with MuJoCo's (qpos, qvel).

    It lives here, not beside the conversion it mirrors, because ``wolfvla/robot`` is part
    of the OCP fingerprint: an edit there would void every cached reference."""

    def __init__(self, robot: RobotModel):
        a, d = robot.mj_root_qpos_adr, robot.mj_root_dof_adr
        self.q_index = np.concatenate([[a, a + 1, a + 2, a + 4, a + 5, a + 6, a + 3], robot.mj_qpos_adr])
        self.v_index = np.concatenate([np.arange(d, d + 6), robot.mj_dof_adr])
        self.quat = slice(a + 3, a + 7)
        self._rotation = np.empty((3, 3))  # filled at every call
        self._rotation_t = self._rotation.T

    def __call__(self, qpos: np.ndarray, qvel: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        # quat_wxyz_to_matrix on Python floats rather than numpy scalars (the same
        # operations, the norm as np.linalg.norm takes it), into a matrix made once; then
        # the linear velocity into the base frame by the BLAS product `rot.T @ v` makes
        quat = qpos[self.quat]
        norm = math.sqrt(quat.dot(quat))
        w, x, y, z = quat.tolist()
        w, x, y, z = w / norm, x / norm, y / norm, z / norm
        self._rotation.flat = (
            1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w),
            2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w),
            2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y),
        )
        v = qvel.take(self.v_index)
        v[:3] = np.dot(self._rotation_t, v[:3])
        return qpos.take(self.q_index), v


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
        self._reader = StateReader(robot)
        self._body_ids: dict[str, int] = {}
        # views of the data's arrays, made once: the binding builds a new one at every
        # attribute read, slow right after mj_step has filled the caches with physics
        self._qpos, self._qvel, self._ctrl = self.data.qpos, self.data.qvel, self.data.ctrl
        self._xfrc_applied = self.data.xfrc_applied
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
        return self._reader(self._qpos, self._qvel)

    def joint_positions(self) -> np.ndarray:
        return self._qpos.take(self.robot.mj_qpos_adr)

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
        if targets.shape != (len(self.robot.actuated_joints),) or not all_finite(targets):
            raise ValueError(
                f"joint targets must be {len(self.robot.actuated_joints)} finite numbers, "
                f"got shape {targets.shape}"
            )
        self._ctrl[self.robot.mj_actuator_of_joint] = targets
        mujoco.mj_step(self.model, self.data, nstep=self.substeps)

    def push(self, body: str, force: np.ndarray | None) -> None:
        """Apply an external force [N, world frame] at the body's centre of mass until
        changed; None removes it."""
        index = self._body_ids.get(body)
        if index is None:
            index = self._body_ids[body] = self.model.body(body).id
        self._xfrc_applied[index] = 0.0
        if force is not None:
            self._xfrc_applied[index, :3] = force

    def warnings(self) -> dict[str, int]:
        """MuJoCo warnings raised so far (name -> count), empty when all is well."""
        return {
            name.removeprefix("mjWARN_"): int(self.data.warning[int(value)].number)
            for name, value in mujoco.mjtWarning.__members__.items()
            if name != "mjNWARNING" and self.data.warning[int(value)].number > 0
        }
