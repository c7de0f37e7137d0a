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
# # 04 · Tagging instructions
#
# Every episode carries a natural-language instruction generated from the task's
# metadata (paper, section "Natural Language Instruction"). The target's distance or
# spatial position is wrapped in `<DIST>..</DIST>`, the stepping or squat height, where
# it differs from the default, in `<HEIGHT>..</HEIGHT>`. Offline paraphrases stand in for
# the paper's GPT-4o ones: a training set that augments the text, and a held-out set for
# the paraphrasing ablation. Stripping the tags gives the "without spatial
# information" ablation.

# %%
import numpy as np

import wolfvla  # noqa: F401
from wolfvla.instructions import find_tags, instruct, paraphrase, read_spatial, strip_tags, well_formed
from wolfvla.instructions.templates import TEMPLATES
from wolfvla.ocp import SKILLS
from wolfvla.scene import sample_task

# %% [markdown]
# ## One instruction per family
# Deterministic for a seed; the numbers inside the tags come from the scene and the
# skill parameters of the same task.

# %%
for family in SKILLS:
    task = sample_task(family, seed=21)
    text = instruct(task, seed=0, paraphrase_rate=0.0)["instruction"]
    print(f"{family:15s} {text}")
    print(f"{'':15s} tags {find_tags(text)}  params {task.params}")

# %%
# NBVAL_CHECK_OUTPUT
texts = [instruct(sample_task(f, seed=s), seed=s)["instruction"] for f in SKILLS for s in range(30)]
print("all well formed:", all(map(well_formed, texts)), "| templates per family:",
      {f: len(v) for f, v in TEMPLATES.items()})

# %% [markdown]
# ## Reading the tags back
# The values are written in a fixed form, so a policy (or the no-vision `clone` baseline
# of the benchmark) can parse them.

# %%
task = sample_task("walk_around", seed=4)
text = instruct(task, seed=0)["instruction"]
print(text)
print(read_spatial("walk_around", find_tags(text)["DIST"][0]), "| target at", (task.scene.target.x, task.scene.target.y))

# %% [markdown]
# ## Paraphrases: training set and held-out set

# %%
task = sample_task("stairs_up", seed=8)
base = instruct(task, seed=0, paraphrase_rate=0.0)["instruction"]
print("template:   ", base)
for k in range(3):
    print("train para: ", paraphrase(base, task, np.random.default_rng(k), "train"))
for k in range(3):
    print("eval para:  ", paraphrase(base, task, np.random.default_rng(k), "eval"))

# %%
# NBVAL_CHECK_OUTPUT
train = {instruct(sample_task(f, seed=s), seed=s + 100 * k)["instruction"]
         for f in SKILLS for s in range(15) for k in range(3)}
held_out = {paraphrase(instruct(sample_task(f, seed=s), seed=s, paraphrase_rate=0.0)["instruction"],
                       sample_task(f, seed=s), np.random.default_rng(k), "eval")
            for f in SKILLS for s in range(15) for k in range(3)}
print("held-out paraphrases in the training text:", len(train & held_out))

# %% [markdown]
# ## Without spatial information

# %%
for family in ("walk_forward", "stairs_up_down", "squat"):
    text = instruct(sample_task(family, seed=3), seed=1, paraphrase_rate=0.0)["instruction"]
    print(text, "\n   ->", strip_tags(text))
