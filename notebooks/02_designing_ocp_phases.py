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
# # 02 · Designing OCP phases
#
# Every demonstration in WOLF-VLA is the solution of a multi-phase optimal-control
# problem (paper, eq. 3): contact phases $s = 1..S$, each with the same cost structure
# $\ell_s = \sum_n \alpha_n \Phi_n$ and its own targets, solved by Crocoddyl's Box-FDDP
# on Pinocchio's contact dynamics with the torque limits as box constraints.
#
# Here we write a phase plan by hand, look at the problem it becomes, solve it, and read
# the solution: per-term costs, CoM and feet, torques and contact forces, the checks.

# %%
import matplotlib.pyplot as plt
import numpy as np

import wolfvla  # noqa: F401
from wolfvla.config import smoke_mode
from wolfvla.reports.notebook import setup_notebook
from wolfvla.ocp import make_skill, synthesize
from wolfvla.ocp.builder import ProblemBuilder
from wolfvla.ocp.costs import WEIGHTS
from wolfvla.ocp.phases import DoubleSupport, FootPose, Hold, Step
from wolfvla.ocp.skills import SMALL_PARAMS
from wolfvla.ocp.solve import solve_plan
from wolfvla.reports import trajectory_plots as plots
from wolfvla.robot import RobotModel

SMOKE = smoke_mode()
setup_notebook()
robot = RobotModel.load()
builder = ProblemBuilder(robot)
x0 = builder.x_standing.copy()
feet = builder.feet_poses(x0[:32])
print({foot: (round(p.x, 3), round(p.y, 3)) for foot, p in feet.items()})

# %% [markdown]
# ## A plan, phase by phase
# Two steps forward: settle in double support (the CoM moves toward the first stance
# foot), swing the right foot 0.2 m ahead, double support again, bring the left foot
# alongside, and hold. Each `Step` ends with a touchdown impulse.

# %%
plan_phases = [
    DoubleSupport(knots=10),
    Step("right", FootPose(0.20, feet["right"].y), knots=25),
    DoubleSupport(knots=6),
    Step("left", FootPose(0.20, feet["left"].y), knots=25),
    Hold(knots=15),
]
plan = builder.build(x0, plan_phases)
kinds = [k.kind for k in plan.knots]
print(f"{len(plan.models)} models: {kinds.count('running')} knots of 30 ms, {kinds.count('impulse')} touchdowns")
contact = np.array([[f in k.contacts for f in ("left", "right")] for k in plan.knots if k.kind == "running"])
fig, ax = plt.subplots(figsize=(8, 1.6))
ax.imshow(contact.T, aspect="auto", cmap="Greys", interpolation="nearest")
ax.set_yticks([0, 1], ["left", "right"])
ax.set_xlabel("knot")
ax.set_title("contact schedule (black: in contact)")
fig.tight_layout()

# %% [markdown]
# ## The cost terms
# Each term is built by a `cost_<term>` function in `wolfvla.ocp.costs`, and its weight
# has the same name: Phi1 `com`, Phi2 `foot`, Phi5 `torque`, Phi6 `posture`, plus the
# terms that make the motion physically valid.

# %%
for term, weight in WEIGHTS.items():
    print(f"{term:15s} {weight:8.0e}")
print("costs of one single-support knot:", list(plan.models[20].differential.costs.costs.todict()))

# %% [markdown]
# ## Solve
# Box-FDDP starts from a kinematic guess (whole-body IK along the foot and CoM
# references, built phase after phase) and stops when its criterion drops below the
# threshold.

# %%
solution = solve_plan(builder, x0, plan)
print(f"converged: {solution.converged}, iterations: {solution.iterations}, "
      f"solve: {solution.solve_s:.2f} s for {kinds.count('running') * 0.03:.2f} s of motion")

# %%
# NBVAL_CHECK_OUTPUT
print("converged and dynamically feasible:", solution.converged and solution.feasible)

# %% [markdown]
# ## The same through the skill interface, with the checks
# `make_skill(family, **params)` writes such plans for the seven task families;
# `synthesize` solves and checks them and returns a `Trajectory`.

# %%
family = "walk_forward"
traj = synthesize(make_skill(family, **(SMALL_PARAMS[family] if SMOKE else {"distance": 1.0})))
report = traj.report
for key in ("accepted", "iterations", "max_joint_limit_ratio", "max_velocity_ratio", "max_torque_ratio",
            "friction_cone_ok", "max_cop_ratio", "min_mid_swing_clearance_m", "final_target_error_m"):
    print(f"{key:28s} {report[key]}")

# %%
# NBVAL_CHECK_OUTPUT
print("accepted:", traj.accepted, "| limits held:",
      max(report["max_joint_limit_ratio"], report["max_velocity_ratio"], report["max_torque_ratio"]) <= 1.0)

# %%
fig = plots.trajectory_overview(traj, robot)

# %% [markdown]
# ## Stairs
# A staircase is terrain shared with the scenes: footsteps land on the tread centres,
# the swing foot rises above the next tread before its toe crosses the riser.

# %%
stairs = synthesize(make_skill("stairs_up", **(SMALL_PARAMS["stairs_up"] if SMOKE else {})))
print("accepted:", stairs.accepted, "| footsteps (x, z):",
      [(round(s["x"], 2), round(s["z"], 2)) for s in stairs.footsteps])
fig, axes = plt.subplots(1, 2, figsize=(10, 3.3))
plots.plot_com_and_feet(stairs, robot, axes=axes)
fig.tight_layout()

# %% [markdown]
# ## Meshcat preview
# Plays the solved motion in a local meshcat viewer (skipped under nbval). From the
# command line: `wolfvla preview TRAJ.npz` or `wolfvla preview TRAJ.npz --html out.html`.

# %%
# NBVAL_SKIP
from wolfvla.viz.meshcat_view import animate, open_viewer, show_terrain

viz = open_viewer(robot)
show_terrain(viz, stairs.terrain)
animate(viz, stairs.q, stairs.dt)
viz.viewer.jupyter_cell()
