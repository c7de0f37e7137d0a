"""The default WOLF-VLA on the `small` dataset, all seven families, beside the clone, the
OC expert and the paper's Table I: the 210-episode `small` protocol (unseen references),
closed loop in MuJoCo, per family with 95% Wilson intervals.

    .venv/bin/python benchmarks/vla_small.py --dataset data/small/dataset --out data/small/study \\
        [--seeds 0 1] [--states full proprio] [--rungs wolfvla clone_features ...] [--steps N] [--jobs 2] \\
        [--clone-seeds 1 2] [--records benchmarks/results/small] [--train-only]
    .venv/bin/python benchmarks/vla_small.py --from-records benchmarks/results/small

``--out`` is laid out as a preset's results folder (``wolfvla.results_layout``):
``eval/expert``, ``eval/clone`` (and ``eval/clone-seed<S>`` with ``--clone-seeds``),
``eval/wolfvla/seed<S>`` (each seed's run and its evaluation; ``eval/wolfvla`` pools the
seeds) and ``eval/wolfvla-proprio``; ``--rungs`` other than the
default (``vla_probe.RUNGS``, e.g. ``clone_features``, the control: the clone's features
through the same head) train and are examined into ``ladder/<rung>[-proprio]/seed<S>``,
each row of the table paired against the clone as the default's are. Every piece
resumes (each training from its last checkpoint, each evaluation from its
``episodes.jsonl``), so a run cut short continues where it stopped. ``--records`` copies
the table, every evaluation's records (no checkpoints) and the dataset's episode table
into the repository in the same layout, so that ``wolfvla paper --results RECORDS``
regenerates the tables from them alone. ``--from-records DIR`` rewrites ``DIR/vla_small.md``
from the records there (its notes kept), with no ``data/``: after a run's records are
replaced, e.g. a retrained clone's. ``--train-only`` builds the cache and trains the runs
(resuming each), examining nothing: the next run without it examines them.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from vla_probe import RUNGS, commit, publish_records, report, resolved, run_logged, trained, wolfvla  # noqa: E402

PROTOCOL = ("--preset", "small")
FAMILIES = ("walk_forward", "side_walk", "turn", "walk_around", "stairs_up", "stairs_up_down", "squat")


def evaluated(policy: list[str], dataset: Path, folder: Path, workers: int, log: Path) -> Path:
    """``wolfvla evaluate`` of ``policy`` (its CLI arguments) on the protocol into ``folder``
    (the training tasks read from ``dataset``), unless ``folder`` holds a finished one."""
    if not (folder / "aggregate.csv").exists():
        run_logged(wolfvla("evaluate", *policy, *PROTOCOL, "--dataset", str(dataset), "--workers", str(workers),
                           "--out", str(folder)), log)
    return folder


def reference(out: Path, dataset: Path, policy: str, workers: int = 1) -> Path:
    """The expert or the clone (fit from the dataset inside ``evaluate``) on the protocol."""
    return evaluated(["--policy", policy], dataset, out / "eval" / policy, workers, out / "logs" / f"{policy}.log")


def seeded_clone(dataset: Path, seed: int, folder: Path, workers: int, log: Path, settings: list[str] = ()) -> Path:
    """A clone trained on ``dataset`` with ``seed`` (``wolfvla train --policy clone``, with
    ``settings`` as its ``--set`` pairs) into ``folder/train`` and examined into ``folder``,
    unless done: one clone's success swings by several points with its seed, so a
    comparison with one clone can be luck."""
    checkpoint = folder / "train" / "clone.pt"
    if not checkpoint.exists():
        run_logged(wolfvla("train", "--policy", "clone", *PROTOCOL, "--dataset", str(dataset), "--seed", str(seed),
                           *(["--set", *settings] if settings else []), "--out", str(folder / "train")), log)
    return evaluated(["--policy", "clone", "--checkpoint", str(checkpoint)], dataset, folder, workers, log)


def clone_seed(out: Path, dataset: Path, seed: int) -> Path:
    """The study's clone (``eval/clone``'s defaults) with another seed, in ``eval/clone-seed<S>``."""
    return seeded_clone(dataset, seed, out / "eval" / f"clone-seed{seed}", 1, out / "logs" / f"clone-seed{seed}.log")


def clone_seeds(out: Path) -> list[Path]:
    """``eval/clone`` (seed 0) and every ``eval/clone-seed<S>`` that was examined."""
    return [p.parent for p in [out / "eval" / "clone" / "aggregate.csv",
                               *sorted(out.glob("eval/clone-seed*/aggregate.csv"))] if p.exists()]


def vla(out: Path, dataset: Path, state: str, seed: int, steps: int | None, rung: str = "wolfvla",
        examine: bool = True) -> Path:
    """Train (or resume) and evaluate WOLF-VLA: the default (image on, tagged instructions)
    or a rung of the probe's ladder (``vla_probe.RUNGS``: its settings, its image switch);
    with ``examine`` false, only train (the evaluation left to a later run)."""
    folder = run_folder(out, rung, state) / f"seed{seed}"
    train = folder / "train"
    step_args = ["--steps", str(steps)] if steps else []
    config, image = resolved(rung)
    settings = [f"{k}={json.dumps(v) if isinstance(v, bool) else v}" for k, v in config.items()]
    if not trained(train, steps or 25_000):
        run_logged(wolfvla("train", "--policy", "wolfvla", *PROTOCOL, "--dataset", str(dataset), "--out", str(train),
                           "--seed", str(seed), "--image", "on" if image else "off", "--state", state,
                           "--cache", str(out / "cache"), "--resume", *step_args,
                           *(["--set", *settings] if settings else [])), folder / "log.txt")
    if not examine:
        return train
    return evaluated(["--policy", str(train)], dataset, folder, 1, folder / "log.txt")


def run_name(state: str, rung: str = "wolfvla") -> str:
    return rung if state == "full" else f"{rung}-{state}"


def run_folder(out: Path, rung: str, state: str) -> Path:
    """``eval/wolfvla[-proprio]`` for the default (the paper's tables read it); the other
    rungs under ``ladder/`` (diagnostics: the paper's tables do not list them)."""
    return out / ("eval" if rung == "wolfvla" else "ladder") / run_name(state, rung)


def episodes(folder: Path) -> list[dict]:
    return [json.loads(line) for line in (folder / "episodes.jsonl").read_text().splitlines() if line.strip()]


def family_rates(records: list[dict]) -> dict[str, tuple[int, int]]:
    """family -> (successes, episodes); the stairs count soft success, as the paper's Table I."""
    from wolfvla.reports.tables import task_counts

    return {family: task_counts(records, family) for family in FAMILIES}


def average(rates: dict[str, tuple[int, int]], families: tuple[str, ...]) -> str:
    values = [100 * k / n for f, (k, n) in rates.items() if f in families and n]
    return f"{sum(values) / len(values):.1f}" if values else "-"


def table_rows(label: str, records: list[dict]) -> str:
    from wolfvla.intervals import rate_with_interval
    from wolfvla.reports.tables import PAPER_FAMILIES

    rates = family_rates(records)
    cells = [rate_with_interval(k, n) if n else "-" for k, n in rates.values()]
    fell = sum(bool(r["fell"]) for r in records)
    held = sum(bool(r["success"]) for r in records)  # the hard success: reached, held, upright
    return (f"| {label} | {len(records)} | " + " | ".join(cells) +
            f" | {average(rates, FAMILIES)} | {average(rates, PAPER_FAMILIES)} | {fell} | {held} |")


def outcomes(records: list[dict], family: str) -> dict[str, bool]:
    """episode key -> full success of one family (the stairs: every level reached), the
    binary outcome a paired test needs."""
    from wolfvla.reports.tables import episode_score

    return {r["key"]: episode_score(r) == 1.0 for r in records if r["family"] == family}


def paired_overall(records: list[dict], control: list[dict]) -> tuple[int, int]:
    """(episodes only ``records`` won, episodes only ``control`` won) over all seven
    families, paired on the same episodes."""
    from wolfvla.intervals import paired_counts

    every = {(f, k): v for f in FAMILIES for k, v in outcomes(records, f).items()}
    every_control = {(f, k): v for f in FAMILIES for k, v in outcomes(control, f).items()}
    _, mine, theirs = paired_counts(every, every_control)
    return mine, theirs


def paired_rows(label: str, records: list[dict], control: list[dict]) -> str:
    """Per family, against the control on the same episodes: the episodes only this run
    won / only the control won, and the exact McNemar p-value."""
    from wolfvla.intervals import mcnemar_exact, paired_counts

    cells = []
    for family in FAMILIES:
        _, mine, theirs = paired_counts(outcomes(records, family), outcomes(control, family))
        cells.append(f"+{mine} / -{theirs} (p={mcnemar_exact(mine, theirs):.2f})")
    mine, theirs = paired_overall(records, control)
    return f"| {label} | " + " | ".join(cells) + f" | +{mine} / -{theirs} (p={mcnemar_exact(mine, theirs):.2f}) |"


def write_table(out: Path, command: str) -> Path:
    from wolfvla.reports.published import TABLE_I_GROOT, TABLE_I_GROOT_AVERAGE

    lines = ["# WOLF-VLA on the `small` protocol, all seven families", "",
             "Closed loop in MuJoCo on the evaluation split (unseen references, held-out object-colour pairs, "
             "perturbed starts): S/M/L x with and without distractors x 5 rollouts per family. Success with its "
             "95% Wilson interval (stairs: soft success, as the paper's Table I); averages are unweighted over "
             "the seven families and over the paper's four (WF, WA, SU, SUD). held: the episodes whose goal was "
             "reached and held upright (the hard success: a stairs episode that climbs every step and then falls "
             "is a full soft success, and not held).", "",
             "| policy | episodes | " + " | ".join(FAMILIES) + " | avg 7 | avg paper 4 | fell | held |",
             "|---|---:|" + "---|" * len(FAMILIES) + "---:|---:|---:|---:|"]
    for policy in ("expert", "clone", "clone-8k"):  # clone-8k: trained a fixed 8000 steps, the old default
        if (out / "eval" / policy / "aggregate.csv").exists():
            lines.append(table_rows(policy, episodes(out / "eval" / policy)))
        if policy == "clone" and len(clones := clone_seeds(out)) > 1:
            lines += [table_rows(f"clone {folder.name.removeprefix('clone-')}", episodes(folder))
                      for folder in clones[1:]]
            lines.append(table_rows(f"**clone, {len(clones)} seeds pooled**",
                                    [r for folder in clones for r in episodes(folder)]))
    for label, folders in vla_runs(out):
        for folder in folders:
            lines.append(table_rows(f"{label} {folder.name}", episodes(folder)))
        if len(folders) > 1:
            lines.append(table_rows(f"**{label}, seeds pooled**", [r for f in folders for r in episodes(f)]))
    paper = {f: sum(TABLE_I_GROOT[f].values()) / len(TABLE_I_GROOT[f]) for f in TABLE_I_GROOT}
    lines.append("| GR00T-N1 (published, Table I; paper protocol, 20 per cell) | 480 | " +
                 " | ".join(f"{paper[f]:.1f}" if f in paper else "-" for f in FAMILIES) +
                 f" | - | {TABLE_I_GROOT_AVERAGE:.1f} | - | - |")
    if (out / "eval" / "clone" / "aggregate.csv").exists():
        control = episodes(out / "eval" / "clone")
        paired = [paired_rows(f"{label} {folder.name}", episodes(folder), control)
                  for label, folders in vla_runs(out) for folder in folders]
        if paired:
            lines += ["", "Paired against the clone on the same episodes: +episodes only the run succeeded in / "
                          "-episodes only the clone did, and the exact McNemar p-value (two-sided; below 0.05 "
                          "the difference is more than the episodes' luck).", "",
                      "| run | " + " | ".join(FAMILIES) + " | all seven |", "|---|" + "---|" * (len(FAMILIES) + 1)]
            lines += paired
    lines += ["", f"Made by `{command}` at commit {commit()} on {time.strftime('%Y-%m-%d')}; each run's training "
                  "settings are in its `wolfvla_train.json`."]
    path = out / "vla_small.md"
    path.write_text("\n".join(lines) + "\n")
    return path


def vla_runs(out: Path) -> list[tuple[str, list[Path]]]:
    """(label, its evaluated seed folders) of the default and of every ladder rung run, in
    the ladder's order; a rung is labelled ``ladder: <rung>[-proprio]``."""
    found = []
    for rung in ["wolfvla", *[r for r in RUNGS if r != "wolfvla"]]:
        for state in ("full", "proprio"):
            folder = run_folder(out, rung, state)
            seeds = sorted(p.parent for p in folder.glob("seed*/aggregate.csv"))
            if seeds:
                found.append((run_name(state, rung) if rung == "wolfvla" else f"ladder: {run_name(state, rung)}",
                              seeds))
    return found


def pool(out: Path, states: list[str]) -> None:
    """``eval/wolfvla[-proprio]``: each run's seeds pooled into one evaluation."""
    from wolfvla.benchmark.results import pool_seeds

    for state in states:
        if any((out / "eval" / run_name(state)).glob("seed*/aggregate.csv")):
            pool_seeds(out / "eval" / run_name(state))


def publish(out: Path, records: Path, dataset: Path) -> None:
    """``vla_small.md``, every evaluation's records (the seeds' and their pooled aggregate)
    and the dataset's episode table (its statistics) and Fig. 1's snapshots (drawn from its frames,
    which the repository does not keep) into ``records``."""
    import shutil

    from wolfvla.reports.dataset_figures import SNAPSHOTS, dataset_snapshots

    runs = (sorted(out.glob("eval/*/aggregate.csv")) + sorted(out.glob("eval/*/seed*/aggregate.csv")) +
            sorted(out.glob("ladder/*/seed*/aggregate.csv")))
    publish_records(out / "vla_small.md", [p.parent for p in runs], out, records)
    meta = records / "dataset" / "meta"
    meta.mkdir(parents=True, exist_ok=True)
    shutil.copy(dataset / "meta" / "wolfvla_episodes.parquet", meta / "wolfvla_episodes.parquet")
    dataset_snapshots(dataset, records / "dataset" / SNAPSHOTS)


def rewrite_from_records(records: Path, command: str) -> Path:
    """``records/vla_small.md`` written again from ``records/eval``, its notes kept."""
    from vla_probe import kept_notes

    target = records / "vla_small.md"
    notes = kept_notes(target)
    write_table(records, command)
    target.write_text(target.read_text() + notes)
    print(target.read_text())
    return target


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--dataset", type=Path)
    parser.add_argument("--out", type=Path)
    parser.add_argument("--from-records", type=Path, metavar="DIR",
                        help="only rewrite DIR/vla_small.md from the records in DIR (no data/)")
    parser.add_argument("--seeds", nargs="+", type=int, default=[0, 1])
    parser.add_argument("--states", nargs="+", default=["full"], choices=["full", "proprio"])
    parser.add_argument("--rungs", nargs="+", default=["wolfvla"], choices=list(RUNGS), metavar="NAME",
                        help="the default (wolfvla) and/or rungs of the probe's ladder, e.g. clone_features (the "
                             "control: the clone's features through the same head); rungs go under OUT/ladder")
    parser.add_argument("--clone-seeds", nargs="*", type=int, default=[], metavar="S",
                        help="clones of other seeds beside eval/clone (seed 0), each examined into eval/clone-seed<S>")
    parser.add_argument("--steps", type=int, help="optimiser steps of each WOLF-VLA run (default: the preset's)")
    parser.add_argument("--jobs", type=int, default=2, help="runs trained and evaluated at once (1 core each)")
    parser.add_argument("--records", type=Path, metavar="DIR", help="copy the table and the records here")
    parser.add_argument("--train-only", action="store_true",
                        help="build the cache and train (or resume) the runs; examine nothing (a later run does)")
    args = parser.parse_args()
    if args.from_records is not None:
        if not (args.from_records / "eval").is_dir():
            parser.error(f"--from-records {args.from_records}: no eval/ folder of records")
        rewrite_from_records(args.from_records, "benchmarks/vla_small.py " + " ".join(sys.argv[1:]))
        return
    if args.dataset is None or args.out is None:
        parser.error("--dataset and --out are required (or --from-records DIR)")
    if args.jobs < 1 or (args.steps is not None and args.steps < 1):
        parser.error("--jobs and --steps must be at least 1")
    if not (args.dataset / "meta" / "info.json").exists():
        parser.error(f"--dataset {args.dataset} is not a LeRobot dataset (no meta/info.json)")
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    started = time.time()
    from wolfvla.policy.vla.cache import build_feature_cache

    build_feature_cache(args.dataset, 3, args.out / "cache", workers=2)  # once, before the runs share it
    if args.train_only:
        with ThreadPoolExecutor(args.jobs) as runs:
            for done in runs.map(lambda run: vla(args.out, args.dataset, *run, examine=False),
                                 [(state, seed, args.steps, rung) for rung in args.rungs for state in args.states
                                  for seed in args.seeds]):
                print(f"trained: {done}", file=sys.stderr)
        return
    reference(args.out, args.dataset, "expert", workers=2)  # solves and caches every reference once
    with ThreadPoolExecutor(args.jobs) as runs:
        futures = [runs.submit(reference, args.out, args.dataset, "clone")]
        futures += [runs.submit(clone_seed, args.out, args.dataset, seed) for seed in args.clone_seeds]
        futures += [runs.submit(vla, args.out, args.dataset, state, seed, args.steps, rung)
                    for rung in args.rungs for state in args.states for seed in args.seeds]
        for future in futures:
            print(f"done: {future.result()}", file=sys.stderr)
    pool(args.out, args.states)
    report(write_table(args.out, "benchmarks/vla_small.py " + " ".join(sys.argv[1:])),
           lambda: publish(args.out, args.records, args.dataset) if args.records else None, started)


if __name__ == "__main__":
    main()
