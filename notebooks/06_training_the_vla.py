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
# # 06 · Training the VLA
#
# WOLF-VLA reads the ego image, the tagged instruction and the robot's state, and
# predicts delta joint targets. The paper fine-tunes GR00T N1.5-3B; here the same shape is
# built from encoders that ship inside PyPI wheels (EfficientNet-Lite0, all-MiniLM-L6-v2,
# both frozen) and one of two action experts: the CPU default, an MLP conditioned on a small
# vector, or GR00T's layout (`expert=dit`: a VL adapter and a flow-matching DiT), the one a
# GPU would train. The default departs from the paper in three ways, each measured closed
# loop on `small` (`benchmarks/results/small/vla_small.md`): one action per query (GR00T's
# chunk of 16 fell where one action walks), one regression pass instead of flow matching
# (`head="flow"` keeps K Euler steps), and vision and language reaching the head only as
# an *estimate of the task*: a small network reads the words, the tags' numbers and a
# 4-value view of the image and says where the goal is (range, bearing, heading), and the
# state's pose moves it into the robot's frame every step. Wide vision-language features
# name the training episode, and a head given them memorises episodes instead of learning
# the feedback law (`benchmarks/results/vla_probe.md`); the estimate carries only the task.
# The head itself reads what the hand-made clone reads: the body's state without the world
# position and yaw, the tags' presence flags but not their distances, and in training the
# exact goal the estimate stands for. Anything else that is constant over an episode (where
# it started, how far the walk was) names the training plan; on `small` these defaults get
# 84.1% over the seven tasks against 79.5% with the raw state and the numbers (three and
# two seeds).
# From the command line:
#
#     wolfvla train --policy wolfvla --preset small --dataset data/datasets/small --out data/vla/run
#     wolfvla select-checkpoint data/vla/run --preset small --workers 2
#     wolfvla evaluate --policy data/vla/run --preset small --workers 2 --out data/vla/run/eval
#
# `lerobot-train --policy.type=wolfvla` and `lerobot-eval` take it too (the
# `lerobot_policy_wolfvla` plugin). Success is measured closed loop in physics; the loss
# curve below is a diagnostic.

# %%
import json
import tempfile
from dataclasses import replace
from pathlib import Path

import matplotlib.pyplot as plt
import pandas as pd

from wolfvla.config import get_preset, smoke_mode, smoke_run
from wolfvla.generate import generate
from wolfvla.reports.notebook import setup_notebook

SMOKE = smoke_mode()
setup_notebook()
work = Path(tempfile.mkdtemp())
cache_dir = work / "cache"
if SMOKE and smoke_run() is not None:  # the test command's tiny dataset, its features already cached
    dataset, cache_dir = smoke_run() / "dataset", smoke_run() / "cache"
elif SMOKE:  # one family, two plans (the task estimator holds one out of each fit): minutes on 2 cores
    dataset = work / "dataset"
    generate(replace(get_preset("tiny").dataset, families=("squat",), plans_per_family=2), dataset, workers=2,
             progress=False)
else:
    dataset = Path("../data/datasets/small")
print(dataset, pd.read_parquet(dataset / "meta" / "wolfvla_episodes.parquet").shape[0], "episodes")

# %% [markdown]
# ## The architecture
# Frozen parts in grey, trained parts in blue with their parameter counts. Vision and
# language are read every m = 3 control steps (GR00T's two rates); the task estimate
# follows the state, and the action expert runs, every 30 ms step. The actions are deltas
# from the *measured* joints, so running a chunk open loop would be replay, and replay
# falls. The task estimator is fitted before the head; the head trains on the goal the
# estimate stands for (what the full state says), as the clone trains on its parsed goal,
# and closed loop it follows the estimate (`task_training_estimate="cross_fitted"` trains
# it on estimates from folds of plans their estimator never saw instead).

# %%
from wolfvla.policy.vla.modeling_wolfvla import WolfVLAPolicy
from wolfvla.policy.vla.train import make_config
from wolfvla.reports.vla_figures import architecture_figure

config = make_config(dataset)
architecture_figure(WolfVLAPolicy(config))
plt.show()

# %% [markdown]
# ## Encode once: the feature cache
# With frozen encoders the features of a dataset never change, so they are computed
# once (the frames a closed-loop refresh would see: every third) and training reads
# them from disk. The cache is keyed on the videos, the instructions and the encoders'
# fingerprints; change any and that part is rebuilt.

# %%
from wolfvla.policy.vla.cache import build_feature_cache

cache = build_feature_cache(dataset, config.vl_refresh_every, cache_dir, workers=2, progress=False)
print(cache.path.name, "vision rows", cache.vision.shape, "instructions", len(cache.texts))

# %% [markdown]
# ## A short training run
# The paper's recipe (AdamW, warm-up and cosine decay, gradient clipping) at the fast
# head's batch of 256, LeRobot's checkpoint layout, a CSV log and the loss curve. The task
# estimator is fitted first (1500 steps; 100 here in the smoke run), its error per target
# on the training frames written to `task_fit.json` (held-out plans' errors with
# `cross_fitted`).

# %%
from wolfvla.policy.vla.train import TrainSettings, train_vla

steps = 60 if SMOKE else 2000
checkpoint = train_vla(dataset, work / "run", TrainSettings(steps=steps, save_every=steps, log_every=10),
                       {"task_steps": 100} if SMOKE else None, cache_dir=cache_dir, progress=False)
print(sorted(p.name for p in checkpoint.iterdir()))
fit = json.loads((work / "run" / "task_fit.json").read_text())
error = next(key for key in fit if key.endswith("_rmse"))  # in_sample, or cross_fitted over folds of plans
print(f"task estimator: {fit['plans']} plans, the head trained on {fit['head_reads']};", error, fit[error])
log = pd.read_csv(work / "run" / "train_log.csv")
plt.figure(figsize=(5, 2.5))
plt.semilogy(log["step"], log["loss"])
plt.xlabel("step")
plt.ylabel("training loss")
plt.show()

# %% [markdown]
# ## One closed-loop rollout
# The checkpoint is loaded through LeRobot (`get_policy_class("wolfvla").from_pretrained`
# and the saved processors) and driven in MuJoCo physics on an evaluation-split task it
# never saw; it is given the observation only. With a few dozen training steps it does
# not squat yet: the point here is the path, not the number.

# %%

from wolfvla.benchmark.lerobot_policy import LeRobotCheckpointPolicy
from wolfvla.env.wolfvla_env import WolfVLAEnv
from wolfvla.reports.vla_figures import ego_strip
from wolfvla.task.references import ReferenceCache

policy = LeRobotCheckpointPolicy(work / "run")
env = WolfVLAEnv(family="squat", horizon="S", references=ReferenceCache())
observation, info = env.reset(seed=0, options={"task_seed": 0})
policy.reset(observation)
frames, times, done, step = [], [], False, 0
while not done:
    if step % 30 == 0:
        frames.append(observation["image"].copy())
        times.append(step * 0.03)
    observation, _, terminated, truncated, info = env.step(policy.act(observation))
    done, step = terminated or truncated, step + 1
print(env.instruction)
print("success:", info["is_success"], "| steps:", step)
ego_strip(frames[:: max(1, len(frames) // 6)][:6], times[:: max(1, len(frames) // 6)][:6],
          f"WOLF-VLA ({steps} steps) on an unseen squat: success {info['is_success']}")
plt.show()
env.close()
