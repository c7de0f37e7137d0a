"""The reference policies on a whole protocol under the benchmark's rules: the OC expert
must solve every cell (>= 98%), ``stand`` (upright, going nowhere) and ``zero`` (servos
limp) must fail (<= 2%).

    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/expert_protocol.py --preset paper --workers 2

Writes each policy's results under ``--out`` (resumable: rerun the same command after an
interruption) and a small markdown table, per family x horizon x distractor cell, to
``benchmarks/results/reference_policies_<preset>.md`` (committed; the README cites it).
"""

from __future__ import annotations

import argparse
import json
import platform
import time
from pathlib import Path

import pandas as pd

import wolfvla  # noqa: F401
from wolfvla.benchmark.policies import ExpertPolicy, StandPolicy, ZeroPolicy
from wolfvla.benchmark.protocol import evaluate, get_benchmark
from wolfvla.dataset.stats import ABBREVIATIONS
from wolfvla.reports.evaluation_tables import write_evaluation_tables
from wolfvla.task.references import DEFAULT_DIR  # noqa: F401  (the default cache)

RESULTS = Path(__file__).resolve().parent / "results"


def cell_table(tables: dict[str, pd.DataFrame]) -> str:
    lines = ["| task | horizon | distractors | " + " | ".join(f"{p} success %" for p in tables) + " | expert soft % |"
             " expert fell % | min unseen distance |",
             "|---|---|---|" + "---|" * (len(tables) + 3)]
    expert = tables["expert"].set_index(["family", "horizon", "distractors"])
    for (family, horizon, distractors), row in expert.iterrows():
        values = [tables[p].set_index(["family", "horizon", "distractors"]).loc[(family, horizon, distractors),
                                                                              "success"] for p in tables]
        soft = "-" if pd.isna(row["soft_success"]) else f"{row['soft_success']:.1f}"
        lines.append(f"| {ABBREVIATIONS[family]} | {horizon} | {'yes' if distractors else 'no'} | "
                     + " | ".join(f"{v:.1f}" for v in values)
                     + f" | {soft} | {row['fell']:.1f} | {row['min_nearest_train_distance']:.2f} |")
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--preset", default="paper", choices=["tiny", "small", "paper"])
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--out", type=Path, default=Path("data/benchmark/reference_policies"))
    parser.add_argument("--references", type=Path, default=None, help="reference cache (default: the package's)")
    args = parser.parse_args()
    config = get_benchmark(args.preset)
    tables, summaries = {}, {}
    for policy in (ExpertPolicy(), StandPolicy(), ZeroPolicy()):
        start = time.perf_counter()
        out = args.out / args.preset / policy.name
        summary = evaluate(policy, config, out, workers=args.workers,
                           **({"references_dir": args.references} if args.references else {}))
        write_evaluation_tables(out)
        summary["wall_s"] = round(time.perf_counter() - start, 1)
        summaries[policy.name] = summary
        tables[policy.name] = pd.read_csv(out / "aggregate.csv")
        print(json.dumps(summary))
    worst = tables["expert"]["success"].min()
    text = [f"# Reference policies on the `{args.preset}` protocol ({summaries['expert']['episodes']} episodes each)",
            "", f"Command: `OMP_NUM_THREADS=1 .venv/bin/python benchmarks/expert_protocol.py --preset {args.preset} "
            f"--workers {args.workers}` on {platform.node() or 'this machine'} ({args.workers} workers).",
            "Rules: unseen motions (evaluation parameter region), perturbed starts, success = goal met while still, "
            "then held 1 s (wolfvla.task.success).", "",
            "| policy | success % | fell % | wall-clock (s, incl. solving references) |", "|---|---|---|---|"]
    text += [f"| {p} | {s['success']:.1f} | {s['fell']:.1f} | {s['wall_s']:.0f} |" for p, s in summaries.items()]
    text += ["", f"Worst expert cell: {worst:.1f}%. Per cell:", "", cell_table(tables), ""]
    RESULTS.mkdir(exist_ok=True)
    path = RESULTS / f"reference_policies_{args.preset}.md"
    path.write_text("\n".join(text))
    print(path.read_text())


if __name__ == "__main__":
    main()
