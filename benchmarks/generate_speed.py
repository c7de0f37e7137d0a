"""Seconds of dataset generated per wall-second on the tiny preset, split by stage.

    .venv/bin/python benchmarks/generate_speed.py [--workers 2] [--single]

Stages (CPU seconds summed over workers): solve (OCP), execute (physics + expert),
render (ego camera), stage (staging files), write (LeRobot encoding, in the main
process, overlapped with the workers). ``--single`` also runs one worker, as the
reference for the parallel speed-up, in the same run. Writes
``benchmarks/results/generate_speed.md``.
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import wolfvla  # noqa: F401
from wolfvla.config import get_preset
from results_file import Results  # noqa: E402
from wolfvla.generate import generate


def run(workers: int) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        return generate(get_preset("tiny").dataset, Path(tmp) / "dataset", workers=workers, progress=False)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--single", action="store_true", help="also measure one worker (reference)")
    args = parser.parse_args()
    out = Results("generate_speed", "Seconds of dataset generated per wall-second, tiny preset, by stage")
    result = run(args.workers)
    t = result["timing"]
    stages = {k: t[k] for k in ("solve_s", "execute_s", "render_s", "stage_s", "write_s")}
    total = sum(stages.values())
    out.line(f"tiny preset, {args.workers} workers: {result['episodes']} episodes, {result['dataset_s']:.1f} s of "
             f"dataset in {t['wall_s']:.1f} s wall = {result['dataset_s_per_wall_s']:.2f} s of dataset per wall-second")
    for name, seconds in stages.items():
        out.line(f"  {name[:-2]:8s} {seconds:7.1f} CPU-s  {100 * seconds / total:5.1f}%")
    out.line(f"  rejected plans: {result['rejected_ocp'] + result['rejected_execution']}, "
             f"discarded perturbed rollouts: {result['discarded_perturbed']}")
    if args.single:
        single = run(1)
        out.line(f"1 worker (reference): {single['dataset_s_per_wall_s']:.2f} s/s; speed-up with {args.workers} "
                 f"workers: {result['dataset_s_per_wall_s'] / single['dataset_s_per_wall_s']:.2f}x")
    out.write()


if __name__ == "__main__":
    main()
