"""Commands over a preset's results folder: ``run`` (the main job), ``ablate``,
``robustness`` and ``paper`` (the tables and figures regenerated from files);
``dagger`` (rounds of expert-labelled learner rollouts, retraining and validation) and
``dagger-labels`` (does the expert recover from the states a learner visited)."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from wolfvla.cli.validators import UsageError, at_least_one, parse_settings, reported_as_usage, require_out_folder
from wolfvla.config import PRESETS

RUNS_HELP = "the results root (default: data/runs of the checkout you work in; wolfvla.results_layout)"


# -- run --------------------------------------------------------------------------------------
def add_run(sub) -> None:
    run = sub.add_parser("run", help="run the main job (every pipeline stage) on a preset")
    run.add_argument("--preset", default="tiny", choices=sorted(PRESETS))
    run.add_argument("--workers", type=int, help="worker processes for the dataset (default: up to 2)")
    run.set_defaults(func=cmd_run)


def cmd_run(args) -> int:
    from wolfvla.config import get_preset
    from wolfvla.pipeline import main_job_passed, run_main_job

    report = run_main_job(get_preset(args.preset), workers=args.workers)
    print(report["dataset"].pop("statistics"), file=sys.stderr)
    print(json.dumps(report, indent=2))
    return 0 if main_job_passed(report) else 1


# -- ablate -----------------------------------------------------------------------------------
def add_ablate(sub) -> None:
    from wolfvla.studies.ablations import VARIANTS

    ablate = sub.add_parser("ablate", help="train and examine the ablation variants of WOLF-VLA (Table III)",
                            description="Each variant changes one switch, trains within the preset's wall-clock "
                                        "budget on the same dataset and is examined on the same protocol. "
                                        "Finished variants are not redone; a killed one resumes.")
    ablate.add_argument("--preset", default="tiny", choices=sorted(PRESETS))
    ablate.add_argument("--variants", nargs="+", metavar="NAME",
                        help=f"default: the preset's (tiny: the paper's five; else all: {', '.join(VARIANTS)})")
    ablate.add_argument("--dataset", metavar="DIR", help="default: the preset's main-job dataset")
    ablate.add_argument("--runs", metavar="DIR", help=RUNS_HELP)
    ablate.add_argument("--out", metavar="DIR", help="default: RUNS/PRESET/ablations")
    ablate.add_argument("--budget-minutes", type=float, help="training wall-clock per variant (default: the preset's)")
    ablate.add_argument("--steps", type=int, help="train every variant for exactly these steps (no budget)")
    ablate.add_argument("--set", nargs="*", metavar="KEY=VALUE", help="WOLF-VLA settings every variant shares, "
                                                                       "e.g. optimizer_lr=1e-3")
    ablate.add_argument("--episodes", type=int, help="rollouts per cell (default: the preset's)")
    ablate.add_argument("--families", nargs="+", metavar="FAMILY")
    ablate.add_argument("--horizons", nargs="+", choices=["S", "M", "L"])
    ablate.add_argument("--seed", type=int, default=0)
    ablate.add_argument("--workers", type=int, default=1, help="episodes run in parallel processes")
    ablate.add_argument("--references", default=None)
    ablate.add_argument("--cache", metavar="DIR", help="feature cache folder (default data/cache/vla_features)")
    ablate.set_defaults(func=cmd_ablate)


def _ablation_settings(args, ablations):
    """The preset's ablation settings with the command line's changes; ValueError naming a bad one."""
    from dataclasses import replace

    if args.budget_minutes is not None:
        if args.budget_minutes <= 0:
            raise ValueError("--budget-minutes must be positive")
        ablations = replace(ablations, budget_minutes=args.budget_minutes)
    if args.steps is not None:
        if args.steps < 1 or args.budget_minutes is not None:
            raise ValueError("--steps must be positive, and not given with --budget-minutes")
        ablations = replace(ablations, budget_minutes=None, steps=args.steps)
    if args.set:
        ablations = replace(ablations, overrides=tuple({**dict(ablations.overrides),
                                                       **parse_settings(args.set)}.items()))
    if args.episodes is not None:
        if args.episodes < 1:
            raise ValueError("--episodes must be at least 1")
        ablations = replace(ablations, episodes=args.episodes)
    if args.families:
        ablations = replace(ablations, families=tuple(args.families))
    if args.horizons:
        ablations = replace(ablations, horizons=tuple(args.horizons))
    return ablations


def cmd_ablate(args) -> int:
    from wolfvla.benchmark.protocol import get_benchmark
    from wolfvla.config import get_preset
    from wolfvla.results_layout import RunsLayout
    from wolfvla.studies.ablations import VARIANTS, check_variants, run_ablations

    preset = get_preset(args.preset)
    layout = RunsLayout.for_preset(preset.name, args.runs)
    dataset = Path(args.dataset) if args.dataset else layout.dataset
    out = Path(args.out) if args.out else layout.ablations
    with reported_as_usage():
        variants = check_variants(args.variants or preset.ablations.variants or tuple(VARIANTS))
        ablations = _ablation_settings(args, preset.ablations)
        at_least_one("--workers", args.workers)
        get_benchmark(preset.benchmark, families=ablations.families, horizons=ablations.horizons,
                      episodes=ablations.episodes)  # a bad family fails before any training
        if not (dataset / "meta" / "info.json").exists():
            raise ValueError(f"--dataset {dataset} is not a dataset (no meta/info.json); run the main job or "
                             "wolfvla generate first")
        records = run_ablations(dataset, out, ablations, preset.benchmark, variants, args.references, args.cache,
                                workers=args.workers, seed=args.seed)
    if (out / "table3.md").exists():
        print((out / "table3.md").read_text(), file=sys.stderr)
    print(json.dumps({name: {k: r[k] for k in ("success", "fell", "episodes", "wall_s")} | {
        "steps": r["training"]["steps"]} for name, r in records.items()}))
    return 0


# -- robustness -------------------------------------------------------------------------------
def add_robustness(sub) -> None:
    robust = sub.add_parser("robustness", help="each policy without and with pushes on the same episodes",
                            description="The robustness table (success without and with seeded torso pushes) "
                                        "and the safety table (limit violations, energy per metre).")
    robust.add_argument("--preset", default="tiny", choices=sorted(PRESETS))
    robust.add_argument("--policies", nargs="+", metavar="NAME[=PATH]",
                        help="default: expert clone clone_nominal_only wolfvla (the main job's); "
                             "NAME=PATH for a clone.pt or a LeRobot checkpoint elsewhere")
    robust.add_argument("--push", type=int, default=2, metavar="N", help="pushes per episode (default 2)")
    robust.add_argument("--push-force", type=float, default=60.0, metavar="NEWTON",
                        help="force of each push, held 0.09 s (default 60 N)")
    robust.add_argument("--episodes", type=int, help="rollouts per cell (default: the preset's studies' part of "
                                                     "the protocol, as wolfvla ablate)")
    robust.add_argument("--families", nargs="+", metavar="FAMILY")
    robust.add_argument("--horizons", nargs="+", choices=["S", "M", "L"])
    robust.add_argument("--dataset", metavar="DIR", help="training tasks for the unseen distance (default: the "
                                                         "preset's main-job dataset)")
    robust.add_argument("--runs", metavar="DIR", help=RUNS_HELP)
    robust.add_argument("--out", metavar="DIR", help="default: RUNS/PRESET/robustness")
    robust.add_argument("--workers", type=int, default=1)
    robust.add_argument("--references", default=None)
    robust.set_defaults(func=cmd_robustness)


def cmd_robustness(args) -> int:
    from wolfvla.benchmark.protocol import get_benchmark
    from wolfvla.config import get_preset
    from wolfvla.results_layout import RunsLayout
    from wolfvla.studies.robustness import DEFAULT_POLICIES, run_robustness, write_robustness_tables
    from wolfvla.task.pushes import PushConfig

    preset = get_preset(args.preset)
    layout = RunsLayout.for_preset(preset.name, args.runs)
    out = Path(args.out) if args.out else layout.root / "robustness"
    dataset = Path(args.dataset) if args.dataset else layout.dataset
    with reported_as_usage():
        at_least_one("--workers", args.workers)
        part = preset.ablations  # the studies' part of the protocol, unless narrowed here
        config = get_benchmark(preset.benchmark, families=tuple(args.families) if args.families else part.families,
                               horizons=tuple(args.horizons) if args.horizons else part.horizons,
                               episodes=args.episodes or part.episodes)
        push = PushConfig(count=args.push, force_n=args.push_force)
        results = run_robustness(args.policies or DEFAULT_POLICIES, config, push, out, layout,
                                 dataset=dataset if (dataset / "meta" / "info.json").exists() else None,
                                 references_dir=args.references, workers=args.workers)
    for path in write_robustness_tables(out, push):
        print(path.read_text(), file=sys.stderr)
    print(json.dumps({p: {s: r[s]["success"] for s in r} for p, r in results.items()}))
    return 0


# -- paper ------------------------------------------------------------------------------------
def add_paper(sub) -> None:
    paper = sub.add_parser("paper", help="regenerate the paper's tables and figures from results on disk",
                           description="Tables I, II, III, the dataset statistics, robustness and safety (markdown "
                                       "and LaTeX, beside the published numbers) and the figures, from RUNS/PRESET; "
                                       "nothing is trained or rolled out. Missing results are named with the "
                                       "command that makes them.")
    paper.add_argument("--preset", choices=sorted(PRESETS),
                       help="default: tiny; with --results, the preset its records were examined on")
    where = paper.add_mutually_exclusive_group()
    where.add_argument("--runs", metavar="DIR", help=RUNS_HELP)
    where.add_argument("--results", metavar="DIR",
                       help="one preset's results folder itself, in the same layout (e.g. the records committed "
                            "under benchmarks/results/small): records alone suffice")
    paper.add_argument("--out", metavar="DIR",
                       help="default: RUNS/PRESET/paper (with --results: data/paper/PRESET of the checkout, so "
                            "nothing is written into the records)")
    paper.set_defaults(func=cmd_paper)


def paper_preset(args, layout) -> str:
    """--preset, or with --results the preset the records were examined on (their
    protocol.json), which names the commands that fill the paper's gaps; tiny otherwise."""
    from wolfvla.reports.paper import records_presets

    if not (args.results and layout.root.is_dir()):
        return args.preset or "tiny"
    presets = sorted(records_presets(layout))
    if len(presets) > 1:
        raise UsageError(f"--results {layout.root} mixes evaluations of the presets {', '.join(presets)}")
    if args.preset and presets and args.preset not in presets:
        raise UsageError(f"--results {layout.root} was examined on preset {presets[0]}, not {args.preset}")
    if not (args.preset or presets):
        raise UsageError(f"--results {layout.root} holds no protocol.json that names its preset; give --preset")
    return args.preset or presets[0]


def cmd_paper(args) -> int:
    from wolfvla.reports.paper import regenerate
    from wolfvla.results_layout import RunsLayout, project_root

    layout = RunsLayout(Path(args.results)) if args.results else RunsLayout.for_preset(args.preset or "tiny", args.runs)
    preset = paper_preset(args, layout)
    if not layout.root.is_dir():
        raise UsageError(f"no results for preset {preset} under {layout.root}; run "
                         f"`wolfvla run --preset {preset}` first")
    # records (--results) are read, never written to: the paper and the commands that fill its
    # gaps go to the checkout's working folders (data/paper, data/runs/PRESET)
    default_out = project_root() / "data" / "paper" / preset if args.results else layout.root / "paper"
    out = require_out_folder(args.out if args.out else default_out)
    work = RunsLayout.for_preset(preset) if args.results else layout
    report = regenerate(layout, out, preset, work=work)
    for what, command in report.missing:
        print(f"missing: {what}\n    make it with: {command}", file=sys.stderr)
    print(json.dumps({"out": str(out), **report.to_dict()}))
    return 0 if report.written else 1


# -- dagger -----------------------------------------------------------------------------------
def add_dagger(sub) -> None:
    from wolfvla.dagger.config import BETA_MODES, LABEL_KNOTS
    from wolfvla.studies.dagger import RETRAIN

    dagger = sub.add_parser("dagger", help="DAgger rounds with the OC expert: roll out, label, retrain, validate",
                            description="The learner drives on every training plan of the dataset (the expert "
                                        "with probability --beta), the OC expert labels every visited state; "
                                        "each round writes OUT/round-<r>/{dataset,train,validation,round.json}.")
    dagger.add_argument("--policy", required=True, metavar="CKPT",
                        help="the learner: a clone.pt, or a LeRobot checkpoint (wolfvla, act, diffusion)")
    dagger.add_argument("--dataset", required=True, metavar="DIR", help="the dataset whose plans it rolls out on")
    dagger.add_argument("--out", required=True, metavar="DIR")
    dagger.add_argument("--rounds", type=int, default=1)
    dagger.add_argument("--rollouts-per-plan", type=int, default=1)
    dagger.add_argument("--beta", type=float, default=0.3, help="probability that the expert acts (default 0.3)")
    dagger.add_argument("--beta-mode", choices=BETA_MODES, default="step",
                        help="step: drawn every control step (default); episode: once per episode")
    dagger.add_argument("--beta-decay", type=float, default=1.0, help="beta's factor from round to round")
    dagger.add_argument("--retrain", choices=RETRAIN, default="scratch",
                        help="scratch (default), continue from the learner's weights, or none (data only)")
    dagger.add_argument("--preset", default="tiny", choices=sorted(PRESETS),
                        help="training steps and the validation protocol")
    dagger.add_argument("--train-steps", type=int, help="optimiser steps (default: as the learner was trained)")
    dagger.add_argument("--train-epochs", type=float,
                        help="a clone learner's retraining: passes over the aggregate (default: as it was trained)")
    dagger.add_argument("--validation-episodes", type=int, help="rollouts per validation cell (default: preset's)")
    dagger.add_argument("--validation-families", nargs="+", metavar="FAMILY")
    dagger.add_argument("--no-start-perturbation", action="store_true", help="start on the plan's first knot")
    dagger.add_argument("--noise", type=float, default=0.0, help="DART noise [rad] on executed targets (default 0)")
    dagger.add_argument("--label-knot", choices=LABEL_KNOTS, default="time",
                        help="the expert labels from the step's knot (time, default) or from the knot nearest in "
                             "phase, tracking on from there (nearest)")
    dagger.add_argument("--label-window", type=int, default=5,
                        help="with --label-knot nearest: knots the expert's clock may move per step (default 5)")
    dagger.add_argument("--label-after-end", action="store_true",
                        help="also record the steps after the plan's end (the expert holding its last knot)")
    dagger.add_argument("--time-limit-factor", type=float, default=1.0, metavar="F",
                        help="episodes last F x the plan's steps + 1 s (default 1; the exam's 1.5 gives a learner "
                             "that lags as long to arrive as the exam will)")
    dagger.add_argument("--max-phase-distance", type=float, default=0.1, metavar="M",
                        help="cut an episode at its first frame farther than M m from the plan (default 0.1; "
                             "inf keeps every frame)")
    dagger.add_argument("--seed", type=int, default=0)
    dagger.add_argument("--workers", type=int, default=1)
    dagger.add_argument("--backend", default="process", choices=["process", "ray"])
    dagger.add_argument("--address", help="Ray cluster address (with --backend ray)")
    dagger.add_argument("--references", default=None, help="cache of the validation OC references")
    dagger.add_argument("--resume", action="store_true", help="continue a killed run")
    dagger.set_defaults(func=cmd_dagger)


def _dagger_settings(args):
    """(DaggerConfig, RoundsConfig) from the command line; ValueError naming a bad value."""
    from wolfvla.dagger.config import DaggerConfig
    from wolfvla.task.start import NO_PERTURBATION, StartPerturbation
    from wolfvla.studies.dagger import RoundsConfig

    dagger = DaggerConfig(rollouts_per_plan=args.rollouts_per_plan, beta=args.beta, beta_mode=args.beta_mode,
                          target_noise=args.noise, seed=args.seed, label_knot=args.label_knot,
                          label_window=args.label_window, label_after_end=args.label_after_end,
                          time_limit_factor=args.time_limit_factor, max_phase_distance_m=args.max_phase_distance,
                          start=NO_PERTURBATION if args.no_start_perturbation else StartPerturbation())
    rounds = RoundsConfig(rounds=args.rounds, beta_decay=args.beta_decay, retrain=args.retrain, preset=args.preset,
                          train_steps=args.train_steps, train_epochs=args.train_epochs,
                          validation_episodes=args.validation_episodes,
                          validation_families=tuple(args.validation_families) if args.validation_families else None)
    if args.validation_episodes is not None and args.validation_episodes < 1:
        raise ValueError("--validation-episodes must be at least 1")
    if args.validation_families:
        from wolfvla.benchmark.protocol import get_benchmark

        get_benchmark(args.preset, families=rounds.validation_families)
    return dagger, rounds


def cmd_dagger(args) -> int:
    from wolfvla.dagger.collect import check_round
    from wolfvla.dagger.slots import DaggerJob
    from wolfvla.generate import check_backend
    from wolfvla.studies.dagger import collected, first_round, learner_kind, numbered, run_rounds

    out = require_out_folder(args.out)
    if out.exists() and any(out.iterdir()) and not args.resume:
        raise UsageError(f"--out {out} exists and is not empty; use --resume or another --out")
    at_least_one("--workers", args.workers)
    policy = Path(args.policy)
    if not policy.exists() and args.policy not in ("stand", "zero", "random"):
        raise UsageError(f"--policy {args.policy} not found (a clone.pt or a LeRobot checkpoint folder)")
    with reported_as_usage(ValueError):
        dagger, rounds = _dagger_settings(args)
        check_backend(args.backend)
        if rounds.retrain != "none":
            kind = learner_kind(args.policy)
            if kind not in ("clone", "wolfvla", "act", "diffusion"):
                raise ValueError(f"--policy {args.policy}: {kind} cannot be retrained; use --retrain none")
            if kind in ("act", "diffusion") and rounds.retrain == "continue":
                raise ValueError(f"--retrain continue: {kind} is trained by lerobot-train, which starts over")
            if rounds.train_epochs is not None and kind != "clone":
                raise ValueError(f"--train-epochs retrains a clone; {kind} trains in steps (--train-steps)")
        if not (Path(args.dataset) / "meta" / "info.json").exists():
            raise ValueError(f"--dataset {args.dataset} is not a dataset (no meta/info.json)")
        first = first_round(dagger, args.dataset)  # after the rounds the dataset already holds
        target = out / f"round-{first}" / "dataset"
        if not (out / f"round-{first}" / "round.json").exists() and not (args.resume and collected(target)):
            check_round(DaggerJob(numbered(dagger, rounds, first), args.policy, args.dataset), target, args.resume)
    records = run_rounds(args.policy, args.dataset, out, dagger, rounds, workers=args.workers, backend=args.backend,
                         address=args.address, resume=args.resume, references_dir=args.references)
    for record in records:
        validation = record["validation"] or {}
        print(f"round {record['round']}: {record['collected']['episodes']} episodes "
              f"({record['collected']['fell']} fell), validation success {validation.get('success', '-')}% "
              f"{validation.get('per_family', '')}", file=sys.stderr)
    print(json.dumps({"out": str(out), "rounds": [{k: r[k] for k in ("round", "dataset", "checkpoint", "validation")}
                                                  for r in records]}))
    return 0


# -- dagger-labels ----------------------------------------------------------------------------
def add_dagger_labels(sub) -> None:
    labels = sub.add_parser("dagger-labels", help="label quality: does the OC expert recover from the states a "
                                                  "learner visited",
                            description="Samples visited states of the dataset's dagger episodes, restores the "
                                        "simulator there and lets the expert continue alone from the time-index "
                                        "knot and from the knot nearest in phase; writes OUT/label_quality.{json,md} "
                                        "and OUT/samples.jsonl (per family: how often it recovers).")
    labels.add_argument("--dataset", required=True, metavar="DIR", help="a dataset with dagger episodes")
    labels.add_argument("--out", required=True, metavar="DIR")
    labels.add_argument("--samples-per-family", type=int, default=50, metavar="N")
    labels.add_argument("--window", type=int, default=15, metavar="W",
                        help="the nearest-phase knot is looked for within W knots of the time index (default 15)")
    labels.add_argument("--seed", type=int, default=0)
    labels.add_argument("--workers", type=int, default=1)
    labels.set_defaults(func=cmd_dagger_labels)


def cmd_dagger_labels(args) -> int:
    from tqdm import tqdm

    from wolfvla.cli.validators import require_dataset, require_writable_out
    from wolfvla.dagger.label_quality import dagger_frames, measure_label_quality
    from wolfvla.studies.label_quality import write_label_quality

    dataset = require_dataset(args.dataset)
    out = require_writable_out(args.out)
    at_least_one("--samples-per-family", args.samples_per_family)
    at_least_one("--workers", args.workers)
    if args.window < 0:
        raise UsageError("--window must be >= 0")
    with reported_as_usage(ValueError):
        dagger_frames(dataset)  # a dataset without dagger episodes fails here, before any run
    bar = tqdm(desc="label quality", unit="state", file=sys.stderr)
    result = measure_label_quality(dataset, args.samples_per_family, args.seed, args.window, args.workers,
                                   progress=bar.update)
    bar.close()
    paths = write_label_quality(out, result)
    print(paths[-1].read_text(), file=sys.stderr)
    print(json.dumps({"out": str(out), "families": result["families"]}))
    return 0


# -- dagger-coverage --------------------------------------------------------------------------
def add_dagger_coverage(sub) -> None:
    coverage = sub.add_parser("dagger-coverage", help="where a dataset's states lie against their plans, per "
                                                      "DAgger round and rollout kind (no simulation)",
                              description="For every frame: the phase distance to its plan at the frame's knot "
                                          "and to the plan's nearest knot, the joint-velocity error and the "
                                          "label's feedback; per DAgger round and rollout kind, the median and "
                                          "90th percentile. Writes OUT/coverage.{json,md}.")
    coverage.add_argument("--dataset", required=True, metavar="DIR", help="a wolfvla dataset (with or without "
                                                                         "dagger rounds)")
    coverage.add_argument("--out", required=True, metavar="DIR")
    coverage.set_defaults(func=cmd_dagger_coverage)


def cmd_dagger_coverage(args) -> int:
    from tqdm import tqdm

    from wolfvla.cli.validators import require_dataset, require_writable_out
    from wolfvla.dagger.coverage import coverage_table, dataset_coverage, summarise
    from wolfvla.dataset.writer import read_episodes_table
    from wolfvla.files import write_text_atomically

    dataset = require_dataset(args.dataset)
    out = require_writable_out(args.out)
    with reported_as_usage(ValueError, FileNotFoundError):
        bar = tqdm(total=len(read_episodes_table(dataset)), desc="coverage", unit="episode", file=sys.stderr,
                   delay=1.0)  # a dataset refused at once prints its one line only
        try:
            rows = summarise(dataset_coverage(dataset, progress=bar.update))
        finally:
            bar.close()
    write_text_atomically(out / "coverage.json", json.dumps({"dataset": str(dataset), "groups": rows}, indent=1))
    table = write_text_atomically(out / "coverage.md", coverage_table(rows, str(dataset)))
    print(table.read_text(), file=sys.stderr)
    print(json.dumps({"out": str(out), "groups": rows}))
    return 0
