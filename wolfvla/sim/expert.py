"""The expert: the OC solution's feedback law, expressed as servo joint targets.

Box-FDDP returns, for every knot, the torque u* and the feedback gains K of the local
linear-quadratic controller u = u* - K (x (-) x*). Open-loop replay of q* makes RH5
fall; with K every family's default motion stays up with the base within 3 cm of the
plan (both in ``tests/sim/test_execution.py``).
Through position servos (tau = kp (target - q) - kv v) the law becomes the target

    q_target = q* + (u* - K (x (-) x*) + kv v*) / kp

so the servo adds its own stiffness around q* on top of K.
"""

from __future__ import annotations

import numpy as np

from wolfvla.robot.model import RobotModel
from wolfvla.trajectory import Trajectory


def state_difference(q_from: np.ndarray, q_to: np.ndarray, v_from: np.ndarray, v_to: np.ndarray,
                     model) -> np.ndarray:
    """x_to (-) x_from in the tangent space (Crocoddyl's StateMultibody.diff)."""
    import pinocchio as pin

    return np.r_[pin.difference(model, q_from, q_to), v_to - v_from]


class FeedbackExpert:
    """Joint targets from a trajectory's (q*, v*, tau*, K) at knot k and the measured state."""

    def __init__(self, robot: RobotModel, trajectory: Trajectory, gain_scale: float = 1.0):
        self.robot = robot
        self.traj = trajectory
        self.gain_scale = gain_scale
        self.kp = robot.servo_kp
        self.kv = robot.servo_kv

    def __len__(self) -> int:
        return self.traj.knots

    def joint_targets(self, k: int, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        tr = self.traj
        k = min(k, tr.knots - 1)
        dx = state_difference(tr.q[k], q, tr.v[k], v, self.robot.pin_model)
        u = tr.tau[k] - self.gain_scale * tr.K[k] @ dx
        return tr.q[k, 7:] + (u + self.kv * tr.v[k, 6:]) / self.kp

    def open_loop_targets(self, k: int) -> np.ndarray:
        """Planned joint positions only (the replay that falls)."""
        return self.traj.q[min(k, self.traj.knots), 7:].copy()
