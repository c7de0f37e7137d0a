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
# # 03 · Rendering ego views
#
# The paper executes every OC trajectory in MuJoCo and records time-synchronised
# ego-camera frames (224 x 224, 120 degrees, 33.33 Hz). Here: the scenes (six target
# types, six colours, a 40 x 40 placement grid, distractors), the feedback expert
# executing a solved motion in physics, ego frames beside third-person views, and the
# fall detector catching an open-loop replay.

# %%
import matplotlib.pyplot as plt
import numpy as np

import wolfvla  # noqa: F401
from wolfvla.config import smoke_mode
from wolfvla.reports.notebook import setup_notebook
from wolfvla.ocp import make_skill, synthesize
from wolfvla.ocp.skills import SMALL_PARAMS
from wolfvla.scene import COLOURS, HELD_OUT, TARGET_TYPES, build_robot, sample_task
from wolfvla.scene.tasks import showcase_scene
from wolfvla.sim.execute import ExecutionConfig, execute, scene_robot
from wolfvla.sim.render import ChaseCamera, EgoCamera, colour_fraction
from wolfvla.sim.world import World

SMOKE = smoke_mode()
setup_notebook()

# %% [markdown]
# ## Every target type in every colour
# One row per type, one column per colour; the held-out combinations (evaluation only,
# never in training scenes) are marked. Staircases are shown through the stairs task.

# %%
print("held out for evaluation:", sorted(HELD_OUT))
fig, axes = plt.subplots(len(TARGET_TYPES), len(COLOURS), figsize=(9, 6.6))
for r, kind in enumerate(TARGET_TYPES):
    for c, colour in enumerate(COLOURS):
        world = World(build_robot(showcase_scene(kind, colour)))
        image = EgoCamera(world.model).render(world.data)
        ax = axes[r, c]
        ax.imshow(image[100:, 32:192])
        ax.set_xticks([]), ax.set_yticks([])
        ax.set_title(f"{colour} {kind}" + (" (eval)" if (kind, colour) in HELD_OUT else ""), fontsize=7)
fig.tight_layout()

# %% [markdown]
# ## Placements and distractors
# A task is sampled from a seed: target type and colour (from the training split),
# a cell of the family's 40 x 40 placement grid, the skill parameters that follow
# from it, and 0-3 distractors kept clear of the robot's path.

# %%
task = sample_task("walk_around", seed=12, distractors=3)
print(task.to_dict())
world = World(build_robot(task.scene))
fig, axes = plt.subplots(1, 2, figsize=(9, 3.4))
axes[0].imshow(EgoCamera(world.model).render(world.data))
axes[0].set_title("ego camera at the start")
axes[1].imshow(ChaseCamera(world.model, height=224, width=300, distance=6.0, elevation=-35).render(world.data))
axes[1].set_title("third person")
for ax in axes:
    ax.axis("off")

# %% [markdown]
# ## The expert in physics
# The OC solution's feedback law `u = u* - K (x - x*)`, turned into servo targets,
# tracks the plan in closed loop. The recorder keeps, every 30 ms, the state, the
# action (delta joint targets relative to the measured joints) and the ego image.

# %%
family = "walk_forward"
traj = synthesize(make_skill(family, **(SMALL_PARAMS[family] if SMOKE else {"distance": 2.0})))
robot, scene = scene_robot(traj)
episode = execute(traj, robot, ExecutionConfig(render=True, chase=True))
report = episode.report
print({k: report[k] for k in ("fell", "max_base_error_m", "final_target_error_m", "frames", "render_fps",
                              "realtime_factor", "accepted")})

# %%
# NBVAL_CHECK_OUTPUT
print("walked without falling, base within 3 cm of the plan:",
      (not report["fell"]) and report["max_base_error_m"] < 0.03)

# %%
picks = np.linspace(0, episode.frames - 1, 4).astype(int)
fig, axes = plt.subplots(2, 4, figsize=(10, 4.6))
for c, k in enumerate(picks):
    axes[0, c].imshow(episode.images[k])
    axes[0, c].set_title(f"ego, t = {episode.t[k]:.2f} s", fontsize=9)
    axes[1, c].imshow(episode.chase[k])
    share = colour_fraction(episode.images[k], COLOURS[scene.target.colour])
    axes[1, c].set_title(f"target pixels in ego: {100 * share:.2f}%", fontsize=9)
for ax in axes.flat:
    ax.axis("off")
fig.tight_layout()

# %% [markdown]
# ## The fall detector on an open-loop replay
# Without the feedback gains (planned positions and torques only) the robot drifts off
# the plan and, on a long enough walk, falls: the detector flags the base dropping or the
# torso tilting past 45 degrees.

# %%
long_walk = synthesize(make_skill("walk_forward", distance=1.0))  # 5 s: long enough to fall
robot, _ = scene_robot(long_walk)
closed = execute(long_walk, robot, ExecutionConfig(mode="expert"))
opened = execute(long_walk, robot, ExecutionConfig(mode="replay", stop_on_fall=False))
fig, ax = plt.subplots(figsize=(7, 3))
ax.plot(closed.t, closed.state[:, 2], label="expert (with K)")
ax.plot(opened.t, opened.state[:, 2], label="open-loop replay")
ax.axhline(0.55, color="k", ls="--", lw=0.8, label="fall threshold")
ax.set_xlabel("t [s]")
ax.set_ylabel("base height [m]")
ax.legend()
print("expert fell:", closed.report["fell"], "| replay fell:", opened.report["fell"],
      "| replay max base error [m]:", opened.report["max_base_error_m"])
