"""Does the dataset teach feedback? The clone baseline trained on a dataset with DART
rollouts against the same dataset's nominal rollouts only, on unseen evaluation
references of every family.

    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/clone_feedback.py --plans 10 --episodes 5 --workers 2

Generates one dataset of every family (``--plans`` training plans per family, two
perturbed rollouts each, horizon ``--horizon``), clones it twice (all episodes /
nominal only, same network and training), and evaluates both, with the expert as the
reference, on the benchmark protocol restricted to that horizon (``--episodes`` per
distractor setting and family; unseen motions, perturbed starts, success that holds).
Prints and writes (``benchmarks/results/clone_feedback.md``) the table per family.
Resumable: the dataset and every finished evaluation are kept under ``--out``.
"""

from __future__ import annotations

import argparse
import json
import time
from dataclasses import replace
from pathlib import Path

import pandas as pd

import wolfvla  # noqa: F401
from wolfvla.benchmark.policies import ExpertPolicy
from wolfvla.benchmark.protocol import evaluate, get_benchmark
from wolfvla.benchmark.unseen import dataset_parameters
from wolfvla.config import get_preset
from wolfvla.dataset.stats import ABBREVIATIONS
from wolfvla.generate import generate
from wolfvla.policy.clone.configuration_clone import CloneConfig
from wolfvla.policy.clone.modeling_clone import ClonePolicy, train_clone
from wolfvla.reports.evaluation_tables import write_evaluation_tables
from wolfvla.task.references import DEFAULT_DIR

RESULTS = Path(__file__).resolve().parent / "results"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--plans", type=int, default=10)
    parser.add_argument("--episodes", type=int, default=5)
    parser.add_argument("--horizon", default="S", choices=["S", "M", "L"])
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--seed", type=int, default=0, help="seed of the clones' training")
    parser.add_argument("--out", type=Path, default=Path("data/benchmark/clone_feedback"))
    parser.add_argument("--references", type=Path, default=DEFAULT_DIR, help="cache of the OC references")
    args = parser.parse_args()
    timing = {}
    dataset = args.out / "dataset"
    if not (dataset / "meta" / "info.json").exists():
        start = time.perf_counter()
        config = replace(get_preset("tiny").dataset, plans_per_family=args.plans, perturbed_per_plan=2,
                         horizon=args.horizon, repo_id="wolfvla/clone-probe")
        summary = generate(config, dataset, workers=args.workers, resume=dataset.with_name("dataset.staging").exists())
        timing["generate_s"] = round(time.perf_counter() - start, 1)
        print(f"dataset: {summary['episodes']} episodes ({summary['plans']} plans), {summary['dataset_s']:.0f} s")
    training = dataset_parameters(dataset)  # unseen distance against this dataset's own plans
    bench = get_benchmark("tiny", horizons=(args.horizon,), episodes=args.episodes)
    results = {"expert": evaluate(ExpertPolicy(), bench, args.out / "expert", workers=args.workers,
                                  training=training, references_dir=args.references)}
    write_evaluation_tables(args.out / "expert")
    for name, nominal_only in (("clone_dart", False), ("clone_nominal_only", True)):
        checkpoint = args.out / name / "clone.pt"
        start = time.perf_counter()
        if checkpoint.exists():
            policy = ClonePolicy.load(checkpoint)
        else:
            policy = train_clone(dataset, CloneConfig(nominal_only=nominal_only, seed=args.seed), out=checkpoint,
                                 progress=True)
        timing[f"{name}_train_s"] = round(time.perf_counter() - start, 1)
        policy.name = name
        results[name] = evaluate(policy, bench, args.out / name, workers=args.workers, training=training,
                                 references_dir=args.references)
        results[name]["train_frames"] = policy.meta["frames"]
        write_evaluation_tables(args.out / name)
    episodes = {name: pd.read_json(args.out / name / "episodes.jsonl", lines=True) for name in results}
    rows = ["| task | " + " | ".join(f"{n} success %" for n in episodes) + " | "
            + " | ".join(f"{n} fell %" for n in episodes if n != "expert") + " |", "|---|" + "---|" * (2 * len(episodes) - 1)]
    for family in ABBREVIATIONS:
        parts = {n: e[e["family"] == family] for n, e in episodes.items()}
        if any(p.empty for p in parts.values()):
            continue
        rows.append(f"| {ABBREVIATIONS[family]} | " + " | ".join(f"{100 * p['success'].mean():.0f}" for p in parts.values())
                    + " | " + " | ".join(f"{100 * parts[n]['fell'].mean():.0f}" for n in parts if n != "expert") + " |")
    rows.append("| **All** | " + " | ".join(f"{r['success']:.1f}" for r in results.values()) + " | "
                + " | ".join(f"{results[n]['fell']:.1f}" for n in results if n != "expert") + " |")
    text = [f"# Clone baseline on unseen references: nominal-only against DART rollouts (horizon {args.horizon})", "",
            f"Command: `OMP_NUM_THREADS=1 .venv/bin/python benchmarks/clone_feedback.py --plans {args.plans} "
            f"--episodes {args.episodes} --horizon {args.horizon} --workers {args.workers} --seed {args.seed}`.",
            f"Dataset: {args.plans} training plans per family x (1 nominal + 2 DART rollouts), horizon {args.horizon}; "
            f"clone trained on {results['clone_dart']['train_frames']} frames (DART) and "
            f"{results['clone_nominal_only']['train_frames']} (nominal only), one seed ({args.seed}).",
            f"Evaluation: {2 * args.episodes} episodes per family ({args.episodes} without and {args.episodes} with "
            "distractors), unseen motions, perturbed starts, success held 1 s.", "", *rows, "",
            f"Timing (s): {json.dumps(timing)}", ""]
    RESULTS.mkdir(exist_ok=True)
    (RESULTS / "clone_feedback.md").write_text("\n".join(text))
    print("\n".join(text))


if __name__ == "__main__":
    main()
