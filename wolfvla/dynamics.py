"""The terms of the paper's equation (2) on the robot, from both engines.

    M(q) ddq + b(q, dq) = S^T tau + sum_k J_k(q)^T lambda_k

Pinocchio gives each term directly; MuJoCo's are converted to Pinocchio's velocity
coordinates (base linear velocity in the body frame) so the two can be compared
term by term (tests/robot, notebook 01).
"""

from __future__ import annotations

import mujoco
import numpy as np
import pinocchio as pin

from wolfvla.robot import rh5_constants as rh5
from wolfvla.robot.model import RobotModel
from wolfvla.robot.state import pinocchio_to_mujoco, quat_wxyz_to_matrix


def mass_matrix(model: pin.Model, q: np.ndarray) -> np.ndarray:
    """M(q), symmetric (nv x nv), armature included."""
    m = pin.crba(model, model.createData(), q)
    return np.triu(m) + np.triu(m, 1).T


def nonlinear_effects(model: pin.Model, q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """b(q, dq): Coriolis, centrifugal and gravity terms."""
    return pin.nle(model, model.createData(), q, v)


def selection_matrix(model: pin.Model) -> np.ndarray:
    """S (nu x nv): picks the actuated velocities, the free flyer is unactuated."""
    nu = model.nv - 6
    return np.hstack([np.zeros((nu, 6)), np.eye(nu)])


def contact_jacobians(model: pin.Model, q: np.ndarray, frames=tuple(rh5.FEET_SITES.values()),
                      reference=pin.LOCAL_WORLD_ALIGNED) -> dict[str, np.ndarray]:
    """J_k(q) (6 x nv) of each foot sole frame: 6D contacts, as in the OCP."""
    data = model.createData()
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    return {f: pin.getFrameJacobian(model, data, model.getFrameId(f), reference) for f in frames}


def mujoco_dynamics(robot: RobotModel, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """MuJoCo's M and b at (q, v), expressed in Pinocchio's coordinates.

    MuJoCo's base linear velocity is in the world frame: qvel = T v with
    T = blockdiag(R, I). Then M_pin = T^T M_mj T and b_pin = T^T (b_mj + M_mj dT v),
    where dT v = (R (omega x v_lin), 0).
    """
    m = robot.mj_model
    data = mujoco.MjData(m)
    pinocchio_to_mujoco(robot, q, v, data.qpos, data.qvel)
    mujoco.mj_forward(m, data)
    full = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, data, full)
    rot = quat_wxyz_to_matrix(data.qpos[robot.mj_root_qpos_adr + 3:robot.mj_root_qpos_adr + 7])
    dof = np.r_[np.arange(robot.mj_root_dof_adr, robot.mj_root_dof_adr + 6), robot.mj_dof_adr]
    t = np.eye(robot.pin_model.nv)
    t[:3, :3] = rot
    m_mj = full[np.ix_(dof, dof)]
    dtv = np.zeros(robot.pin_model.nv)
    dtv[:3] = rot @ np.cross(v[3:6], v[:3])
    return t.T @ m_mj @ t, t.T @ (data.qfrc_bias[dof] + m_mj @ dtv)


def contact_forward_dynamics(model: pin.Model, q: np.ndarray, v: np.ndarray, tau: np.ndarray,
                             frames=tuple(rh5.FEET_SITES.values())) -> tuple[np.ndarray, np.ndarray]:
    """ddq and the contact wrenches lambda of eq. (2) with the given feet held fixed.

    Solves the KKT system [[M, J^T], [J, 0]] [ddq; -lambda] = [S^T tau - b; -dJ dq].
    """
    data = model.createData()
    jac = np.vstack(list(contact_jacobians(model, q, frames).values()))
    pin.forwardKinematics(model, data, q, v, np.zeros(model.nv))
    pin.updateFramePlacements(model, data)
    drift = np.concatenate([
        pin.getFrameClassicalAcceleration(model, data, model.getFrameId(f), pin.LOCAL_WORLD_ALIGNED).vector
        for f in frames
    ])
    mass = mass_matrix(model, q)
    rhs_dyn = selection_matrix(model).T @ tau - nonlinear_effects(model, q, v)
    k = jac.shape[0]
    kkt = np.block([[mass, jac.T], [jac, np.zeros((k, k))]])
    sol = np.linalg.solve(kkt, np.concatenate([rhs_dyn, -drift]))
    return sol[:model.nv], -sol[model.nv:]


def static_standing_torques(model: pin.Model, q: np.ndarray,
                            frames=tuple(rh5.FEET_SITES.values())) -> tuple[np.ndarray, np.ndarray]:
    """Joint torques and foot wrenches that hold q still (ddq = dq = 0).

    The free-flyer rows of g(q) = S^T tau + J^T lambda fix the wrenches; the
    minimum-norm solution shares the weight between the feet. Returns (tau, lambda).
    """
    g = pin.computeGeneralizedGravity(model, model.createData(), q)
    jac = np.vstack(list(contact_jacobians(model, q, frames).values()))
    wrenches = np.linalg.lstsq(jac[:, :6].T, g[:6], rcond=None)[0]
    tau = g[6:] - jac[:, 6:].T @ wrenches
    return tau, wrenches
