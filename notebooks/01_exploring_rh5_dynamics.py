# ---
# jupyter:
#   jupytext:
#     formats: ipynb,py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # 01 · Exploring RH5's dynamics
#
# Every motion in WOLF-VLA obeys the contact-constrained dynamics of the paper's
# equation (2):
#
# $$ M(q)\,\ddot q + b(q, \dot q) = S^\top \tau + \sum_k J_k(q)^\top \lambda_k $$
#
# This notebook computes each term on the project's RH5 model with Pinocchio (the
# optimal-control side) and checks it against MuJoCo (the simulation side): both read
# the same file, `robots/rh5/rh5.xml`. All code lives in the `wolfvla` package.

# %%
import matplotlib.pyplot as plt
import numpy as np

import wolfvla  # noqa: F401  (sets headless rendering before MuJoCo loads)
from wolfvla import dynamics
from wolfvla.config import smoke_mode
from wolfvla.reports.notebook import setup_notebook
from wolfvla.robot import RobotModel, rh5_constants as rh5

SMOKE = smoke_mode()
setup_notebook()
robot = RobotModel.load()
pm = robot.pin_model
print(f"nq = {pm.nq}, nv = {pm.nv}, actuated joints = {len(robot.actuated_joints)}")
print(f"mass = {sum(i.mass for i in pm.inertias):.2f} kg")

# %% [markdown]
# ## The configuration
# `q` holds the free-flyer pose (position, quaternion x y z w) and the 25 joint angles;
# `v` the base twist in its own frame and the 25 joint velocities. The locked joints
# of the published 32-joint model (head, distal wrists) are folded into their parents.

# %%
q = robot.standing_q
print("base position", q[:3].round(3), " quaternion (xyzw)", q[3:7].round(3))
for group, names in [("left leg", rh5.LEFT_LEG_JOINTS), ("torso", rh5.TORSO_JOINTS),
                     ("left arm", rh5.LEFT_ARM_JOINTS)]:
    idx = robot.joint_indices(names)
    print(f"{group:9s}", {n: round(float(a), 3) for n, a in zip(names, q[7:][idx])})

# %% [markdown]
# ## M(q), b(q, dq), S and the foot Jacobians J_k

# %%
rng = np.random.default_rng(0)
v = rng.normal(scale=0.5, size=pm.nv)
M = dynamics.mass_matrix(pm, q)
b = dynamics.nonlinear_effects(pm, q, v)
S = dynamics.selection_matrix(pm)
J = dynamics.contact_jacobians(pm, q)
print("M", M.shape, " b", b.shape, " S", S.shape, " J_k", {k: j.shape for k, j in J.items()})

fig, axes = plt.subplots(1, 2, figsize=(9, 3.8))
im = axes[0].imshow(np.log10(np.abs(M) + 1e-6), cmap="viridis")
axes[0].set_title("log10 |M(q)|: base (0-5), legs, torso, arms")
fig.colorbar(im, ax=axes[0], shrink=0.8)
axes[1].imshow(np.abs(J["left_sole"]) > 1e-12, cmap="Greys", aspect="auto")
axes[1].set_title("non-zeros of J_left_sole (6 x nv)")
fig.tight_layout()

# %% [markdown]
# ## The same terms from MuJoCo
# MuJoCo's free-joint velocity has its linear part in the world frame. With
# `qvel = T v`, `T = blockdiag(R, I)`, its terms become `T^T M T` and
# `T^T (b + M dT v)`. At random states within the joint limits the two engines agree
# to machine precision.

# %%
worst_m = worst_b = 0.0
lo = np.r_[-np.ones(7), robot.lower_position_limit]
hi = np.r_[np.ones(7), robot.upper_position_limit]
import pinocchio as pin

for _ in range(5 if SMOKE else 50):
    qr = pin.randomConfiguration(pm, lo, hi)
    vr = rng.normal(size=pm.nv)
    m_mj, b_mj = dynamics.mujoco_dynamics(robot, qr, vr)
    worst_m = max(worst_m, np.abs(m_mj - dynamics.mass_matrix(pm, qr)).max() / np.abs(m_mj).max())
    b_pin = dynamics.nonlinear_effects(pm, qr, vr)
    worst_b = max(worst_b, np.abs(b_mj - b_pin).max() / np.abs(b_pin).max())
print(f"max relative difference: M {worst_m:.1e}, b {worst_b:.1e}")

# %%
# NBVAL_CHECK_OUTPUT
print("engines agree (rel. 1e-8):", worst_m < 1e-8 and worst_b < 1e-8)

# %% [markdown]
# ## Standing: equation (2) with both feet in contact
# At rest the free-flyer rows of (2) fix the foot wrenches; the joint rows then give
# the torques. Feeding those torques into the contact forward dynamics (the KKT system
# of (2) with the 6D foot constraints) gives zero acceleration: the posture is held.

# %%
tau, wrenches = dynamics.static_standing_torques(pm, q)
ddq, lam = dynamics.contact_forward_dynamics(pm, q, np.zeros(pm.nv), tau)
weight = sum(i.mass for i in pm.inertias) * 9.81
print(f"vertical foot forces: {lam[2]:.1f} N + {lam[8]:.1f} N = {lam[2] + lam[8]:.1f} N (weight {weight:.1f} N)")
print(f"max |ddq| = {np.abs(ddq).max():.1e}")
top = np.argsort(-np.abs(tau))[:5]
print("largest holding torques:", {robot.actuated_joints[i]: round(float(tau[i]), 1) for i in top})

# %%
# NBVAL_CHECK_OUTPUT
print("held still:", bool(np.abs(ddq).max() < 1e-8), "| weight carried:", bool(abs(lam[2] + lam[8] - weight) < 1e-6))

# %% [markdown]
# ## A look at the robot (meshcat)
# Opens a local meshcat server; skipped under nbval.

# %%
# NBVAL_SKIP
from wolfvla.viz.meshcat_view import open_viewer

viz = open_viewer(robot)
viz.viewer.jupyter_cell()

# %% [markdown]
# ## The ego camera
# A 224 x 224 image with a 120 degree field of view (square image: horizontal and
# vertical alike) from the head, rendered headless with EGL, next to a third-person view.

# %%
from wolfvla.sim.render import ChaseCamera, EgoCamera
from wolfvla.sim.world import World

world = World(robot)
ego = EgoCamera(world.model).render(world.data)
chase = ChaseCamera(world.model, height=224, width=300).render(world.data)
fig, axes = plt.subplots(1, 2, figsize=(8, 3.3))
for ax, image, title in zip(axes, [ego, chase], ["ego camera (224 x 224, 120°)", "third person"]):
    ax.imshow(image)
    ax.set_title(title)
    ax.axis("off")
print("ego image", ego.shape, ego.dtype)
