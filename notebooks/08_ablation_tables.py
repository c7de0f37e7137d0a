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
# # 08 · Ablations, robustness, safety and the paper's tables
#
# The last stage reads results, it does not make them. Three commands make them:
#
#     wolfvla ablate --preset small --dataset data/small/dataset      # Table III: one switch per variant
#     wolfvla robustness --preset small                               # the same episodes, pushed
#     wolfvla paper --preset small --out paper/small                  # every table and figure from disk
#     wolfvla paper --results benchmarks/results/small --out DIR      # the same from the committed records
#
# `wolfvla ablate` trains each variant of WOLF-VLA within the same wall-clock budget
# (its steps come from a timed calibration of that variant's own training) and examines
# it on the same part of the protocol. `wolfvla paper` writes Tables I, II and III, the
# dataset statistics, the robustness and the safety tables, each in markdown and LaTeX
# with the paper's published numbers beside ours, marked, and names every missing
# result with the command that makes it.
#
# This notebook reads `data/runs/<preset>/`. Under nbval (smoke mode) it first makes a
# miniature of it in a few minutes: a two-plan squat dataset, the expert, three ablation
# variants (two of four training steps) and a pushed run, so the numbers below are a test of
# the machinery, not results.

# %%
import json
import tempfile
from dataclasses import replace
from pathlib import Path

import matplotlib.pyplot as plt
import pandas as pd
from IPython.display import Image, Markdown, display

from wolfvla.config import get_preset, smoke_mode, smoke_run
from wolfvla.reports.notebook import setup_notebook
from wolfvla.results_layout import RunsLayout, project_root

SMOKE = smoke_mode()
setup_notebook()
PRESET = "tiny" if SMOKE else "small"
# the study's records as the repository keeps them (benchmarks/vla_small.py --records), else data/runs
RECORDS = project_root() / "benchmarks" / "results" / PRESET
layout = RunsLayout(RECORDS) if not SMOKE and (RECORDS / "eval").is_dir() else RunsLayout.for_preset(PRESET)
print(layout.root, "exists" if layout.root.is_dir() else "missing")

# %% [markdown]
# ## The variants
# Each variant changes one switch. Some train (their switch is in the training data or
# the model); the others examine another variant's run another way (the full model on
# held-out paraphrases; the flow variant with another K; the executed chunk), so they cost
# an evaluation only.

# %%
from wolfvla.studies.ablations import VARIANTS

display(pd.DataFrame([{"variant": v.name, "row": v.label, "trains": v.reuses is None,
                       "switch": {**v.train, **v.config, **v.inference, **v.protocol} or "-",
                       "paper's row": v.paper or "(ours)"} for v in VARIANTS.values()]))

# %% [markdown]
# ## A miniature results folder (smoke mode only)
# The README's main job writes `data/runs/tiny/` (dataset, evaluations, WOLF-VLA's run).
# In smoke mode the notebook makes its own small copy so that it runs on a clean
# checkout: two squat plans (under the test command, the tiny dataset its main job made),
# the expert's evaluation, the ablation study on three variants and the robustness table
# for the expert.

# %%
if SMOKE:
    from wolfvla.benchmark.policies import ExpertPolicy
    from wolfvla.benchmark.protocol import evaluate, get_benchmark
    from wolfvla.generate import generate
    from wolfvla.studies.ablations import run_ablations
    from wolfvla.studies.robustness import run_robustness
    from wolfvla.task.pushes import PushConfig
    from wolfvla.task.references import DEFAULT_DIR as references  # shared with notebook 07

    layout = RunsLayout(Path(tempfile.mkdtemp()) / "tiny")
    preset = get_preset("tiny")
    cache = layout.root / "cache"
    if smoke_run() is not None:  # the test command's tiny dataset, its features already cached
        layout.root.mkdir(parents=True)
        layout.dataset.symlink_to(smoke_run() / "dataset")
        cache = smoke_run() / "cache"
    else:
        generate(replace(preset.dataset, families=("squat",), plans_per_family=2), layout.dataset, workers=2,
                 progress=False)
    protocol = get_benchmark("tiny", families=("squat",))
    evaluate(ExpertPolicy(), protocol, layout.eval("expert"), references, progress=False)
    run_ablations(layout.dataset, layout.ablations, preset.ablations, "tiny", ("full", "no_language", "paraphrase"),
                  references, cache, progress=False)
    run_robustness(("expert",), protocol, PushConfig(count=1, force_n=150.0, earliest_s=0.3),
                   layout.root / "robustness", layout, layout.dataset, references, progress=False)

# %% [markdown]
# ## The paper, regenerated
# Nothing below trains or rolls out: every table and figure comes from the files.

# %%
from wolfvla.reports.paper import regenerate

# the committed records stay as they are: their paper is written beside the data
out = project_root() / "data" / "paper" / PRESET if layout.root == RECORDS else layout.root / "paper"
report = regenerate(layout, out, PRESET)
print(len(report.written), "files written;", len(report.missing), "results missing:")
for what, command in report.missing:
    print(f"  - {what}\n      {command}")

# %% [markdown]
# ## Table III: the ablations
# Ours first (measured closed loop on unseen tasks), then the paper's published blocks.

# %%
if (out / "table3.md").exists():
    display(Markdown((out / "table3.md").read_text()))
else:
    print("no ablation results yet:", (out / "missing.md").read_text())

# %% [markdown]
# ## Every task with its interval
# Tables II and III average; these give each task's success with its 95% Wilson interval and
# the counts behind it, and the averages over the paper's four tasks and over all seven.

# %%
for name in ("table2_intervals", "table3_intervals"):
    if (out / f"{name}.md").exists():
        display(Markdown((out / f"{name}.md").read_text()))

# %% [markdown]
# ## What each variant cost
# The budget and the steps it gave, the wall-clock of the training steps and of the
# examination, from each variant's `variant.json`.

# %%
rows = []
for path in sorted(layout.ablations.glob("*/variant.json")):
    record = json.loads(path.read_text())
    training = record["training"]
    rows.append({"variant": record["variant"]["name"], "budget min": training["budget_minutes"],
                 "steps": training["steps"], "train s": training["train_steps_wall_s"],
                 "eval s": record["eval_wall_s"], "episodes": record["episodes"], "success %": record["success"]})
display(pd.DataFrame(rows))

# %% [markdown]
# ## Robustness and safety
# The same episodes without and with seeded torso pushes; and, per policy, how often a
# joint went past its position or velocity limit or asked its servo for more torque than
# the motor gives (joint-steps, and the worst ratio to the limit), with the energy spent
# per metre walked. The expert is the bar: the OC motion respects every limit.

# %%
for name in ("robustness", "safety"):
    if (out / f"{name}.md").exists():
        display(Markdown((out / f"{name}.md").read_text()))

# %% [markdown]
# ## Figures
# Success per task, and a policy's step range of motion against its OC references
# (the paper's delta-ROM, drawn).

# %%
for figure in ("success_bars.png", "rom_wolfvla.png", "loss_curves.png"):
    if (out / figure).exists():
        display(Image(filename=str(out / figure), width=520))

# %%
plt.close("all")
