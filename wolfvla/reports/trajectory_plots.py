"""Plots of a solved trajectory: CoM, feet, torques, contact forces, solver convergence."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pinocchio as pin

from wolfvla.robot import rh5_constants as rh5
from wolfvla.robot.model import RobotModel
from wolfvla.trajectory import Trajectory


def com_and_feet(traj: Trajectory, robot: RobotModel) -> tuple[np.ndarray, np.ndarray]:
    """CoM (T+1, 3) and sole positions (T+1, 2, 3) along the trajectory."""
    model = robot.pin_model
    data = model.createData()
    ids = [model.getFrameId(rh5.FEET_SITES[f]) for f in ("left", "right")]
    com, feet = [], []
    for q in traj.q:
        com.append(pin.centerOfMass(model, data, q).copy())
        pin.updateFramePlacements(model, data)
        feet.append([data.oMf[i].translation.copy() for i in ids])
    return np.array(com), np.array(feet)


def plot_com_and_feet(traj: Trajectory, robot: RobotModel, axes=None):
    com, feet = com_and_feet(traj, robot)
    if axes is None:
        _, axes = plt.subplots(1, 2, figsize=(10, 3.5))
    ax = axes[0]
    ax.plot(feet[:, 0, 0], feet[:, 0, 1], color="tab:blue", lw=1, label="left sole")
    ax.plot(feet[:, 1, 0], feet[:, 1, 1], color="tab:red", lw=1, label="right sole")
    ax.plot(com[:, 0], com[:, 1], color="k", lw=1.5, label="CoM")
    ax.plot(traj.com_ref[:, 0], traj.com_ref[:, 1], ".", color="0.6", ms=2, label="CoM target")
    for step in traj.footsteps:
        ax.plot(step["x"], step["y"], "s", mfc="none", color="tab:blue" if step["swing"] == "left" else "tab:red")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_title("top view: soles, CoM and footsteps")
    ax.legend(fontsize=7)
    ax = axes[1]
    ax.plot(traj.t, feet[:, 0, 2], color="tab:blue", label="left sole z")
    ax.plot(traj.t, feet[:, 1, 2], color="tab:red", label="right sole z")
    ax.plot(traj.t, com[:, 2] - 1.0, color="k", label="CoM z - 1 m")
    ax.plot(traj.t[:-1], traj.com_ref[:, 2] - 1.0, ":", color="0.5", label="CoM target z - 1 m")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("[m]")
    ax.set_title("heights")
    ax.legend(fontsize=7)
    return axes


def plot_torques(traj: Trajectory, robot: RobotModel, ax=None):
    """|tau| / effort limit of each joint group over time (1 = at the limit)."""
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 3.5))
    ratio = np.abs(traj.tau) / robot.effort_limit
    groups = {"hips": [j for side in rh5.HIP_JOINTS.values() for j in side],
              "knees": [j for side in rh5.KNEE_JOINTS.values() for j in side],
              "ankles": [j for side in rh5.ANKLE_JOINTS.values() for j in side],
              "torso": list(rh5.TORSO_JOINTS), "arms": list(rh5.ARM_JOINTS)}
    for name, joints in groups.items():
        ax.plot(traj.t[:-1], ratio[:, robot.joint_indices(joints)].max(axis=1), label=name, lw=1)
    ax.axhline(1.0, color="k", ls="--", lw=0.8)
    ax.set_ylim(0, 1.05)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("max |tau| / limit")
    ax.set_title("torques against the effort limits")
    ax.legend(fontsize=7, ncol=2)
    return ax


def plot_contact_forces(traj: Trajectory, ax=None):
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 3.5))
    t = traj.t[:-1]
    for j, (foot, color) in enumerate([("left", "tab:blue"), ("right", "tab:red")]):
        ax.plot(t, traj.forces[:, j, 2], color=color, label=f"{foot} normal")
        tangential = np.hypot(traj.forces[:, j, 0], traj.forces[:, j, 1])
        ax.plot(t, tangential, color=color, ls=":", label=f"{foot} tangential")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("[N]")
    ax.set_title("contact forces")
    ax.legend(fontsize=7)
    return ax


def plot_convergence(traj: Trajectory, ax=None):
    if ax is None:
        _, ax = plt.subplots(figsize=(5, 3.5))
    history = traj.solver["history"]
    ax.semilogy(history["cost"], label="cost")
    ax.semilogy(history["stop"], label="stopping criterion")
    ax.set_xlabel("Box-FDDP iteration")
    ax.set_title(f"convergence ({traj.solver['iterations']} iterations)")
    ax.legend(fontsize=7)
    return ax


def plot_cost_terms(traj: Trajectory, ax=None):
    if ax is None:
        _, ax = plt.subplots(figsize=(5, 3.5))
    names = sorted(traj.cost_terms, key=traj.cost_terms.get, reverse=True)
    values = [max(traj.cost_terms[n], 1e-12) for n in names]
    ax.barh(names, values)
    ax.set_xscale("log")
    ax.invert_yaxis()
    ax.set_xlabel("weighted cost over the motion")
    ax.set_title("cost terms at the solution")
    return ax


def trajectory_overview(traj: Trajectory, robot: RobotModel, path=None):
    """All of the above in one figure (saved to ``path`` if given)."""
    fig, axes = plt.subplots(2, 3, figsize=(15, 7.5))
    plot_com_and_feet(traj, robot, axes=axes[0, :2])
    plot_convergence(traj, axes[0, 2])
    plot_torques(traj, robot, axes[1, 0])
    plot_contact_forces(traj, axes[1, 1])
    plot_cost_terms(traj, axes[1, 2])
    fig.suptitle(f"{traj.family} {traj.params}: accepted={traj.accepted}", fontsize=11)
    fig.tight_layout()
    if path is not None:
        fig.savefig(path)
    return fig
