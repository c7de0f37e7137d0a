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
# # 07 · Running the benchmark
#
# The WOLF-VLA benchmark judges a policy on held-out episodes: evaluation-split scenes
# (object-colour combinations never seen in training), each with its own OC reference,
# over horizons S, M, L, with and without distractors. A benchmark must first prove
# that it measures something: the OC expert succeeds, a policy that holds still fails.
# From the command line:
#
#     wolfvla evaluate --policy expert --preset tiny --out data/eval/expert
#     wolfvla evaluate --policy clone --dataset data/tiny --out data/eval/clone

# %%
import tempfile
from pathlib import Path

import gymnasium as gym
import matplotlib.pyplot as plt
from IPython.display import Markdown, display

import wolfvla.env  # noqa: F401  (registers wolfvla/<Task>-v0)
from wolfvla.benchmark.policies import ExpertPolicy, ZeroPolicy
from wolfvla.benchmark.protocol import evaluate, get_benchmark
from wolfvla.benchmark.references import ReferenceCache
from wolfvla.config import smoke_mode
from wolfvla.reports.notebook import setup_notebook

SMOKE = smoke_mode()
setup_notebook()
references = ReferenceCache()  # held-out OC references, solved once, cached in data/benchmark

# %% [markdown]
# ## One episode in the gymnasium environment

# %%
env = gym.make("wolfvla/StairsUp-v0", horizon="S", distractors=True, references=references)
observation, info = env.reset(seed=3)
print(observation["instruction"])
print({k: info[k] for k in ("reference_id", "horizon", "distractors")})
policy = ExpertPolicy()
policy.reset(observation, info, env.unwrapped.reference)
frames, done = [observation["image"]], False
while not done:
    observation, reward, terminated, truncated, info = env.step(policy.act(observation))
    done = terminated or truncated
    if info["steps"] % 60 == 0:
        frames.append(observation["image"])
print({k: info[k] for k in ("is_success", "soft_success", "fell", "steps")})

# %%
# NBVAL_CHECK_OUTPUT
print("expert climbed every stair:", info["is_success"] and info["soft_success"] == 1.0)

# %%
fig, axes = plt.subplots(1, min(5, len(frames)), figsize=(11, 2.6))
for ax, image in zip(axes, frames):
    ax.imshow(image)
    ax.axis("off")
fig.suptitle("ego camera during the expert's climb")

# %% [markdown]
# ## The protocol: expert against zero
# Tasks x horizons x distractor settings x rollouts, seeded. Here the tiny preset (in
# smoke mode two families).

# %%
config = get_benchmark("tiny", families=("walk_forward", "squat") if SMOKE else None)
out = Path(tempfile.mkdtemp())
results = {name: evaluate(policy, config, out / name, progress=False)
           for name, policy in (("expert", ExpertPolicy()), ("zero", ZeroPolicy()))}
for name, result in results.items():
    print(f"{name:6s} success {result['success']:5.1f}%  fell {result['fell']:5.1f}%  ({result['episodes']} episodes)")

# %%
# NBVAL_CHECK_OUTPUT
print("expert >= 98%:", results["expert"]["success"] >= 98.0, "| zero <= 5%:", results["zero"]["success"] <= 5.0)

# %% [markdown]
# ## Table I (paper layout)
# Success per task, horizon and distractor setting, and the range-of-motion error of
# hip, knee and ankle against the OC references, normalised by the largest reference
# ROM of each joint over the tasks. For stairs, "Succ." is the soft success rate.

# %%
display(Markdown((out / "expert" / "table1.md").read_text()))
display(Markdown((out / "zero" / "table3.md").read_text()))
