"""The held-out OC reference of every evaluation task, solved once and cached on disk.

A reference depends on the task's motion only (family and skill parameters), not on
its scene: the same motion posed with and without distractors shares one solution.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

from wolfvla.ocp import synthesize
from wolfvla.ocp.synthesize import ocp_fingerprint
from wolfvla.scene.tasks import Task, sample_task
from wolfvla.trajectory import Trajectory

DEFAULT_DIR = Path(__file__).resolve().parents[2] / "data" / "benchmark" / "references"


class ReferenceCache:
    """``get(task, seed)``: the task's accepted OC solution (None if the OCP rejects it).

    Keys include ``ocp_fingerprint()``: after a change to the OCP the references are
    solved again rather than served from an older design. Writes are atomic
    (``Trajectory.save``), so processes may share one folder."""

    def __init__(self, root: Path | str | None = DEFAULT_DIR):
        self.root = Path(root) if root is not None else None
        self.memory: dict[str, Trajectory | None] = {}

    def key(self, task: Task) -> str:
        text = json.dumps({"family": task.family, "params": task.params, "ocp": ocp_fingerprint()},
                          sort_keys=True, default=str)
        return f"{task.family}-{hashlib.sha1(text.encode()).hexdigest()[:12]}"

    def path(self, task: Task) -> Path | None:
        return self.root / f"{self.key(task)}.npz" if self.root is not None else None

    def has(self, task: Task) -> bool:
        """Is the task's reference on disk (solved, or rejected by the OCP)?"""
        path = self.path(task)
        return path is not None and (path.exists() or path.with_suffix(".rejected").exists())

    def get(self, task: Task, seed: int) -> Trajectory | None:
        key = self.key(task)
        if key in self.memory:
            return self.memory[key]
        path = self.path(task)
        rejected = path.with_suffix(".rejected") if path is not None else None
        if path is not None and path.exists():
            traj = Trajectory.load(path)
        elif rejected is not None and rejected.exists():
            traj = None
        else:
            traj = synthesize(task.skill(), seed=seed)
            if path is not None:
                if traj.accepted:
                    traj.save(path)
                else:
                    rejected.parent.mkdir(parents=True, exist_ok=True)
                    rejected.write_text("\n".join(traj.report["failures"]))
            traj = traj if traj.accepted else None
        self.memory[key] = traj
        return traj


def evaluation_task(family: str, seed: int, horizon: str | None, distractors: bool,
                    cache: ReferenceCache, split: str = "eval", scene_seed: int | None = None,
                    attempts: int = 8) -> tuple[Task, Trajectory, int]:
    """A task of the split whose reference the OCP accepts: the seed's, or the next
    seeds' in a fixed sequence when the OCP rejects it. The motion comes from the seed,
    the scene (target type and colour, distractors) from ``scene_seed``."""
    for k in range(attempts):
        task_seed = seed + 100_003 * k
        scene = scene_seed if scene_seed is not None else task_seed
        task = sample_task(family, task_seed, split, distractors=None if distractors else 0,
                           horizon=horizon, scene_seed=scene)
        if distractors and not task.scene.distractors:
            task = sample_task(family, task_seed, split, distractors=2, horizon=horizon, scene_seed=scene)
        reference = cache.get(task, task_seed)
        if reference is not None:
            return task, reference, task_seed
    raise RuntimeError(f"no accepted reference for {family} {horizon} after {attempts} seeds from {seed}")
