"""The held-out OC reference of every evaluation episode, solved once and cached on disk."""

from __future__ import annotations

from pathlib import Path

from wolfvla.ocp import synthesize
from wolfvla.ocp.synthesize import ocp_fingerprint
from wolfvla.scene.tasks import Task, sample_task
from wolfvla.trajectory import Trajectory

DEFAULT_DIR = Path(__file__).resolve().parents[2] / "data" / "benchmark" / "references"


class ReferenceCache:
    """``get(task, seed)``: the task's accepted OC solution (None if the OCP rejects it).

    Keys include ``ocp_fingerprint()``: after a change to the OCP the references are
    solved again rather than served from an older design."""

    def __init__(self, root: Path | str | None = DEFAULT_DIR):
        self.root = Path(root) if root is not None else None
        self.memory: dict[str, Trajectory | None] = {}

    def _key(self, task: Task, seed: int) -> str:
        import hashlib
        import json

        text = json.dumps({"task": task.to_dict(), "seed": seed, "ocp": ocp_fingerprint()},
                          sort_keys=True, default=str)
        return f"{task.family}-{hashlib.sha1(text.encode()).hexdigest()[:12]}"

    def get(self, task: Task, seed: int) -> Trajectory | None:
        key = self._key(task, seed)
        if key in self.memory:
            return self.memory[key]
        path = self.root / f"{key}.npz" if self.root is not None else None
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
                    cache: ReferenceCache, split: str = "eval", attempts: int = 8) -> tuple[Task, Trajectory, int]:
    """An evaluation-split task whose reference the OCP accepts: the seed, or the next
    seeds in a fixed sequence when the OCP rejects it."""
    for k in range(attempts):
        task_seed = seed + 100_003 * k
        count = None if distractors else 0
        task = sample_task(family, task_seed, split, distractors=count, horizon=horizon)
        if distractors and not task.scene.distractors:
            task = sample_task(family, task_seed, split, distractors=2, horizon=horizon)
        reference = cache.get(task, task_seed)
        if reference is not None:
            return task, reference, task_seed
    raise RuntimeError(f"no accepted reference for {family} {horizon} after {attempts} seeds from {seed}")
