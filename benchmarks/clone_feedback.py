"""Does the dataset teach feedback? The clone baseline trained on a dataset with DART
rollouts against the same dataset's nominal rollouts only, on held-out evaluation tasks.

    .venv/bin/python benchmarks/clone_feedback.py [--family walk_forward] [--plans 12] [--episodes 10]

Generates a one-family dataset (``--plans`` plans, two perturbed rollouts each, horizon
S), clones it twice (all episodes / nominal only, same network and training), and
evaluates both with the benchmark protocol (horizon S, with and without distractors).
The reference is the OC expert on the same evaluation episodes.
"""

from __future__ import annotations

import argparse
import tempfile
from dataclasses import replace
from pathlib import Path

import wolfvla  # noqa: F401
from wolfvla.benchmark.policies import ExpertPolicy
from wolfvla.benchmark.protocol import evaluate, get_benchmark
from wolfvla.config import get_preset
from wolfvla.generate import generate
from wolfvla.policy.clone.configuration_clone import CloneConfig
from wolfvla.policy.clone.modeling_clone import train_clone


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--family", default="walk_forward")
    parser.add_argument("--plans", type=int, default=12)
    parser.add_argument("--episodes", type=int, default=10)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--out", type=Path, help="keep dataset and results here (default: a temporary folder)")
    args = parser.parse_args()
    root = args.out or Path(tempfile.mkdtemp())
    data_config = replace(get_preset("tiny").dataset, families=(args.family,), plans_per_family=args.plans,
                          perturbed_per_plan=2, repo_id="wolfvla/clone-probe")
    summary = generate(data_config, root / "dataset", workers=args.workers, progress=True)
    print(f"dataset: {summary['episodes']} episodes ({summary['plans']} plans), {summary['dataset_s']:.0f} s")
    bench = get_benchmark("tiny", families=(args.family,), episodes=args.episodes)
    results = {"expert (reference)": evaluate(ExpertPolicy(), bench, root / "expert", progress=True)}
    for label, nominal_only in (("clone, nominal + DART", False), ("clone, nominal only", True)):
        policy = train_clone(root / "dataset", CloneConfig(nominal_only=nominal_only), progress=True)
        policy.name = "clone-nominal" if nominal_only else "clone-dart"
        results[label] = evaluate(policy, bench, root / policy.name, progress=True)
        results[label]["train_frames"] = policy.meta["frames"]
        results[label]["final_loss"] = round(policy.meta["final_loss"], 4)
    print(f"\n{args.family}, horizon S, {2 * args.episodes} held-out episodes each:")
    for label, r in results.items():
        extra = f"  (trained on {r['train_frames']} frames, loss {r['final_loss']})" if "train_frames" in r else ""
        print(f"  {label:24s} success {r['success']:5.1f}%  fell {r['fell']:5.1f}%{extra}")
    expert = results["expert (reference)"]["success"]
    for label in ("clone, nominal + DART", "clone, nominal only"):
        print(f"  {label:24s} / expert: {results[label]['success'] / max(expert, 1e-9):.2f}")


if __name__ == "__main__":
    main()
