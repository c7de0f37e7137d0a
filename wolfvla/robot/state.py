"""Conversion between MuJoCo's and Pinocchio's state conventions.

MuJoCo free joint: qpos = (x, y, z, qw, qx, qy, qz), qvel = (linear velocity in the
*world* frame, angular velocity in the body frame). Pinocchio free flyer:
q = (x, y, z, qx, qy, qz, qw), v = (linear and angular velocity, both in the
*body* frame). Hinges follow; MuJoCo may order them differently, so the maps in
:class:`~wolfvla.robot.model.RobotModel` are used rather than slicing.

All observations, trajectories and datasets in wolfvla use Pinocchio's convention.
"""

from __future__ import annotations

import numpy as np

from wolfvla.robot.model import RobotModel


def yaw_of(rotation: np.ndarray) -> float:
    """Heading of a frame: the angle of its x axis in the world's xy plane."""
    return float(np.arctan2(rotation[1, 0], rotation[0, 0]))


def wrap_angle(angle: float) -> float:
    """The angle in (-pi, pi]: differences of headings taken the short way round."""
    return float(np.arctan2(np.sin(angle), np.cos(angle)))


def quat_wxyz_to_matrix(q: np.ndarray) -> np.ndarray:
    w, x, y, z = q / np.linalg.norm(q)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def mujoco_to_pinocchio_q(robot: RobotModel, qpos: np.ndarray) -> np.ndarray:
    a = robot.mj_root_qpos_adr
    q = np.empty(robot.pin_model.nq)
    q[:3] = qpos[a:a + 3]
    q[3:6] = qpos[a + 4:a + 7]
    q[6] = qpos[a + 3]
    q[7:] = qpos[robot.mj_qpos_adr]
    return q


def mujoco_to_pinocchio_v(robot: RobotModel, qpos: np.ndarray, qvel: np.ndarray) -> np.ndarray:
    a, d = robot.mj_root_qpos_adr, robot.mj_root_dof_adr
    rot = quat_wxyz_to_matrix(qpos[a + 3:a + 7])
    v = np.empty(robot.pin_model.nv)
    v[:3] = rot.T @ qvel[d:d + 3]
    v[3:6] = qvel[d + 3:d + 6]
    v[6:] = qvel[robot.mj_dof_adr]
    return v


def mujoco_to_pinocchio(robot: RobotModel, qpos: np.ndarray, qvel: np.ndarray):
    """(q, v) in Pinocchio's convention from MuJoCo's (qpos, qvel)."""
    return mujoco_to_pinocchio_q(robot, qpos), mujoco_to_pinocchio_v(robot, qpos, qvel)


def pinocchio_to_mujoco(robot: RobotModel, q: np.ndarray, v: np.ndarray | None = None,
                        qpos: np.ndarray | None = None, qvel: np.ndarray | None = None):
    """Write (q, v) into MuJoCo's (qpos, qvel) arrays (new ones unless given)."""
    m = robot.mj_model
    qpos = m.qpos0.copy() if qpos is None else qpos
    qvel = np.zeros(m.nv) if qvel is None else qvel
    a, d = robot.mj_root_qpos_adr, robot.mj_root_dof_adr
    qpos[a:a + 3] = q[:3]
    qpos[a + 3] = q[6]
    qpos[a + 4:a + 7] = q[3:6]
    qpos[robot.mj_qpos_adr] = q[7:]
    if v is not None:
        rot = quat_wxyz_to_matrix(qpos[a + 3:a + 7])
        qvel[d:d + 3] = rot @ v[:3]
        qvel[d + 3:d + 6] = v[3:6]
        qvel[robot.mj_dof_adr] = v[6:]
    return qpos, qvel


# -- what a policy is told of the state -----------------------------------------------------
STATE_MODES = ("full", "proprio")
PROPRIO_DIM = 2 * 25 + 9


def proprioceptive_state(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """What an IMU-equipped robot knows, without a world position or heading: joint
    positions (25) and velocities (25), the gravity direction in the base frame (3), the
    base's linear and angular velocity in the base frame (3 + 3; Pinocchio's free-flyer
    velocity is already expressed there). 59 values."""
    x, y, z, w = q[3:7] / np.linalg.norm(q[3:7])
    # third row of the base rotation matrix = the world z axis seen from the base
    up = np.array([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)])
    return np.concatenate([q[7:], v[6:], -up, v[:3], v[3:6]])


def state_observation(q: np.ndarray, v: np.ndarray, mode: str = "full") -> np.ndarray:
    """The ``state`` a policy observes: ``full`` (the paper's q, v with the free-flyer
    pose, 63 values) or ``proprio`` (``proprioceptive_state``, 59 values)."""
    if mode == "full":
        return np.concatenate([q, v])
    if mode == "proprio":
        return proprioceptive_state(q, v)
    raise ValueError(f"unknown state mode {mode!r}; modes are {STATE_MODES}")


def state_dim(mode: str) -> int:
    if mode not in STATE_MODES:
        raise ValueError(f"unknown state mode {mode!r}; modes are {STATE_MODES}")
    return 63 if mode == "full" else PROPRIO_DIM
