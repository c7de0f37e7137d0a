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
# # 05 · Building the dataset
#
# The dataset machine samples tasks from the training split, solves their OCPs,
# executes each solution in MuJoCo physics with the feedback expert (a nominal rollout
# and DART rollouts with noise on the executed joint targets, labelled with the
# expert's clean action), renders the ego camera, writes an instruction, and stores
# everything as a LeRobot v3.0 dataset. From the command line:
#
#     wolfvla generate --preset tiny --workers 2 --out data/tiny
#     wolfvla validate data/tiny
#
# Here a small run, then a look inside.

# %%
import tempfile
from dataclasses import replace
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

import wolfvla  # noqa: F401
from wolfvla.config import get_preset, smoke_mode
from wolfvla.dataset import schema
from wolfvla.dataset.validate import validate
from wolfvla.dataset.writer import EPISODES_TABLE, STATISTICS
from wolfvla.generate import generate
from wolfvla.reports.notebook import setup_notebook

SMOKE = smoke_mode()
setup_notebook()
config = get_preset("tiny").dataset
if SMOKE:
    config = replace(config, families=("walk_forward", "squat"))
print(config)

# %%
root = Path(tempfile.mkdtemp()) / "dataset"
summary = generate(config, root, workers=2, progress=False)
print({k: v for k, v in summary.items() if k != "timing"})
print("timing [s]:", summary["timing"])

# %% [markdown]
# ## The statistics table (paper layout) and the episode table

# %%
print((root / STATISTICS).read_text())
table = pd.read_parquet(root / EPISODES_TABLE)
table[["episode_index", "family", "target_colour", "target_type", "horizon", "rollout", "noise_std",
       "frames", "ocp_iterations", "expert_max_base_error_m", "instruction"]]

# %% [markdown]
# ## Validation

# %%
# NBVAL_CHECK_OUTPUT
print("problems:", validate(root))

# %% [markdown]
# ## Reading it back with LeRobot
# `delta_timestamps` gives 16-step action chunks; images come back decoded from the
# AV1 video.

# %%
from lerobot.datasets.lerobot_dataset import LeRobotDataset

dataset = LeRobotDataset(config.repo_id, root=root, delta_timestamps={"action": [i / schema.FPS for i in range(16)]})
sample = dataset[10]
print({k: tuple(v.shape) for k, v in sample.items() if hasattr(v, "shape")})
print("task:", sample["task"])

# %% [markdown]
# ## Nominal against perturbed rollouts
# The perturbed rollout visits states the nominal one never reaches, and labels them
# with the expert's clean action: what a cloned policy needs to learn feedback.

# %%
knee = 7 + schema.STATE_NAMES[7:32].index("LLKnee.pos")
fig, axes = plt.subplots(1, 2, figsize=(10, 3.2))
first = table[table["family"] == config.families[0]]
starts = np.r_[0, np.cumsum(table["frames"].to_numpy())]
for _, row in first.iterrows():
    rows = range(starts[row["episode_index"]], starts[row["episode_index"]] + row["frames"])
    state = np.stack([dataset.hf_dataset[int(i)][schema.STATE_KEY] for i in rows])
    action = np.stack([dataset.hf_dataset[int(i)][schema.ACTION_KEY] for i in rows])
    label = f"{row['rollout']} (noise {row['noise_std']:.2f} rad)"
    axes[0].plot(np.arange(len(rows)) * 0.03, state[:, knee], label=label)
    axes[1].plot(np.arange(len(rows)) * 0.03, action[:, knee - 7], label=label)
axes[0].set_title("left knee angle [rad]")
axes[1].set_title("recorded action: left knee delta target [rad]")
for ax in axes:
    ax.set_xlabel("t [s]")
    ax.legend(fontsize=8)
fig.tight_layout()

# %%
frames = [dataset[int(i)][schema.IMAGE_KEY].permute(1, 2, 0).numpy() for i in np.linspace(0, len(dataset) - 1, 4)]
fig, axes = plt.subplots(1, 4, figsize=(10, 2.8))
for ax, image in zip(axes, frames):
    ax.imshow(image)
    ax.axis("off")
fig.suptitle("ego frames decoded from the dataset")
