"""The ablation study (the paper's Table III and ours beyond it): each variant of WOLF-VLA
changes one switch, is trained within the same wall-clock budget on the same dataset, and
is examined on the same part of the protocol.

    wolfvla ablate --preset small --dataset data/small/dataset [--variants full no_vision ...]

A variant either trains (its own switch in the training settings or the model config)
or reuses another variant's run and changes only how it is examined (its instruction
mode) or run (its inference settings: K, executed chunk). Results go to
``<runs>/ablations/<variant>/``: ``train/`` (the LeRobot run), ``eval/`` (the protocol's
files) and ``variant.json`` (switch, budget, steps, wall-clock, success); a variant whose
``variant.json`` says finished is never redone, and a killed one resumes its training
and its episodes.
"""

from __future__ import annotations

import json
import shutil
import time
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

from tqdm import tqdm

from wolfvla.config import AblationPreset
from wolfvla.files import write_text_atomically

RECORD, PLAN, STUDY = "variant.json", "plan.json", "study.json"
CALIBRATION_STEPS, CALIBRATION_SKIP = 25, 5  # timed steps (after the first, which builds lazily)


@dataclass(frozen=True)
class Variant:
    """One switch. train: TrainSettings fields; config: WolfVLAConfig fields at training;
    inference: settings of the loaded checkpoint at evaluation; protocol: BenchmarkConfig
    fields (instruction, image, state); reuses: the variant whose run it examines instead
    of training; paper: the row title of the paper's Table III it reproduces (None: ours)."""

    name: str
    label: str
    train: dict = field(default_factory=dict)
    config: dict = field(default_factory=dict)
    inference: dict = field(default_factory=dict)
    protocol: dict = field(default_factory=dict)
    reuses: str | None = None
    paper: str | None = None

    @property
    def trained_by(self) -> str:
        return self.reuses or self.name


VARIANTS: dict[str, Variant] = {v.name: v for v in (
    Variant("full", "WOLF-VLA", paper="Groot-N1"),
    Variant("no_spatial", "w/o spatial info", train={"instruction": "stripped"},
            protocol={"instruction": "stripped"}, paper="Groot-N1 w.o spatial info"),
    Variant("no_language", "w/o language", train={"instruction": "empty"}, protocol={"instruction": "empty"},
            paper="Groot-N1 w.o language"),
    # the dataset's instructions already hold the training paraphrases: the full run, examined
    # on the held-out ones
    Variant("paraphrase", "+ instruction paraphrasing", reuses="full", protocol={"instruction": "paraphrased"},
            paper="Groot-N1 + Instruction paraphrasing"),
    Variant("no_vision", "w/o vision", train={"image": False}, protocol={"image": "off"},
            paper="Groot-N1 w.o vision"),
    Variant("proprio", "proprio state (no world pose, read as observed; the task estimated in the base frame)",
            train={"state": "proprio"}, protocol={"state": "proprio"}, config={"task_frame": "base"}),
    Variant("no_numeric_tags", "w/o the tags' numbers as values", config={"numeric_tags": False}),
    Variant("fourier_numbers", "+ 8 Fourier frequencies of the tags' numbers (plain values only by default)",
            config={"numeric_tag_frequencies": 8}),
    # how vision and language reach the head (the task estimate by default: vl_path="task")
    Variant("vl_variational", "VL summary priced per nat (variational; the task estimate by default)",
            config={"vl_path": "variational"}),
    Variant("vl_narrow", "VL summary concatenated, no bottleneck (the task estimate by default)",
            config={"vl_path": "narrow"}),
    Variant("vl_gated", "VL summary through a tanh gate (the task estimate by default)", config={"vl_path": "gated"}),
    Variant("task_base", "the task estimated in the base frame (range, bearing, heading by default)",
            config={"task_frame": "base"}),
    Variant("task_vision_wide", "the task estimator's view of the image 32 wide, no dropout (4, 0.5 by default)",
            config={"task_vision_width": 32, "task_vision_dropout": 0.0}),
    # what the head reads beside the estimate (the clone's inputs by default)
    Variant("raw_state", "the head reads the raw state, world pose included (the body's by default)",
            config={"state_encoding": "raw"}),
    Variant("dist_numbers", "the head reads the DIST tag's numbers too (their presence flags by default)",
            config={"head_dist_numbers": True}),
    Variant("cross_fitted", "the head trained on cross-fitted estimates (the exact goal by default)",
            config={"task_training_estimate": "cross_fitted"}),
    Variant("resampling", "+ instruction resampling (off by default)", config={"instruction_resampling": True}),
    Variant("dit", "DiT action expert, flow matching (GR00T's layout)", config={"expert": "dit", "head": "flow"}),
    Variant("nominal_only", "nominal rollouts only (no DART)", train={"nominal_only": True}),
    # the flow head (regression by default) and its settings, each from the flow variant
    Variant("flow", "flow-matching head, K = 4 (regression by default)", config={"head": "flow"}),
    Variant("k1", "flow head, K = 1 Euler step", reuses="flow", inference={"num_inference_steps": 1}),
    Variant("k10", "flow head, K = 10 Euler steps", reuses="flow", inference={"num_inference_steps": 10}),
    Variant("time_uniform", "flow head, flow time U(0, 1) (the paper's)",
            config={"head": "flow", "time_schedule": "uniform"}),
    Variant("chunk16", "a chunk of 16 per query, the first executed (GR00T's H; 1 by default)",
            config={"chunk_size": 16}),
    Variant("chunk8", "a chunk of 8 per query, all 8 executed", config={"chunk_size": 8},
            inference={"n_action_steps": 8}),
    Variant("m1", "VL refresh every step (m = 1)", config={"vl_refresh_every": 1}),
    Variant("m10", "VL refresh every 10 steps", config={"vl_refresh_every": 10}),
)}


def check_variants(names) -> tuple[str, ...]:
    unknown = [n for n in names if n not in VARIANTS]
    if unknown or not names:
        raise ValueError(f"unknown variant(s) {unknown}; variants are {', '.join(VARIANTS)}")
    return tuple(dict.fromkeys(names))


def read_record(folder: Path | str) -> dict | None:
    path = Path(folder) / RECORD
    return json.loads(path.read_text()) if path.exists() else None


# -- training within a budget ---------------------------------------------------------------
def _training(variant: Variant, preset: AblationPreset, steps: int, seed: int):
    """The variant's TrainSettings and WolfVLAConfig overrides for a run of ``steps``."""
    return preset.vla(steps).training(overrides=variant.config, batch_size=preset.batch_size, seed=seed,
                                      **variant.train)


def seconds_per_step(dataset: Path, variant: Variant, preset: AblationPreset, folder: Path, cache_dir,
                     seed: int) -> float:
    """Times ``CALIBRATION_STEPS`` steps of the variant's own training (its model, its
    batch), past the first few, in a throwaway run."""
    from wolfvla.policy.vla.train import read_log, train_vla

    shutil.rmtree(folder, ignore_errors=True)
    settings, overrides = _training(variant, preset, CALIBRATION_STEPS, seed)
    settings = replace(settings, save_every=CALIBRATION_STEPS, log_every=CALIBRATION_SKIP)
    train_vla(dataset, folder, settings, overrides, progress=False, cache_dir=cache_dir)
    rows = read_log(folder)
    shutil.rmtree(folder, ignore_errors=True)
    first, last = rows[0], rows[-1]
    return (last["elapsed_s"] - first["elapsed_s"]) / (last["step"] - first["step"])


def plan_training(dataset: Path, variant: Variant, preset: AblationPreset, folder: Path, cache_dir,
                  seed: int) -> dict:
    """The steps a variant trains for (calibrated to the budget, or the preset's), kept in
    ``plan.json`` so that a resumed run keeps them."""
    path = folder / PLAN
    if path.exists():
        return json.loads(path.read_text())
    if preset.budget_minutes is None:
        plan = {"steps": preset.steps, "budget_minutes": None, "seconds_per_step": None}
    else:
        per_step = seconds_per_step(dataset, variant, preset, folder / "calibration", cache_dir, seed)
        steps = int(60 * preset.budget_minutes / per_step)
        plan = {"steps": max(CALIBRATION_STEPS, min(preset.max_steps, steps - steps % 10)),
                "budget_minutes": preset.budget_minutes, "seconds_per_step": round(per_step, 4)}
    folder.mkdir(parents=True, exist_ok=True)
    write_text_atomically(path, json.dumps(plan, indent=1))
    return plan


def train_variant(dataset: Path, variant: Variant, preset: AblationPreset, folder: Path, cache_dir,
                  seed: int, progress: bool) -> dict:
    """Train (or finish training) one variant's run in ``folder/train``; its plan and the
    wall-clock of the training steps."""
    from wolfvla.policy.vla.train import read_log, train_vla

    plan = plan_training(dataset, variant, preset, folder, cache_dir, seed)
    run = folder / "train"
    last = run / "checkpoints" / "last"
    if not (last.exists() and int(last.resolve().name) >= plan["steps"]):  # else trained already (reused)
        started = time.perf_counter()
        train_vla(dataset, run, *_training(variant, preset, plan["steps"], seed), resume=last.exists(),
                  progress=progress, cache_dir=cache_dir)
        plan = {**plan, "train_call_wall_s": round(time.perf_counter() - started, 1)}
        write_text_atomically(folder / PLAN, json.dumps(plan, indent=1))
    return {**plan, "train_steps_wall_s": round(read_log(run)[-1]["elapsed_s"], 1)}


# -- the study ---------------------------------------------------------------------------------
def run_ablations(dataset: Path | str, out: Path | str, preset: AblationPreset, benchmark: str,
                  variants=tuple(VARIANTS), references_dir=None, cache_dir=None, workers: int = 1,
                  seed: int = 0, progress: bool = True) -> dict[str, dict]:
    """Train and examine every variant in the order given (an examiner first trains the
    run it reuses when that run is not trained yet); returns name -> its record."""
    from wolfvla.benchmark.lerobot_policy import LeRobotCheckpointPolicy
    from wolfvla.benchmark.protocol import evaluate, get_benchmark
    from wolfvla.benchmark.unseen import dataset_parameters
    from wolfvla.reports.evaluation_tables import write_evaluation_tables
    from wolfvla.task.references import DEFAULT_DIR

    dataset, out = Path(dataset), Path(out)
    chosen = check_variants(variants)
    if not (dataset / "meta" / "info.json").exists():
        raise ValueError(f"{dataset} is not a dataset (no meta/info.json)")
    settings = {k: v for k, v in asdict(preset).items() if k != "variants"}  # which ones run is not a setting
    identity = json.loads(json.dumps({"dataset": str(dataset.resolve()), "ablations": settings,
                                      "benchmark": benchmark, "seed": seed}, default=str))
    if (out / STUDY).exists() and json.loads((out / STUDY).read_text()) != identity:
        raise ValueError(f"{out} holds a study with other settings ({out / STUDY}); use another --out")
    out.mkdir(parents=True, exist_ok=True)
    write_text_atomically(out / STUDY, json.dumps(identity, indent=1))
    references = references_dir or DEFAULT_DIR
    training = dataset_parameters(dataset)
    records: dict[str, dict] = {}
    bar = tqdm(chosen, desc="ablations", unit="variant", disable=not progress)
    for name in bar:
        bar.set_postfix(variant=name)
        variant, folder = VARIANTS[name], out / name
        record = read_record(folder)
        if record is not None and record.get("finished"):
            records[name] = record
            continue
        trainer = out / variant.trained_by
        started = time.perf_counter()
        training_record = train_variant(dataset, VARIANTS[variant.trained_by], preset, trainer, cache_dir, seed,
                                        progress)
        protocol = get_benchmark(benchmark, families=preset.families, horizons=preset.horizons,
                                 episodes=preset.episodes, **variant.protocol)
        policy = LeRobotCheckpointPolicy(trainer / "train" / "checkpoints" / "last" / "pretrained_model",
                                         threads=1 if workers > 1 else None, overrides=variant.inference)
        policy.name = f"wolfvla:{name}"
        examined = time.perf_counter()
        summary = evaluate(policy, protocol, folder / "eval", references, progress=progress, workers=workers,
                           training=training)
        write_evaluation_tables(folder / "eval")
        record = {"variant": asdict(variant), "index": list(VARIANTS).index(name), "dataset": str(dataset),
                  "seed": seed,
                  "training": {**training_record, "run": str(trainer / "train")},
                  "protocol": {"benchmark": benchmark, "families": protocol.families, "horizons": protocol.horizons,
                               "episodes_per_cell": protocol.episodes},
                  "eval_wall_s": round(time.perf_counter() - examined, 1),
                  "wall_s": round(time.perf_counter() - started, 1),
                  "success": summary["success"], "fell": summary["fell"], "episodes": summary["episodes"],
                  "finished": True}
        record = json.loads(json.dumps(record, default=str))  # as read back from variant.json
        folder.mkdir(parents=True, exist_ok=True)
        write_text_atomically(folder / RECORD, json.dumps(record, indent=1, default=str))
        records[name] = record
    bar.close()
    write_ablation_tables(out)
    return records


def write_ablation_tables(out: Path | str) -> Path | None:
    """table3.md / table3.tex from every finished variant under ``out`` (ours), beside the
    paper's published Table III rows."""
    from wolfvla.reports.paper import ablation_results
    from wolfvla.reports.published import TABLE_III
    from wolfvla.reports.tables import ablation_table

    out = Path(out)
    measured = ablation_results(out)
    if not measured:
        return None
    markdown, latex = ablation_table(measured, TABLE_III)
    write_text_atomically(out / "table3.md", markdown + "\n")
    write_text_atomically(out / "table3.tex", latex + "\n")
    return out / "table3.md"
