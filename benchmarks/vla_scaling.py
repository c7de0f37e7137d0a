"""Data scaling of WOLF-VLA: closed-loop success against the number of plans per family.

    .venv/bin/python benchmarks/vla_scaling.py --dataset data/small/dataset --plans 5 10 20 \\
        --epochs 8 --seeds 0 1 --workers 2 --out data/runs/small/scaling

Every run trains on all rollouts of ``p`` plans per family (drawn with the run's seed)
for the same budget per frame (``epochs`` passes over its frames at batch 32), chooses
its checkpoint on validation tasks and is evaluated on the protocol's evaluation split;
a finished run is not retrained and a finished evaluation not re-run. Writes
``scaling.md`` (success per family), ``scaling.csv`` (the rows, which ``wolfvla paper``
redraws) and ``scaling.png`` (success against plans).
"""

from __future__ import annotations

import argparse
import json
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd

from wolfvla.reports.paper import scaling_figure


def frames_of(dataset: Path, plans: int, seed: int) -> int:
    from wolfvla.dataset.writer import read_episodes_table
    from wolfvla.policy.vla.samples import select_episodes

    return int(select_episodes(read_episodes_table(dataset), plans_per_family=plans, seed=seed)["frames"].sum())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--dataset", required=True)
    parser.add_argument("--plans", nargs="+", type=int, default=[5, 10, 20, 40])
    parser.add_argument("--epochs", type=float, default=8.0, help="passes over each run's frames")
    parser.add_argument("--seeds", nargs="+", type=int, default=[0, 1])
    parser.add_argument("--preset", default="small", help="the evaluation protocol")
    parser.add_argument("--horizons", nargs="+", default=["S"])
    parser.add_argument("--families", nargs="+", default=None)
    parser.add_argument("--checkpoints", type=int, default=4, help="checkpoints per run to validate")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--references", default="data/benchmark/references")
    parser.add_argument("--out", help="default: the preset's scaling/ folder of wolfvla.results_layout")
    args = parser.parse_args()

    from wolfvla.benchmark.lerobot_policy import LeRobotCheckpointPolicy
    from wolfvla.benchmark.protocol import evaluate, get_benchmark
    from wolfvla.benchmark.selection import select_checkpoint
    from wolfvla.benchmark.unseen import dataset_parameters
    from wolfvla.dataset.writer import read_episodes_table
    from wolfvla.policy.vla.train import TrainSettings, train_vla
    from wolfvla.reports.evaluation_tables import write_evaluation_tables, write_tables_below

    from wolfvla.results_layout import RunsLayout

    dataset = Path(args.dataset)
    out = Path(args.out) if args.out else RunsLayout.for_preset(args.preset).scaling
    available = read_episodes_table(dataset).groupby("family")["plan_id"].nunique().min()
    protocol = replace(get_benchmark(args.preset), horizons=tuple(args.horizons))
    if args.families:
        protocol = replace(protocol, families=tuple(args.families))
    rows = []
    for plans in args.plans:
        if plans > available:
            print(f"skipping {plans} plans per family: the dataset has {available}")
            continue
        for seed in args.seeds:
            run = out / f"plans{plans}_seed{seed}"
            frames = frames_of(dataset, plans, seed)
            steps = max(int(args.epochs * frames / 32), args.checkpoints)
            settings = TrainSettings(steps=steps, save_every=max(steps // args.checkpoints, 1), seed=seed,
                                     plans_per_family=plans, cache_workers=args.workers)
            started = time.perf_counter()
            if not (run / "checkpoints" / "last").exists():
                train_vla(dataset, run, settings, {"optimizer_lr": 3e-4})
            elif not (run / "checkpoints" / f"{steps:06d}").exists():
                train_vla(dataset, run, settings, {"optimizer_lr": 3e-4}, resume=True)
            train_s = time.perf_counter() - started
            select_checkpoint(run, args.preset, horizons=tuple(args.horizons), workers=args.workers,
                              references_dir=args.references, families=protocol.families, distractors=(False,))
            write_tables_below(run / "validation")
            summary = evaluate(LeRobotCheckpointPolicy(run, threads=1 if args.workers > 1 else None), protocol,
                               run / "eval", references_dir=args.references, workers=args.workers,
                               training=dataset_parameters(dataset))
            write_evaluation_tables(run / "eval")
            records = [json.loads(line) for line in (run / "eval" / "episodes.jsonl").read_text().splitlines()]
            per_family = {f: 100.0 * np.mean([r["success"] for r in records if r["family"] == f])
                          for f in protocol.families}
            rows.append({"plans": plans, "seed": seed, "frames": frames, "steps": steps,
                         "train_s": round(train_s), "success": summary["success"], **per_family})
    if not rows:
        return
    families = list(protocol.families)
    lines = ["| plans/family | seed | frames | steps | train s | " + " | ".join(families) + " | all |",
             "|" + "---:|" * (6 + len(families))]
    for r in rows:
        lines.append(f"| {r['plans']} | {r['seed']} | {r['frames']} | {r['steps']} | {r['train_s']} | "
                     + " | ".join(f"{r[f]:.0f}" for f in families) + f" | {r['success']:.1f} |")
    out.mkdir(parents=True, exist_ok=True)
    (out / "scaling.md").write_text("\n".join(lines) + "\n")
    pd.DataFrame(rows).to_csv(out / "scaling.csv", index=False)  # what `wolfvla paper` redraws from
    print("\n".join(lines))
    scaling_figure(pd.DataFrame(rows), out / "scaling.png", f"WOLF-VLA data scaling ({args.epochs:g} epochs per run)")


if __name__ == "__main__":
    main()
