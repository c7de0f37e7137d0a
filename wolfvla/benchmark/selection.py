"""Choosing a training run's checkpoint by closed-loop success on validation tasks.

Loss does not tell which checkpoint walks (``benchmarks/results/wolfvla_wf_probe.md``: the
run with 4x the samples ended at half the training loss and fell in all 20 episodes), so
every saved checkpoint of a run is rolled out on the ``validation`` split (unseen plans
of the training region, never an evaluation task), and ``checkpoints/best`` is linked to
the one with the highest success (ties: fewer falls, then the later step).
"""

from __future__ import annotations

import json
import os
from dataclasses import replace
from pathlib import Path

from wolfvla.files import write_text_atomically


def run_checkpoints(run: Path | str) -> list[Path]:
    """The run's ``checkpoints/<step>`` folders, in step order."""
    folder = Path(run) / "checkpoints"
    steps = [p for p in folder.iterdir() if p.is_dir() and not p.is_symlink() and p.name.isdigit()] \
        if folder.is_dir() else []
    if not steps:
        raise ValueError(f"{run}: no checkpoints/<step>/ folders")
    return sorted(steps, key=lambda p: int(p.name))


def select_checkpoint(run: Path | str, preset: str = "tiny", episodes: int = 1, horizons: tuple[str, ...] = ("S",),
                      workers: int = 1, references_dir: Path | str | None = None, progress: bool = True,
                      families: tuple[str, ...] | None = None, distractors: tuple[bool, ...] = (False, True)) -> dict:
    """Evaluate every checkpoint on the validation split, under the observation the run was
    trained on; link ``checkpoints/best``; the per-checkpoint success is written to
    ``validation.json`` beside the checkpoints."""
    from wolfvla.benchmark.lerobot_policy import LeRobotCheckpointPolicy, checkpoint_observation, observation_protocol
    from wolfvla.benchmark.protocol import evaluate, get_benchmark
    from wolfvla.task.references import DEFAULT_DIR

    run = Path(run)
    checkpoints = run_checkpoints(run)
    config = replace(get_benchmark(preset), split="validation", episodes=episodes, horizons=tuple(horizons),
                     distractors=tuple(distractors),
                     **observation_protocol(checkpoint_observation(checkpoints[-1] / "pretrained_model")))
    if families:
        config = replace(config, families=tuple(families))
    rows = []
    for checkpoint in checkpoints:
        policy = LeRobotCheckpointPolicy(checkpoint / "pretrained_model", threads=1 if workers > 1 else None)
        summary = evaluate(policy, config, run / "validation" / checkpoint.name,
                           references_dir=references_dir or DEFAULT_DIR, progress=progress, workers=workers,
                           training={})
        rows.append({"step": int(checkpoint.name), "checkpoint": checkpoint.name, "success": summary["success"],
                     "fell": summary["fell"], "episodes": summary["episodes"]})
    best = max(rows, key=lambda r: (r["success"], -r["fell"], r["step"]))
    link = run / "checkpoints" / "best"
    if link.is_symlink() or link.exists():
        link.unlink()
    os.symlink(best["checkpoint"], link)
    result = {"protocol": config.to_dict(), "checkpoints": rows, "best": best}
    write_text_atomically(run / "validation.json", json.dumps(result, indent=1))
    return result
