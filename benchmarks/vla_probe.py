"""The walk-forward probe ladder: which inputs let WOLF-VLA's head learn to walk.

    .venv/bin/python benchmarks/vla_probe.py --out data/probe [--rungs wolfvla ...] [--seeds 0 1] \\
        [--states full proprio] [--jobs 2] [--steps 25000] [--records benchmarks/results]
    .venv/bin/python benchmarks/vla_probe.py --from-records benchmarks/results

1. generates the probe dataset into ``OUT/dataset`` (20 walk-forward plans of the training
   split, a nominal and 2 DART rollouts each: ``wolfvla generate --preset tiny --families
   walk_forward --episodes 60``) and builds its feature cache in ``OUT/cache``;
2. runs the OC expert on the exam (the ``small`` protocol's 20 walk-forward S episodes: 10
   unseen motions x with and without distractors), which also solves every reference;
3. trains each rung x state x seed at equal samples (``--steps`` x 256) into
   ``OUT/<rung>[-proprio]/seed<S>/train`` and evaluates it closed loop in MuJoCo into
   ``OUT/<rung>[-proprio]/seed<S>/`` (the protocol's ``episodes.jsonl``, ``aggregate.csv``);
4. writes ``OUT/vla_probe.md``: success with its 95% Wilson interval, falls, training
   wall-clock and samples/s per rung, beside the expert. ``--records`` copies it and the
   runs' small records to ``DIR/vla_probe.md`` and ``DIR/vla_probe/``; ``--from-records DIR``
   rewrites that table from every run published there.

Every piece resumes: a finished dataset, cache, training or evaluation is not redone, a
killed one continues (training from its last checkpoint, evaluation from its records).
Each rung differs from its parent only in the settings it names (``RUNGS``).
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

EXAM = ["--preset", "small", "--families", "walk_forward", "--horizons", "S", "--episodes", "10"]
DATASET = ["--preset", "tiny", "--families", "walk_forward", "--episodes", "60"]


@dataclass(frozen=True)
class Rung:
    """One step of the ladder: ``parent``'s settings with ``config`` (WolfVLAConfig fields)
    and ``image`` changed. The root names every setting the ladder varies."""

    name: str
    parent: str | None
    config: dict = field(default_factory=dict)
    image: bool | None = None
    why: str = ""


# the defaults until 2026-12-24 (flowing one action per query with the variational VL summary),
# on which the rungs rooted at ``wolfvla_flow`` and ``state_numbers`` were measured; the head
# read the raw state and the DIST numbers, and trained on cross-fitted task estimates, until
# 2026-12-25 (``regression_task_polar_narrow`` is those defaults)
FLOWING_DEFAULTS = {"head": "flow", "vl_path": "variational", "task_frame": "base", "task_vision_width": 32,
                    "task_vision_dropout": 0.0, "state_encoding": "raw", "head_dist_numbers": True,
                    "task_training_estimate": "cross_fitted"}
# the defaults of 2026-12-24 and 25, on which the rungs rooted here were measured on `small`
CROSS_FITTED_DEFAULTS = "regression_task_polar_narrow"

RUNGS = {r.name: r for r in [
    # every rung below flows a chunk of 16 (the defaults until 2026-12-22, when they were measured)
    # unless it names another
    Rung("state_numbers", None, {**FLOWING_DEFAULTS, "state_encoding": "raw", "numeric_tags": True,
                                 "numeric_tag_frequencies": 8, "vl_path": "none", "instruction_resampling": False,
                                 "film": "none", "chunk_size": 16}, image=False,
         why="raw state + the tags' numbers as plain values and 8 Fourier frequencies; no VL; a chunk of 16"),
    Rung("state_numbers_plain", "state_numbers", {"numeric_tag_frequencies": 0},
         why="the tags' numbers as plain values only (the defaults' numbers); no VL: the default's twin without VL"),
    Rung("state_numbers_film", "state_numbers", {"film": "time+condition"},
         why="+ FiLM of every layer by [time, conditioning] (one shared modulation)"),
    Rung("clone_features", "state_numbers", {"state_encoding": "clone", "numeric_tags": False},
         why="the control: the clone's base-frame features and parsed goal"),
    # the control rung's gap to the clone on small, taken apart one switch at a time: the clone
    # regresses one action, the head flows a chunk of 16
    Rung("clone_features_regression", "clone_features", {"head": "regression"},
         why="the control with one deterministic pass instead of flow matching (still a chunk of 16)"),
    Rung("clone_features_chunk1", "clone_features", {"chunk_size": 1},
         why="the control flowing one action per query instead of a chunk of 16"),
    Rung("clone_features_chunk4", "clone_features", {"chunk_size": 4},
         why="the control flowing a chunk of 4 actions per query"),
    Rung("clone_features_regression_chunk1", "clone_features_regression", {"chunk_size": 1},
         why="the control regressing one action: the clone's learner through WOLF-VLA's machinery"),
    Rung("clone_features_chunk1_clock", "clone_features_chunk1", {"clock": True},
         why="the one-action control with the clone's clock: the clock clone's inputs through the flow head"),
    Rung("state_numbers_plain_chunk1", "state_numbers_plain", {"chunk_size": 1},
         why="raw state and the tags' plain numbers, no VL, flowing one action per query"),
    Rung("vl_wide", "state_numbers", {"vl_path": "wide"}, image=True,
         why="+ masked-mean MiniLM (384) and pooled EfficientNet (1280 -> 128), concatenated"),
    Rung("vl_narrow", "vl_wide", {"vl_path": "narrow"},
         why="the VL summary attention-pooled to 8 + 8 x frames values with dropout 0.3"),
    Rung("vl_gated", "vl_narrow", {"vl_path": "gated"},
         why="the narrow summary through a zero-start tanh gate, shut for the first half"),
    Rung("vl_resampled", "vl_narrow", {"instruction_resampling": True},
         why="the narrow summary, each sample reading a random phrasing of its plan"),
    Rung("vl_augmented", "vl_narrow", {"vision_augmentation": 3},
         why="the narrow summary, each sample reading its frame or one of 3 cropped, jittered views"),
    Rung("vl_variational", "vl_narrow", {"vl_path": "variational"},
         why="the narrow summary as a Gaussian sample, each nat priced in the loss (an information bottleneck)"),
    Rung("vl_task", "state_numbers", {"vl_path": "task"}, image=True,
         why="+ vision, language and numbers only as a cross-fitted estimate of the goal's offset (4 values)"),
    Rung("vl_gated_resampled", "vl_gated", {"instruction_resampling": True},
         why="the gated summary with resampled instructions (the defaults until 2026-12-19)"),
    Rung("vl_gated_resampled_film", "vl_gated_resampled", {"film": "time+condition"},
         why="the same + FiLM of every layer by [time, conditioning]"),
    Rung("vl_variational_resampled", "vl_variational", {"instruction_resampling": True},
         why="the variational summary with resampled instructions"),
    Rung("wolfvla", None, {}, image=True, why="the package's default settings (since 2026-12-25 wolfvla_clone_labels'; "
                                              "its runs on small are published as the default's, eval/wolfvla)"),
    # the rungs below to wolfvla_body were measured on the defaults of 2026-12-24 and 25
    # (CROSS_FITTED_DEFAULTS: the raw state, the DIST numbers, cross-fitted estimates)
    Rung("wolfvla_no_vl", CROSS_FITTED_DEFAULTS, {"vl_path": "none"}, image=False,
         why="the defaults without their vision-language path: the state and the tags' plain numbers alone (the "
             "twin that says what the task estimate adds, with the world pose and without it)"),
    Rung("wolfvla_clock_default", CROSS_FITTED_DEFAULTS, {"clock": True},
         why="the defaults with the seconds since reset in the conditioning: a squat's start and end look alike to "
             "a memoryless policy (on small the default's squat is 20/60, standing; the DAgger clones' squat rose "
             "from 42% to 93% with the clock)"),
    Rung("wolfvla_words4", CROSS_FITTED_DEFAULTS, {"task_words_width": 4},
         why="the defaults with the instruction's words reaching the task estimator as 4 values, not 32: at 32 the "
             "fit learns each training plan's goal from its sentence (walk-around's goal missed by 0.12-0.14 m "
             "cross-fitted, benchmarks/results/task_fit_words.md)"),
    Rung("wolfvla_words2", CROSS_FITTED_DEFAULTS, {"task_words_width": 2},
         why="the defaults with the words reaching the task estimator as 2 values (walk-around's goal missed by "
             "0.05 / 0.03 m cross-fitted, squat's by 0.14 m in x, benchmarks/results/task_fit_words.md)"),
    Rung("wolfvla_labels", CROSS_FITTED_DEFAULTS, {"task_training_estimate": "labels"},
         why="the defaults with the head trained on the task estimate's targets (what the full state says) instead "
             "of cross-fitted estimates 0.05-0.14 m off per plan: closed loop the default's walk-around estimate "
             "stays 0.02-0.09 m from the goal while the robot stops 0.19-0.28 m short, and the same head with the "
             "clone's exact goal succeeds 28/30 (benchmarks/results/task_estimate_walk_around.md)"),
    Rung("wolfvla_no_dist", CROSS_FITTED_DEFAULTS, {"head_dist_numbers": False},
         why="the defaults with the head not reading the DIST tag's numbers (how far the walk was at the start; "
             "the estimator still reads them, the head keeps their presence flags and the HEIGHT value): how far "
             "the task is reaches it only as the estimate, as the clone reads only its goal's offset (walk-around's "
             "L distances, 3.23-3.70 m, lie past every training one; there the default stops 0.15-0.30 m off "
             "and the clone succeeds 10/10)"),
    Rung("wolfvla_clone_inputs", CROSS_FITTED_DEFAULTS, {"state_encoding": "body", "head_dist_numbers": False},
         why="the defaults with the head reading what the clone reads in place of the goal: the body's state "
             "(no world x, y, yaw) and of the tags only their presence flags and the HEIGHT value, the goal "
             "reaching it only as the task estimate; state_encoding=body and head_dist_numbers=False each alone "
             "left walk-around where it was (10/30, 12/27), each leaving the other's way to tell the plans apart"),
    Rung("wolfvla_clone_family", "wolfvla_clone_inputs", {"state_encoding": "body_family"},
         why="wolfvla_clone_inputs with the goal height and the family one-hot that the clone's parser reads from "
             "the words (the clone's features without the goal's offset, which reaches the head only as the task "
             "estimate): is what keeps walk-around short (12/30, the clone's features through the same head "
             "28/30) the estimate in place of the parsed goal, or the family the head cannot tell?"),
    Rung("wolfvla_clone_labels", "wolfvla_clone_inputs", {"task_training_estimate": "labels"},
         why="wolfvla_clone_inputs with the head trained on the estimate's targets (the exact offset) instead of "
             "cross-fitted estimates: the clone's features but for the family one-hot and closed loop the estimate "
             "in place of the parsed goal. wolfvla_labels alone (13/30) kept the world pose and the DIST numbers, "
             "which name the training plan; with both gone the head has only the offset to stop by, and "
             "walk-around's presence flags (distance and angle, no other family's) already tell its family; the "
             "package's defaults since 2026-12-25, its runs published as the default's (eval/wolfvla)"),
    Rung("wolfvla_task_family_labels", "wolfvla", {"task_family": True},
         why="the defaults (wolfvla_clone_labels: WA 25/30, but 29 of its 30 stairs-up episodes fell on top "
             "after the third step) with the family read from the words by the estimator: stairs up and up-and-down carry the "
             "same tags, so the head cannot tell stopping on top from walking down, and the parsed one-hot "
             "(wolfvla_clone_family) cut stairs-up's falls from 20 to 3"),
    Rung("wolfvla_clone_family_labels", "wolfvla", {"state_encoding": "body_family"},
         why="the defaults (wolfvla_clone_labels) with the family one-hot and goal height parsed as the clone "
             "parses them: wolfvla_task_family_labels' upper bound"),
    Rung("wolfvla_task_family", CROSS_FITTED_DEFAULTS, {"task_family": True},
         why="the 12-24 defaults with the task estimator also classifying the family from the words, its seven "
             "probabilities reaching the head beside the goal: the learnt counterpart of wolfvla_clone_family's "
             "parsed one-hot, so that the head can tell a walk-around from a walk forward without the parser"),
    Rung("wolfvla_lowest_height", CROSS_FITTED_DEFAULTS, {"lowest_height": True},
         why="the defaults with a memory of the base's deepest drop since the episode's start beside the state: a "
             "memoryless head sees the same standing robot before and after a squat, and the default's failed "
             "squats mostly never went down (benchmarks/results/small/ladder/wolfvla_body)"),
    Rung("wolfvla_body", CROSS_FITTED_DEFAULTS, {"state_encoding": "body"},
         why="the defaults with the head reading the state without the world x, y and yaw (the estimator still "
             "moves its goal by them): where the goal is reaches the head only as the estimate and the tags' "
             "numbers, as the parsed goal reaches the clone (on small the default's walk-around walks 1.55x the "
             "reference's steps and stops 0.19 m off with its estimate 0.08 m off, the clone's 1.06x and 0.05 m)"),
    Rung("wolfvla_flow", None, FLOWING_DEFAULTS, image=True,
         why="the defaults until 2026-12-24: flowing one action, the variational VL summary"),
    Rung("default_clock", "wolfvla_flow", {"clock": True},
         why="the defaults with the seconds since reset in the conditioning (the clone's clock: a squat's start "
             "and end look alike to a memoryless policy)"),
    Rung("default_regression", "wolfvla_flow", {"head": "regression"},
         why="the defaults regressing their one action instead of flowing it (with the clone's inputs regression "
             "got 86.5% against flow's 78.0%)"),
    Rung("default_task_state", "default_task", {"task_state": True},
         why="the task path's estimator reads the state too (the goal's offset is where the robot stands against "
             "where the tags send it), evaluated every step"),
    Rung("default_origin_shift", "wolfvla_flow", {"origin_shift_m": 1.0},
         why="the defaults trained on samples whose start seems up to 1 m further back along the task's axis, "
             "their world position and tag number grown alike: only the goal's remaining distance predicts"),
    Rung("default_task", "wolfvla_flow", {"vl_path": "task"},
         why="the defaults with vision, language and numbers reaching the head only as a cross-fitted estimate of "
             "the goal's base-frame offset (4 values): on small the default stops short of the goal"),
    Rung("default_free_nats", "wolfvla_flow", {"vl_free_nats": 2.0},
         why="the defaults with the summary's first 2 nats free (the family is ln 7 = 1.95; a plan of small ln 140 = "
             "4.9): on small the priced summary collapses to 0 nats"),
    Rung("regression_task_state", "default_regression", {"vl_path": "task", "task_state": True},
         why="the regressing defaults with vision, language and numbers reaching the head as the task estimator's "
             "goal offset, the estimator reading the state too"),
    Rung("regression_task_long", "regression_task_state", {"task_steps": 12000},
         why="the same with the estimator fitted 12,000 steps instead of 1500 (the goal's offset to a few cm, the "
             "heading error to a few degrees: walk-around ends within 15 degrees)"),
    Rung("regression_task_state_blind", "regression_task_state", {}, image=False,
         why="the same with the camera off: the estimator reads words, numbers and the state only (does vision "
             "keep it from carrying to unseen plans?)"),
    Rung("regression_task_polar", "regression_task_state", {"task_frame": "polar", "task_state": False},
         why="the same with the estimator saying where the goal is in the world frame the episode starts in, as "
             "range, bearing and heading (from words, numbers and image, no state), and the state's pose moving it "
             "into the base frame (geometry, not learnt): walk-around ended 0.29 m from its goal, the estimate "
             "carrying badly to unseen plans"),
    Rung("regression_task_polar_blind", "regression_task_polar", {}, image=False,
         why="the same with the camera off: the polar estimator fitted with the image misses by 0.26 m (x), "
             "without it by 0.08 m (cross-fitted; the scene names the plan, the words and numbers carry the goal)"),
    Rung("regression_task_polar_narrow", "regression_task_polar", {"task_vision_width": 4, "task_vision_dropout": 0.5},
         why="the polar estimator with the camera, each frame's view projected to 4 values behind a dropout of 0.5 "
             "(cross-fitted 0.09 m, where 32 values without dropout missed by 0.26 m and no camera by 0.08 m): the "
             "defaults of 2026-12-24 and 25, its runs published as the default's (eval/wolfvla) until 2026-12-25"),
    Rung("regression_origin_shift", "default_regression", {"origin_shift_m": 1.0},
         why="the regressing defaults trained on samples whose start seems up to 1 m further back along the task's "
             "axis"),
    # the defaults until 2026-12-22 flowed a chunk of 16; the rungs measured on them keep their names
    Rung("wolfvla_chunk16", "wolfvla_flow", {"chunk_size": 16},
         why="the defaults with a chunk of 16 per query (GR00T's H; the defaults until 2026-12-22)"),
    Rung("wolfvla_free_nats", "wolfvla_chunk16", {"vl_free_nats": 2.0},
         why="the chunk-16 defaults with the summary's first 2 nats free (the family is ln 7 = 1.95; a plan of "
             "small ln 140 = 4.9): on small the priced summary collapsed to 0 nats"),
    Rung("wolfvla_clock", "wolfvla_chunk16", {"clock": True},
         why="the chunk-16 defaults with the seconds since reset in the conditioning"),
    Rung("wolfvla_free_nats_clock", "wolfvla_free_nats", {"clock": True},
         why="the free nats and the clock together (chunk 16)"),
    Rung("wolfvla_fourier_numbers", "wolfvla_chunk16", {"numeric_tag_frequencies": 8},
         why="the chunk-16 defaults with 8 Fourier frequencies of the tags' numbers beside them (the defaults "
             "until 2026-12-21)"),
]}


def resolved(name: str) -> tuple[dict, bool]:
    """(WolfVLAConfig overrides, image on) of a rung, its ancestors' applied first."""
    rung = RUNGS[name]
    config, image = resolved(rung.parent) if rung.parent else ({}, True)
    return {**config, **rung.config}, image if rung.image is None else rung.image


def run_logged(command: list[str], log: Path) -> None:
    """Run a wolfvla command, appending its output to ``log``; RuntimeError naming the log."""
    log.parent.mkdir(parents=True, exist_ok=True)
    with log.open("a") as stream:
        stream.write(f"$ {' '.join(command)}\n")
        stream.flush()
        done = subprocess.run(command, stdout=stream, stderr=subprocess.STDOUT)
    if done.returncode:
        raise RuntimeError(f"{' '.join(command[:4])} ... failed ({done.returncode}); see {log}")


def wolfvla(*args: str) -> list[str]:
    return [sys.executable, "-m", "wolfvla.cli", *args]


def prepare(out: Path) -> Path:
    dataset = out / "dataset"
    if not (dataset / "meta" / "info.json").exists():
        print("generating the probe dataset (about 3 min on 2 cores)", file=sys.stderr)
        run_logged(wolfvla("generate", *DATASET, "--workers", "2", "--out", str(dataset)), out / "generate.log")
    from wolfvla.policy.vla.cache import build_feature_cache

    build_feature_cache(dataset, 3, out / "cache", workers=2)  # the vision part every rung shares
    return dataset


def evaluate_expert(out: Path) -> None:
    target = out / "expert"
    if not (target / "aggregate.csv").exists():
        print("the OC expert on the exam (solves every reference of the small protocol once)", file=sys.stderr)
        run_logged(wolfvla("evaluate", "--policy", "expert", *EXAM, "--workers", "2", "--out", str(target)),
                   out / "expert.log")


def trained(train: Path, steps: int) -> bool:
    log = train / "train_log.csv"
    if not (train / "checkpoints" / "last" / "pretrained_model" / "config.json").exists() or not log.exists():
        return False
    rows = list(csv.DictReader(log.open()))
    return bool(rows) and int(float(rows[-1]["step"])) >= steps


def job(out: Path, dataset: Path, rung: str, state: str, seed: int, steps: int) -> Path:
    """Train (or resume) and evaluate one rung x state x seed; returns its folder."""
    config, image = resolved(rung)
    folder = out / (rung if state == "full" else f"{rung}-{state}") / f"seed{seed}"
    train = folder / "train"
    settings = [f"{k}={json.dumps(v) if isinstance(v, bool) else v}" for k, v in config.items()]
    if not trained(train, steps):
        run_logged(wolfvla("train", "--policy", "wolfvla", "--preset", "small", "--dataset", str(dataset),
                           "--out", str(train), "--steps", str(steps), "--save-every", str(max(1, steps // 5)),
                           "--seed", str(seed), "--image", "on" if image else "off", "--state", state,
                           "--cache", str(out / "cache"), "--resume", *(["--set", *settings] if settings else [])),
                   folder / "log.txt")
    if not (folder / "aggregate.csv").exists():
        run_logged(wolfvla("evaluate", "--policy", str(train), *EXAM, "--dataset", str(dataset), "--state", state,
                           "--workers", "1", "--out", str(folder)), folder / "log.txt")
    return folder


def summary(folder: Path) -> dict:
    records = [json.loads(line) for line in (folder / "episodes.jsonl").read_text().splitlines() if line.strip()]
    row = {"n": len(records), "success": sum(r["success"] for r in records), "fell": sum(r["fell"] for r in records),
           "progress": float(np.median([r["steps"] / r["reference_steps"] for r in records])),
           "eval_s": sum(r["wall_s"] for r in records)}
    log = next((p for p in (folder / "train" / "train_log.csv", folder / "train_log.csv") if p.exists()), None)
    if log is not None:  # a run's own folder, or its published records (flat)
        rows = list(csv.DictReader(log.open()))
        row["train_min"] = float(rows[-1]["elapsed_s"]) / 60
        row["samples_per_s"] = float(np.median([float(r["samples_per_s"]) for r in rows[1:] or rows]))
        row["loss"] = float(rows[-1]["loss"])
    return row


def finished_runs(out: Path) -> list[tuple[str, str, list[int]]]:
    """(rung, state, seeds) of every evaluated run under ``out``, in the ladder's order: the
    table holds all of them, not only those of the command that publishes it."""
    runs = []
    for rung in RUNGS:
        for state in ("full", "proprio"):
            folder = out / (rung if state == "full" else f"{rung}-{state}")
            seeds = sorted(int(p.parent.name[4:]) for p in folder.glob("seed*/aggregate.csv"))
            if seeds:
                runs.append((rung, state, seeds))
    return runs


def commit() -> str:
    done = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                          cwd=Path(__file__).parent)
    return done.stdout.strip() or "unknown"


def write_table(out: Path, rungs: list[str], states: list[str], seeds: list[int], path: Path | None = None,
                command: str | None = None) -> Path:
    """The table of every finished run under ``out`` into ``path`` (``out/vla_probe.md``);
    ``command``: what made it (the probe's own command line by default)."""
    from wolfvla.intervals import rate_with_interval

    lines = ["# The walk-forward probe ladder", "",
             f"Exam: the `small` protocol's 20 walk-forward S episodes (unseen motions, held-out object-colour "
             f"pairs, perturbed starts), closed loop in MuJoCo. Success with its 95% Wilson interval.", "",
             "| rung | state | seed | success | fell | median steps / reference | train min | samples/s | "
             "final loss | what it changes |", "|---|---|---|---|---:|---:|---:|---:|---:|---|"]
    if (out / "expert" / "episodes.jsonl").exists():
        e = summary(out / "expert")
        lines.append(f"| OC expert | full | - | {rate_with_interval(e['success'], e['n'])} | {e['fell']} | "
                     f"{e['progress']:.2f} | | | | sees the reference (upper bound) |")
    for rung, state, found in finished_runs(out):
        pooled = [0, 0, 0]
        for seed in found:
            s = summary(out / (rung if state == "full" else f"{rung}-{state}") / f"seed{seed}")
            pooled = [pooled[0] + s["success"], pooled[1] + s["n"], pooled[2] + s["fell"]]
            lines.append(f"| {rung} | {state} | {seed} | {rate_with_interval(s['success'], s['n'])} | "
                         f"{s['fell']} | {s['progress']:.2f} | {s.get('train_min', float('nan')):.1f} | "
                         f"{s.get('samples_per_s', float('nan')):.0f} | {s.get('loss', float('nan')):.3f} | "
                         f"{RUNGS[rung].why} |")
        if len(found) > 1:
            lines.append(f"| **{rung}** | {state} | all | **{rate_with_interval(pooled[0], pooled[1])}** | "
                         f"{pooled[2]} | | | | | seeds pooled |")
    command = command or (f"benchmarks/vla_probe.py --out {out} --rungs {' '.join(rungs)} --states "
                          f"{' '.join(states)} --seeds {' '.join(map(str, seeds))}")
    lines += ["", f"Every evaluated run under `{out}`; each run's settings are in its `wolfvla_train.json`. "
                  f"Last published by `{command}` at commit {commit()} on {time.strftime('%Y-%m-%d')}."]
    path = path or out / "vla_probe.md"
    path.write_text("\n".join(lines) + "\n")
    return path


NOTES = "<!-- notes: kept when the table is published again -->"


def kept_notes(page: Path) -> str:
    """The hand-written reading after ``NOTES`` in ``page``, marker included, to append to
    the page's new table ("" when the page or its notes do not exist)."""
    notes = page.read_text().partition(NOTES)[2] if page.exists() else ""
    return f"\n{NOTES}{notes}" if notes else ""
RECORDS = ("episodes.jsonl", "protocol.json", "aggregate.csv", "summary.json", "failures.md", "baseline.json")
TRAINING_RECORDS = ("wolfvla_train.json", "train_log.csv")


def publish_records(table: Path, runs: list[Path], out: Path, records: Path, subdir: str = "") -> None:
    """Copy ``table`` to ``records/<its name>`` (keeping the hand-written notes after the
    marker) and each finished run's records (no checkpoints) to ``records/<subdir>/<run>``,
    the run's path taken relative to ``out``."""
    import shutil

    records.mkdir(parents=True, exist_ok=True)
    target = records / table.name
    target.write_text(table.read_text() + kept_notes(target))  # the reading survives
    for folder in runs:
        if not (folder / "aggregate.csv").exists():
            continue
        destination = records / subdir / folder.relative_to(out)
        destination.mkdir(parents=True, exist_ok=True)
        for name in RECORDS:
            if (folder / name).exists():
                shutil.copy(folder / name, destination / name)
        for name in TRAINING_RECORDS:
            if (folder / "train" / name).exists():
                shutil.copy(folder / "train" / name, destination / name)


def publish(out: Path, records: Path) -> None:
    """``vla_probe.md`` and every evaluated run to ``records/vla_probe.md`` and
    ``records/vla_probe/<run>/seed<S>/``."""
    runs = sorted(p.parent for p in out.glob("*/*/aggregate.csv")) + [out / "expert"]
    publish_records(out / "vla_probe.md", runs, out, records, "vla_probe")


def rewrite_from_records(records: Path) -> Path:
    """``records/vla_probe.md`` written again from the published runs in ``records/vla_probe``
    (their notes kept), with no ``data/``: a probe run that lost its ``data/probe`` publishes
    its own runs beside the committed ones, then the table is made from all of them."""
    target = records / "vla_probe.md"
    notes = kept_notes(target)
    write_table(records / "vla_probe", [], [], [], path=target,
                command=f"benchmarks/vla_probe.py --from-records {records}")
    target.write_text(target.read_text() + notes)
    return target


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path)
    parser.add_argument("--from-records", type=Path, metavar="DIR",
                        help="only rewrite DIR/vla_probe.md from the runs published in DIR/vla_probe (no data/)")
    parser.add_argument("--rungs", nargs="+", default=list(RUNGS), choices=list(RUNGS), metavar="NAME")
    parser.add_argument("--seeds", nargs="+", type=int, default=[0])
    parser.add_argument("--states", nargs="+", default=["full"], choices=["full", "proprio"])
    parser.add_argument("--steps", type=int, default=25_000, help="optimiser steps of every rung (batch 256)")
    parser.add_argument("--jobs", type=int, default=2, help="rungs trained and evaluated at once (1 core each)")
    parser.add_argument("--records", type=Path, metavar="DIR",
                        help="also copy the table and every run's small records here (e.g. benchmarks/results)")
    args = parser.parse_args()
    if args.from_records is not None:
        if not (args.from_records / "vla_probe").is_dir():
            parser.error(f"--from-records {args.from_records}: no vla_probe/ folder of published runs")
        print(rewrite_from_records(args.from_records).read_text())
        return
    if args.out is None:
        parser.error("--out is required (or --from-records DIR)")
    if args.jobs < 1 or args.steps < 1:
        parser.error("--jobs and --steps must be at least 1")
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    started = time.time()
    dataset = prepare(args.out)
    evaluate_expert(args.out)
    from wolfvla.policy.vla.configuration_wolfvla import ENCODED_STATES  # the clone's features need the full state

    todo = [(rung, state, seed) for rung in args.rungs for state in args.states for seed in args.seeds
            if not (state == "proprio" and resolved(rung)[0].get("state_encoding") in ENCODED_STATES)]
    with ThreadPoolExecutor(args.jobs) as pool:
        futures = {pool.submit(job, args.out, dataset, *spec, args.steps): spec for spec in todo}
        for future, spec in futures.items():
            folder = future.result()
            s = summary(folder)
            print(f"{'/'.join(map(str, spec))}: {s['success']}/{s['n']} succeeded, {s['fell']} fell", file=sys.stderr)
    report(write_table(args.out, args.rungs, args.states, args.seeds),
           lambda: publish(args.out, args.records) if args.records else None, started)


def report(table: Path, publish_it, started: float) -> None:
    """Print the table, publish it (and the records) where asked, and say the wall-clock."""
    print(table.read_text())
    publish_it()
    print(f"wall-clock: {(time.time() - started) / 60:.1f} min", file=sys.stderr)


if __name__ == "__main__":
    main()
