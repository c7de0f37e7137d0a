"""Commands over a preset's results folder: ``run`` (the main job), ``ablate``,
``robustness`` and ``paper`` (the tables and figures regenerated from files)."""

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
    paper.add_argument("--preset", default="tiny", choices=sorted(PRESETS))
    paper.add_argument("--runs", metavar="DIR", help=RUNS_HELP)
    paper.add_argument("--out", metavar="DIR", help="default: RUNS/PRESET/paper")
    paper.set_defaults(func=cmd_paper)


def cmd_paper(args) -> int:
    from wolfvla.reports.paper import regenerate
    from wolfvla.results_layout import RunsLayout

    layout = RunsLayout.for_preset(args.preset, args.runs)
    if not layout.root.is_dir():
        raise UsageError(f"no results for preset {args.preset} under {layout.root}; run "
                         f"`wolfvla run --preset {args.preset}` first")
    out = require_out_folder(args.out if args.out else layout.root / "paper")
    report = regenerate(layout, out, args.preset)
    for what, command in report.missing:
        print(f"missing: {what}\n    make it with: {command}", file=sys.stderr)
    print(json.dumps({"out": str(out), **report.to_dict()}))
    return 0 if report.written else 1
