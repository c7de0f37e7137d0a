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
# The WOLF-VLA benchmark judges a policy on episodes it cannot have memorised:
# evaluation-split scenes (object-colour pairs never seen in training) and **motions
# whose parameters no training plan shares** (each with its own, unseen OC reference),
# over horizons S, M, L, with and without distractors, from perturbed starts. A policy
# is told only what a robot would know (state, ego image, instruction); the examiner
# keeps the task and its reference to itself. A benchmark must first prove it measures
# something: the OC expert succeeds, a robot that stands upright but goes nowhere fails,
# and so does one that collapses. From the command line:
#
#     wolfvla evaluate --policy expert --preset small --workers 2 --out data/eval/expert
#     wolfvla evaluate --policy clone --dataset data/runs/tiny/dataset --out data/eval/clone
#     wolfvla evaluate --policy stand --instruction empty --image off --state proprio --push 1 --out ...

# %%
import tempfile
from pathlib import Path

import gymnasium as gym
import matplotlib.pyplot as plt
from IPython.display import Markdown, display

import wolfvla  # noqa: F401  (registers wolfvla/<Task>-v0)
from wolfvla.benchmark.policies import ExpertPolicy, StandPolicy, ZeroPolicy
from wolfvla.benchmark.protocol import episode_specs, evaluate, get_benchmark
from wolfvla.benchmark.unseen import training_parameters
from wolfvla.config import get_preset, smoke_mode
from wolfvla.reports.evaluation_tables import write_evaluation_tables
from wolfvla.reports.notebook import setup_notebook
from wolfvla.reports.split_figures import parameter_split_figure
from wolfvla.scene.tasks import sample_task
from wolfvla.task.references import ReferenceCache

SMOKE = smoke_mode()
setup_notebook()
references = ReferenceCache()  # the unseen OC references, solved once, cached in data/benchmark

# %% [markdown]
# ## Unseen motions by construction
# Each family's motion parameters are cut into bands, alternating between the training
# and the evaluation split like a checkerboard, with a quarter band left empty on each
# side of every edge (`wolfvla.scene.parameter_split`). Every evaluation task is then at
# least half a band from any task the dataset generation could ever solve; the
# benchmark measures that distance for every episode.

# %%
training = training_parameters(get_preset("small").dataset)
evaluation = {}
for spec in episode_specs(get_benchmark("small")):
    if not spec.distractors:
        task = sample_task(spec.family, spec.task_seed, "eval", horizon=spec.horizon)
        evaluation.setdefault(spec.family, []).append(task.params)
fig = parameter_split_figure(training, evaluation)

# %% [markdown]
# ## One episode in the gymnasium environment
# `info` says only whether the task is solved; the examiner's view of the episode
# (`episode_record()`) holds the reference, which only a reference policy is given.

# %%
env = gym.make("wolfvla/StairsUp-v0", horizon="S", distractors=True, references=references)
observation, info = env.reset(seed=3)
print(observation["instruction"])
print("info:", info)
record = env.unwrapped.episode_record()
print("examiner only:", record.reference.id, record.task.params, "start offsets", record.start)
policy = ExpertPolicy()
policy.give_reference(record.reference)  # the expert is a reference policy
policy.reset(observation)
frames, done, steps = [observation["image"]], False, 0
while not done:
    observation, reward, terminated, truncated, info = env.step(policy.act(observation))
    done, steps = terminated or truncated, steps + 1
    if steps % 60 == 0:
        frames.append(observation["image"])
print(info, "after", steps, "steps; goal first met at step", record.tracker.goal_counted_at)

# %%
# NBVAL_CHECK_OUTPUT
print("expert climbed every stair and held:", info["is_success"] and record.tracker.soft_success == 1.0)

# %%
fig, axes = plt.subplots(1, min(5, len(frames)), figsize=(11, 2.6))
for ax, image in zip(axes, frames):
    ax.imshow(image)
    ax.axis("off")
fig.suptitle("ego camera during the expert's climb")

# %% [markdown]
# ## The protocol: expert, stand and zero
# Tasks x horizons x distractor settings x rollouts, seeded. Success needs the goal met
# while upright and still, then held for 1 s. Here the tiny preset (in smoke mode two
# families).

# %%
config = get_benchmark("tiny", families=("walk_forward", "squat") if SMOKE else None)
out = Path(tempfile.mkdtemp())
results = {policy.name: evaluate(policy, config, out / policy.name, progress=False)
           for policy in (ExpertPolicy(), StandPolicy(), ZeroPolicy())}
for name, result in results.items():
    print(f"{name:6s} success {result['success']:5.1f}%  fell {result['fell']:5.1f}%  ({result['episodes']} episodes, "
          f"nearest training task {result['min_nearest_train_distance']:.2f} bands away)")

# %%
# NBVAL_CHECK_OUTPUT
print("expert >= 98%:", results["expert"]["success"] >= 98.0, "| stand, zero <= 2%:",
      results["stand"]["success"] <= 2.0 and results["zero"]["success"] <= 2.0)

# %% [markdown]
# ## Table I (paper layout)
# Success per task, horizon and distractor setting, and the range-of-motion error of
# hip, knee and ankle: the ROM of each swing phase (the swinging leg's joint), averaged
# across the steps of the successful episodes, against the same for their references,
# normalised by the largest mean reference ROM of that joint over the preset's whole
# reference set. For stairs, "Succ." is the soft success rate. The benchmark wrote each
# policy's results (`aggregate.csv`); the reports turn them into the paper's tables.

# %%
for name in ("expert", "stand", "zero"):
    write_evaluation_tables(out / name)
display(Markdown((out / "expert" / "table1.md").read_text()))
display(Markdown((out / "stand" / "table3.md").read_text()))

# %% [markdown]
# ## Why the episodes failed
# A rate says how often, not what to fix. Every record keeps where its episode ended
# against the goal (`end`: distance of the feet midpoint to it, heading error, still or
# not, base height, squatted deep enough), and `failures.md` gives each failure its
# first missed condition: a fall, or upright, too far, heading wrong, still moving, not
# squatted deep, not back up, stairs not all climbed. The stand policy never leaves its
# start; the zero policy falls.

# %%
display(Markdown((out / "stand" / "failures.md").read_text()))
display(Markdown((out / "zero" / "failures.md").read_text()))
