"""DAgger with the OC expert on the `small` dataset, round by round, on the `small`
protocol (210 unseen episodes, closed loop in MuJoCo): does each round's learner do better
per family than the one before, and better than more DART data of the same size?

    .venv/bin/python benchmarks/dagger_small.py --policy data/small/study/eval/clone/clone.pt \\
        --dataset data/small/dataset --out data/small/dagger-clone [--rounds 3] [--beta 0.3] \\
        [--beta-decay 0.5] [--label-knot time|nearest] [--label-after-end] [--time-limit-factor F] \\
        [--train-epochs E] [--validation-episodes N] [--workers 2] [--train-seeds 1 2] [--dart DART_DATASET] \\
        [--records benchmarks/results/dagger/clone]

It runs ``wolfvla dagger`` (roll out, label, aggregate, retrain, validate) into
``OUT/rounds``, then examines the learner it started from (round 0) and every round's
checkpoint on the protocol's evaluation split into ``OUT/eval/round-<r>``. ``--dart`` names
a DART-only dataset grown to about the last round's frames (``wolfvla generate --preset
small --dart-per-plan N``: the same plans, N perturbed rollouts each); its clone, trained
as the rounds' are, is examined into ``OUT/eval/dart``. Everything resumes: the rounds as
``wolfvla dagger --resume`` does, each evaluation from its ``episodes.jsonl``.
``--train-seeds`` trains clones of other seeds on the learner's dataset and on every
round's, each examined into ``OUT/eval/round-<r>-seed<S>``, and pools them per round.
``--records`` copies ``dagger.md`` and every evaluation's records (no checkpoints, no
datasets) into the repository. Given an aggregate (a round's dataset) and a learner trained
on it, the run continues its numbering: the learner is examined as that round
(``eval/round-<r>``, its other seeds beside it) and the rounds collected are r + 1, ....
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from vla_probe import commit, publish_records, report, run_logged, wolfvla  # noqa: E402
from vla_small import FAMILIES, PROTOCOL, average, episodes, evaluated, family_rates, seeded_clone  # noqa: E402


def policy_args(checkpoint: str) -> list[str]:
    """``wolfvla evaluate``'s arguments for a clone.pt or a LeRobot checkpoint folder."""
    return ["--policy", "clone", "--checkpoint", checkpoint] if checkpoint.endswith(".pt") else ["--policy", checkpoint]


def examine(checkpoint: str, dataset: Path, folder: Path, workers: int, log: Path) -> Path:
    """``checkpoint`` on the protocol's evaluation split (the training tasks read from
    ``dataset``, for the distance to the nearest training plan)."""
    return evaluated(policy_args(checkpoint), dataset, folder, workers, log)


def fit_clone(dataset: Path, folder: Path, workers: int, log: Path) -> Path:
    """The clone trained on ``dataset`` (inside ``evaluate``, as the study's clone) and examined."""
    return evaluated(["--policy", "clone"], dataset, folder, workers, log)


def learner_settings(checkpoint: str, epochs: float | None = None) -> list[str]:
    """``wolfvla train --set`` pairs that train a clone as the learner ``checkpoint`` was
    trained (its size, length, clock), but for its seed; as the rounds retrain it (with
    ``epochs`` instead of its own when the rounds are given ``--train-epochs``)."""
    from dataclasses import asdict

    from wolfvla.policy.clone.modeling_clone import ClonePolicy

    config = asdict(ClonePolicy.load(checkpoint).config) | ({"epochs": epochs} if epochs else {})
    return [f"{key}={json.dumps(value)}" for key, value in config.items() if key not in ("seed", "nominal_only")]


def learner_seed(checkpoint: str) -> int:
    from wolfvla.policy.clone.modeling_clone import ClonePolicy

    return ClonePolicy.load(checkpoint).config.seed


def frames(dataset: Path | str) -> tuple[int, int]:
    """(episodes, frames) of a LeRobot dataset."""
    info = json.loads((Path(dataset) / "meta" / "info.json").read_text())
    return int(info["total_episodes"]), int(info["total_frames"])


def row(label: str, dataset: Path | str, records: list[dict], validation: str) -> str:
    from wolfvla.intervals import rate_with_interval
    from wolfvla.reports.tables import PAPER_FAMILIES

    n_episodes, n_frames = frames(dataset)
    rates = family_rates(records)
    cells = [rate_with_interval(k, n) if n else "-" for k, n in rates.values()]
    fell = sum(bool(r["fell"]) for r in records)
    return (f"| {label} | {n_episodes} | {n_frames} | {validation} | {len(records)} | " + " | ".join(cells) +
            f" | {average(rates, FAMILIES)} | {average(rates, PAPER_FAMILIES)} | {fell} |")


def seed_rows(out: Path, label: str, dataset: Path | str, folder: Path) -> list[str]:
    """The round's other training seeds, and all its seeds pooled."""
    seeds = sorted(p.parent for p in out.glob(f"eval/{folder.name}-seed*/aggregate.csv"))
    if not seeds:
        return []
    lines = [row(f"{label}, seed {p.name.rpartition('seed')[2]}", dataset, episodes(p), "-") for p in seeds]
    pooled = episodes(folder) + [r for p in seeds for r in episodes(p)]
    return lines + [row(f"**{label}, {len(seeds) + 1} seeds pooled**", dataset, pooled, "-")]


def failure_sections(out: Path, numbers: list[int]) -> list[str]:
    """Why each round's episodes failed (``wolfvla.reports.failures``), its seeds pooled."""
    from wolfvla.reports.failures import failure_table

    lines = []
    for number in numbers:
        folders = [f for f in (out / "eval" / f"round-{number}", *sorted(out.glob(f"eval/round-{number}-seed*")))
                   if (f / "aggregate.csv").exists()]
        pooled = [r for folder in folders for r in episodes(folder)]
        if pooled:
            lines += ["", f"Why round {number}'s episodes failed ({len(folders)} seed(s) pooled):", "",
                      failure_table(pooled, FAMILIES)]
    return lines


def write_table(out: Path, policy: str, dataset: Path, start: int, rounds: list[dict], dart: Path | None,
                command: str) -> Path:
    """The table: the learner (round ``start``: 0, or the aggregate's last round when the run
    continues one), every round after it, the DART control; why each failed."""
    lines = ["# DAgger with the OC expert on the `small` protocol", "",
             "Each round: the learner drives on every training plan (the expert acts instead with probability "
             "beta at each 30 ms step), the OC expert labels every visited state up to the plan's end (and the "
             "1 s after it where `--label-after-end` says so), the episodes join the dataset "
             "and the learner is retrained on it from scratch. Every row is examined closed loop in MuJoCo on "
             "the `small` protocol's evaluation split (210 episodes: S/M/L x with and without distractors x 5 "
             "per family, unseen references, perturbed starts); success with its 95% Wilson interval (stairs: "
             "soft success), averages unweighted over the seven families and over the paper's four. "
             "'validation' is the round's own check on the validation split (unseen plans of the training "
             "region), as `wolfvla dagger` prints it.", "",
             "| learner | dataset episodes | frames | validation % | episodes | " + " | ".join(FAMILIES) +
             " | avg 7 | avg paper 4 | fell |",
             "|---|---:|---:|---:|---:|" + "---|" * len(FAMILIES) + "---:|---:|---:|"]
    base = out / "eval" / f"round-{start}"
    if (base / "aggregate.csv").exists():
        lines.append(row(f"round {start} ({Path(policy).name})", dataset, episodes(base), "-"))
        lines += seed_rows(out, f"round {start}", dataset, base)
    for record in rounds:
        folder = out / "eval" / f"round-{record['round']}"
        if (folder / "aggregate.csv").exists():
            validation = record.get("validation") or {}
            lines.append(row(f"round {record['round']} (beta {record['beta']:.2f})", record["dataset"],
                             episodes(folder), f"{validation.get('success', '-')}"))
            lines += seed_rows(out, f"round {record['round']}", record["dataset"], folder)
    if dart is not None and (out / "eval" / "dart" / "aggregate.csv").exists():
        lines.append(row("DART only, same plans (more of the same)", dart, episodes(out / "eval" / "dart"), "-"))
    lines += failure_sections(out, [start, *[r["round"] for r in rounds]])
    collected = [f"round {r['round']}: {r['collected']['episodes']} episodes, {r['collected']['fell']} fell"
                 for r in rounds]
    lines += ["", "Collected per round: " + ("; ".join(collected) if collected else "-") + ".", "",
              f"Made by `{command}` at commit {commit()} on {time.strftime('%Y-%m-%d')}."]
    path = out / "dagger.md"
    path.write_text("\n".join(lines) + "\n")
    return path


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--policy", required=True, help="the learner: a clone.pt or a LeRobot checkpoint folder")
    parser.add_argument("--dataset", required=True, type=Path)
    parser.add_argument("--out", required=True, type=Path)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--beta", type=float, default=0.3)
    parser.add_argument("--beta-decay", type=float, default=0.5, help="beta's factor from round to round")
    parser.add_argument("--label-knot", choices=["time", "nearest"], default="time")
    parser.add_argument("--label-after-end", action="store_true",
                        help="record the steps after the plan's end too (the runs before this option did)")
    parser.add_argument("--time-limit-factor", default="1.0", metavar="F",
                        help="DAgger episodes last F x the plan's steps + 1 s (the exam's: 1.5)")
    parser.add_argument("--max-phase-distance", default="0.1", metavar="M",
                        help="cut DAgger episodes farther than M m from the plan (inf: keep all; before it, all kept)")
    parser.add_argument("--train-epochs", type=float, metavar="E",
                        help="retrain the clones E passes over each dataset (default: as the learner was trained)")
    parser.add_argument("--validation-episodes", type=int, metavar="N",
                        help="each round's validation: rollouts per cell (default: the preset's; a WOLF-VLA "
                             "learner's validation costs as much as an exam, so fewer keep a round affordable)")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--train-seeds", nargs="*", type=int, default=[], metavar="S",
                        help="clones of other seeds trained on every round's dataset and examined (clone only)")
    parser.add_argument("--dart", type=Path, metavar="DATASET", help="the DART-only dataset of equal frames")
    parser.add_argument("--records", type=Path, metavar="DIR", help="copy dagger.md and the records here")
    args = parser.parse_args()
    if args.rounds < 1 or args.workers < 1 or (args.validation_episodes is not None and args.validation_episodes < 1):
        parser.error("--rounds, --workers and --validation-episodes must be at least 1")
    for name, dataset in (("--dataset", args.dataset), ("--dart", args.dart)):
        if dataset is not None and not (dataset / "meta" / "info.json").exists():
            parser.error(f"{name} {dataset} is not a LeRobot dataset (no meta/info.json)")
    if not Path(args.policy).exists():
        parser.error(f"--policy {args.policy} not found")
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    started = time.time()
    logs = args.out / "logs"
    from wolfvla.dagger.collect import rounds_held

    start = rounds_held(args.dataset)  # the learner's round: 0, or the aggregate's last when continuing one
    examine(args.policy, args.dataset, args.out / "eval" / f"round-{start}", args.workers, logs / f"round-{start}.log")
    rounds_dir = args.out / "rounds"
    if not (rounds_dir / "rounds.json").exists() or len(json.loads((rounds_dir / "rounds.json").read_text())
                                                        ["rounds"]) < args.rounds:
        resume = ["--resume"] if rounds_dir.exists() else []
        run_logged(wolfvla("dagger", "--policy", args.policy, "--dataset", str(args.dataset), "--out", str(rounds_dir),
                           "--rounds", str(args.rounds), "--beta", str(args.beta),
                           "--beta-decay", str(args.beta_decay), "--label-knot", args.label_knot,
                           *(["--label-after-end"] if args.label_after_end else []),
                           "--time-limit-factor", args.time_limit_factor,
                           "--max-phase-distance", args.max_phase_distance, *PROTOCOL,
                           *(["--train-epochs", str(args.train_epochs)] if args.train_epochs else []),
                           *(["--validation-episodes", str(args.validation_episodes)]
                             if args.validation_episodes else []),
                           "--workers", str(args.workers), *resume), logs / "dagger.log")
    rounds = json.loads((rounds_dir / "rounds.json").read_text())["rounds"]
    for record in rounds:
        examine(record["checkpoint"], args.dataset, args.out / "eval" / f"round-{record['round']}", args.workers,
                logs / f"round-{record['round']}.log")
    if args.train_seeds and not args.policy.endswith(".pt"):
        parser.error("--train-seeds retrains clones; the learner is not a clone.pt")
    clone_learner = args.policy.endswith(".pt")
    settings = learner_settings(args.policy, args.train_epochs) if clone_learner else []
    for seed in args.train_seeds:
        datasets = [(start, args.dataset)] + [(r["round"], Path(r["dataset"])) for r in rounds]
        for number, dataset in datasets:
            seeded_clone(dataset, seed, args.out / "eval" / f"round-{number}-seed{seed}", args.workers,
                         logs / f"round-{number}-seed{seed}.log", settings)
    if args.dart is not None and clone_learner:  # trained as the learner was: its seed, size, length, clock
        seeded_clone(args.dart, learner_seed(args.policy), args.out / "eval" / "dart", args.workers,
                     logs / "dart.log", settings)
    elif args.dart is not None:
        fit_clone(args.dart, args.out / "eval" / "dart", args.workers, logs / "dart.log")
    table = write_table(args.out, args.policy, args.dataset, start, rounds, args.dart,
                        "benchmarks/dagger_small.py " + " ".join(sys.argv[1:]))
    runs = sorted(p.parent for p in args.out.glob("eval/*/aggregate.csv"))
    report(table, lambda: publish(table, runs, args.out, args.records, rounds_dir) if args.records else None, started)


def publish(table: Path, runs: list[Path], out: Path, records: Path, rounds_dir: Path) -> None:
    """The table and the evaluations' records, and each round's ``round.json`` (what it
    collected, the dataset's statistics, its validation) as ``rounds/round-<r>.json``."""
    import shutil

    publish_records(table, runs, out, records)
    (records / "rounds").mkdir(parents=True, exist_ok=True)
    for marker in sorted(rounds_dir.glob("round-*/round.json")):
        shutil.copy(marker, records / "rounds" / f"{marker.parent.name}.json")


if __name__ == "__main__":
    main()
