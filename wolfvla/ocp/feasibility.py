"""Checks every solved motion must pass before anything downstream may use it.

A solution counts only if Box-FDDP converged, its dynamics gaps are closed, every
joint stayed inside its position, velocity and torque limits (the solver bounds only
torques), every support foot's wrench stayed inside the friction cone with its centre
of pressure on the sole, the swing feet cleared the ground and the stairs, the torso
stayed upright and the feet ended where the plan put them.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
import pinocchio as pin

from wolfvla.ocp.terrain import FlatGround, Staircase
from wolfvla.robot import rh5_constants as rh5
from wolfvla.robot.model import RobotModel
from wolfvla.robot.state import wrap_angle, yaw_of

FOOT_CORNERS = np.array([[x, y, 0.0] for x in (-0.11, 0.11) for y in (-0.05, 0.05)])


@dataclass(frozen=True)
class Tolerances:
    """Thresholds of acceptance."""

    limit_ratio: float = 1.0  # |value| / limit, and position inside the range
    mu: float = 0.7  # friction coefficient the wrenches must respect
    friction_slack: float = 1.02  # linearised cone vs the true cone
    force_noise_n: float = 1.0  # absolute slack of the cone (a foot about to lift carries ~0 N)
    cop_min_load_n: float = 10.0  # the CoP is only defined under some load
    cop_ratio: float = 1.0  # CoP inside the 0.20 x 0.08 m support rectangle
    swing_penetration_m: float = 0.01  # lowest corner of a swing foot, at lift-off/touch-down
    mid_swing_clearance_m: float = 0.01  # lowest corner in the middle 60% of a swing
    swing_end_fraction: float = 0.2  # share of a swing at each end where the foot is near a surface by design
    max_tilt_deg: float = 20.0
    final_error_m: float = 0.03
    final_yaw_error_deg: float = 5.0


@dataclass
class FeasibilityReport:
    converged: bool
    dynamics_feasible: bool
    iterations: int
    max_joint_limit_ratio: float
    max_velocity_ratio: float
    max_torque_ratio: float
    friction_cone_ok: bool
    min_normal_force_n: float
    max_friction_ratio: float
    max_cop_ratio: float
    min_swing_clearance_m: float
    min_mid_swing_clearance_m: float
    max_base_tilt_deg: float
    final_target_error_m: float
    final_com_error_m: float
    final_yaw_error_deg: float
    com_height_error_m: float
    failures: list[str]
    accepted: bool

    def to_dict(self) -> dict:
        return {k: (round(v, 6) if isinstance(v, float) else v) for k, v in asdict(self).items()}


def _terrain_height(terrain, xy: np.ndarray) -> np.ndarray:
    return terrain.height(xy[:, 0], xy[:, 1])


def terrain_from_dict(data: dict):
    return Staircase(**data) if data else FlatGround()


def check(robot: RobotModel, q: np.ndarray, v: np.ndarray, tau: np.ndarray, contacts: np.ndarray,
          forces: np.ndarray, feet_ref_final: dict, com_final: np.ndarray, terrain, converged: bool,
          dynamics_feasible: bool, iterations: int, tol: Tolerances = Tolerances(),
          com_height_checkpoints: list[tuple[int, float]] = ()) -> FeasibilityReport:
    """Evaluate the checks on a trajectory's arrays (see ``wolfvla.trajectory``).

    ``com_height_checkpoints``: (knot, CoM height) pairs the motion must reach, the ends
    of CoM moves such as the bottom of a squat.
    """
    model = robot.pin_model
    data = model.createData()
    lo, hi = robot.lower_position_limit, robot.upper_position_limit
    center, half = (hi + lo) / 2, (hi - lo) / 2
    joint_ratio = float(np.max(np.abs(q[:, 7:] - center) / half))
    velocity_ratio = float(np.max(np.abs(v[:, 6:]) / robot.velocity_limit))
    torque_ratio = float(np.max(np.abs(tau) / robot.effort_limit))

    # contact wrenches of the support feet
    normal, friction, cop = [np.inf], [0.0], [0.0]
    hx, hy = rh5.FOOT_SUPPORT_HALF
    foot_frames = [model.getFrameId(rh5.FEET_SITES[f]) for f in ("left", "right")]
    lowest = {0: [], 1: []}
    tilt = 0.0
    for k in range(len(q)):
        pin.framesForwardKinematics(model, data, q[k])
        rot = data.oMi[1].rotation
        tilt = max(tilt, float(np.degrees(np.arccos(np.clip(rot[2, 2], -1, 1)))))
        for i, fid in enumerate(foot_frames):
            placement = data.oMf[fid]
            if k < len(forces) and contacts[k, i]:
                f = forces[k, i]
                normal.append(f[2])
                tangential = np.hypot(f[0], f[1])
                # tangential over normal force, less the numerical slack: <= mu holds the cone
                friction.append(max(0.0, tangential - tol.force_noise_n) / max(f[2], 1e-9))
                moment_local = placement.rotation.T @ f[3:]
                if f[2] > tol.cop_min_load_n:
                    cop.append(max(abs(-moment_local[1] / f[2]) / hx, abs(moment_local[0] / f[2]) / hy))
            elif not contacts[k, i]:
                corners = (placement.rotation @ FOOT_CORNERS.T).T + placement.translation
                ground = _terrain_height(terrain, corners[:, :2])
                lowest[i].append((k, float(np.min(corners[:, 2] - ground))))
    swing_min, mid_min = np.inf, np.inf
    for i in (0, 1):
        runs = _runs([k for k, _ in lowest[i]])
        values = dict(lowest[i])
        for run in runs:
            swing_min = min(swing_min, min(values[k] for k in run))
            cut = max(2, int(round(tol.swing_end_fraction * len(run))))
            inner = run[cut:-cut]
            if inner:
                mid_min = min(mid_min, min(values[k] for k in inner))

    # final placement
    pin.framesForwardKinematics(model, data, q[-1])
    errors, yaw_errors = [], []
    for i, foot in enumerate(("left", "right")):
        target = feet_ref_final[foot]
        placement = data.oMf[foot_frames[i]]
        errors.append(float(np.linalg.norm(placement.translation - target.position)))
        yaw_errors.append(abs(np.degrees(wrap_angle(yaw_of(placement.rotation) - target.yaw))))
    com = pin.centerOfMass(model, data, q[-1])
    com_error = float(np.linalg.norm(com - com_final))
    checkpoint_error = 0.0
    for k, height in com_height_checkpoints:
        checkpoint_error = max(checkpoint_error, abs(float(pin.centerOfMass(model, data, q[k])[2]) - height))

    report = FeasibilityReport(
        converged=converged, dynamics_feasible=dynamics_feasible, iterations=iterations,
        max_joint_limit_ratio=joint_ratio, max_velocity_ratio=velocity_ratio, max_torque_ratio=torque_ratio,
        friction_cone_ok=bool(min(normal) > -tol.force_noise_n and max(friction) <= tol.mu * tol.friction_slack),
        min_normal_force_n=float(min(normal)), max_friction_ratio=float(max(friction)),
        max_cop_ratio=float(max(cop)), min_swing_clearance_m=float(swing_min),
        min_mid_swing_clearance_m=float(mid_min), max_base_tilt_deg=tilt,
        final_target_error_m=float(max(errors)), final_com_error_m=com_error,
        final_yaw_error_deg=float(max(yaw_errors)), com_height_error_m=checkpoint_error,
        failures=[], accepted=False,
    )
    failures = []
    if not converged:
        failures.append("solver did not meet its stopping criterion")
    if not dynamics_feasible:
        failures.append("dynamics gaps not closed")
    if joint_ratio > tol.limit_ratio:
        failures.append(f"joint position limit exceeded (ratio {joint_ratio:.3f})")
    if velocity_ratio > tol.limit_ratio:
        failures.append(f"joint velocity limit exceeded (ratio {velocity_ratio:.3f})")
    if torque_ratio > tol.limit_ratio:
        failures.append(f"torque limit exceeded (ratio {torque_ratio:.3f})")
    if not report.friction_cone_ok:
        failures.append(f"friction cone violated (min normal {report.min_normal_force_n:.1f} N, "
                        f"friction ratio {report.max_friction_ratio:.2f})")
    if report.max_cop_ratio > tol.cop_ratio:
        failures.append(f"centre of pressure off the sole (ratio {report.max_cop_ratio:.2f})")
    if swing_min < -tol.swing_penetration_m or mid_min < tol.mid_swing_clearance_m:
        failures.append(f"swing foot hits the ground or stairs (clearance {swing_min:.3f} / {mid_min:.3f} m)")
    if tilt > tol.max_tilt_deg:
        failures.append(f"base tilted {tilt:.1f} degrees")
    if report.final_target_error_m > tol.final_error_m or report.final_yaw_error_deg > tol.final_yaw_error_deg:
        failures.append(f"final feet off target ({report.final_target_error_m:.3f} m, "
                        f"{report.final_yaw_error_deg:.1f} deg)")
    if checkpoint_error > tol.final_error_m:
        failures.append(f"CoM height target missed by {checkpoint_error:.3f} m")
    report.failures = failures
    report.accepted = not failures
    return report


def _runs(indices: list[int]) -> list[list[int]]:
    """Consecutive runs in a sorted list of knot indices."""
    runs: list[list[int]] = []
    for k in indices:
        if runs and k == runs[-1][-1] + 1:
            runs[-1].append(k)
        else:
            runs.append([k])
    return runs
