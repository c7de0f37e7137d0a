"""Named cost terms of the OCP and their weights.

The paper's terms: ``com`` (Phi1, CoM to the phase-end target; in a CoM move such as
a squat, along a smooth path to it, weighted ``com_move``: reaching the height is the
task), ``foot`` (Phi2, swing
foot to its step target), ``torque`` (Phi5), ``posture`` (Phi6, joints to the standing
posture). The rest make the solution physically valid: ``wrench_cone`` (friction and
centre-of-pressure cone of each support foot), ``contact_moment`` (CoP toward the sole
centre), ``joint_limits`` (barrier on joint positions and velocities, which Box-FDDP
does not bound), ``velocity`` (velocity regularisation), ``touchdown`` (foot placement
at the impact). Each ``cost_<term>`` builds one term; ``WEIGHTS`` has the same keys.
"""

from __future__ import annotations

from dataclasses import dataclass

import crocoddyl
import numpy as np
import pinocchio as pin

from wolfvla.robot import rh5_constants as rh5

WEIGHTS: dict[str, float] = {
    "com": 1e3,
    "com_move": 1e4,  # the com term of a CoM move, along its smooth path to the target
    "foot": 1e4,
    "torque": 1e-3,
    "posture": 1e1,
    "velocity": 1e0,
    # the two barriers are zero inside their bounds and only need to outweigh the task
    # terms at a violation the checks would notice (residuals: newtons of cone margin,
    # radians past a limit); stiffer (1e3, 1e5) gave the same optima in 2-4x the
    # Box-FDDP iterations, the line search crawling whenever an iterate crossed a bound
    "wrench_cone": 1e1,
    "contact_moment": 1e-1,
    "joint_limits": 1e3,
    "touchdown": 1e5,
    "final_velocity": 1e3,
}

TERMS = tuple(WEIGHTS)


def check_weights(weights: dict[str, float]) -> dict[str, float]:
    unknown = set(weights) - set(WEIGHTS)
    if unknown:
        raise ValueError(f"unknown cost terms {sorted(unknown)}; terms are {list(WEIGHTS)}")
    if any(w < 0 for w in weights.values()):
        raise ValueError("cost weights must be non-negative")
    return {**WEIGHTS, **weights}


@dataclass(frozen=True)
class PostureWeights:
    """Per-coordinate weights of the posture (q) and velocity (v) regularisation.

    Base position is left free (the CoM and feet terms place it); base roll/pitch are
    held upright; the torso and arms are stiffer than the legs (with soft torso weights a
    prototype's torso pitched 44 degrees and the head camera looked at the floor).
    """

    base_position: float = 0.0
    base_roll_pitch: float = 50.0
    base_yaw: float = 5.0
    legs: float = 0.3
    torso: float = 10.0
    arms: float = 3.0
    joint_velocity: float = 1.0
    base_velocity: float = 1.0

    def vectors(self, actuated_joints: tuple[str, ...]) -> tuple[np.ndarray, np.ndarray]:
        joint_w = np.array([
            self.torso if j in rh5.TORSO_JOINTS else self.arms if j in rh5.ARM_JOINTS else self.legs
            for j in actuated_joints
        ])
        wq = np.r_[[self.base_position] * 3, [self.base_roll_pitch] * 2, self.base_yaw, joint_w]
        wv = np.r_[[self.base_velocity] * 6, [self.joint_velocity] * len(actuated_joints)]
        return wq, wv


def _weighted(state, weights_q, weights_v, xref, nu):
    """A state residual with a weighted quadratic activation (weights are not squared)."""
    residual = crocoddyl.ResidualModelState(state, xref, nu)
    activation = crocoddyl.ActivationModelWeightedQuad(np.r_[weights_q, weights_v] ** 2)
    return crocoddyl.CostModelResidual(state, activation, residual)


def cost_com(state, target: np.ndarray, nu: int):
    """Phi1: CoM to its target at the end of the phase."""
    return crocoddyl.CostModelResidual(state, crocoddyl.ResidualModelCoMPosition(state, target, nu))


def cost_foot(state, frame_id: int, placement: pin.SE3, nu: int):
    """Phi2: the swing foot's sole frame to its reference placement."""
    residual = crocoddyl.ResidualModelFramePlacement(state, frame_id, placement, nu)
    return crocoddyl.CostModelResidual(state, residual)


def cost_torque(state, nu: int):
    """Phi5: squared joint torques."""
    return crocoddyl.CostModelResidual(state, crocoddyl.ResidualModelControl(state, nu))


def cost_posture(state, xref: np.ndarray, weights_q: np.ndarray, nu: int):
    """Phi6: configuration to the standing posture (rotated to the planned heading)."""
    return _weighted(state, weights_q, np.zeros(state.nv), xref, nu)


def cost_velocity(state, xref: np.ndarray, weights_v: np.ndarray, nu: int):
    """Velocity regularisation (toward zero)."""
    return _weighted(state, np.zeros(state.nv), weights_v, xref, nu)


def cost_wrench_cone(state, frame_id: int, yaw: float, mu: float, cop_box: tuple[float, float], nu: int):
    """Linearised friction and CoP cone of one support foot, rotated with its yaw."""
    c, s = np.cos(yaw), np.sin(yaw)
    rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    cone = crocoddyl.WrenchCone(rot, mu, np.asarray(cop_box, dtype=float), 4, True)
    residual = crocoddyl.ResidualModelContactWrenchCone(state, frame_id, cone, nu, True)
    activation = crocoddyl.ActivationModelQuadraticBarrier(crocoddyl.ActivationBounds(cone.lb, cone.ub))
    return crocoddyl.CostModelResidual(state, activation, residual)


def cost_contact_moment(state, frame_id: int, nu: int):
    """Contact moments of a support foot toward zero: CoP toward the sole centre."""
    residual = crocoddyl.ResidualModelContactForce(state, frame_id, pin.Force.Zero(), 6, nu, True)
    activation = crocoddyl.ActivationModelWeightedQuad(np.array([0.0, 0.0, 0.0, 1.0, 1.0, 1.0]))
    return crocoddyl.CostModelResidual(state, activation, residual)


def cost_joint_limits(state, lower: np.ndarray, upper: np.ndarray, nu: int):
    """Quadratic barrier outside [lower, upper] on (joint positions, all velocities).

    The residual is x (-) x_zero, so its joint rows are the joint angles and its
    velocity rows the velocities; base rows are unbounded.
    """
    xzero = np.zeros(state.nx)
    xzero[6] = 1.0  # identity quaternion
    residual = crocoddyl.ResidualModelState(state, xzero, nu)
    activation = crocoddyl.ActivationModelQuadraticBarrier(crocoddyl.ActivationBounds(lower, upper))
    return crocoddyl.CostModelResidual(state, activation, residual)
