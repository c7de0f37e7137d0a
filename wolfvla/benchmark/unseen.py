"""Is every evaluation reference unseen? Distances from evaluation tasks to training tasks.

The splits are disjoint by construction (``wolfvla.scene.parameter_split``); this
module checks it on the tasks themselves: for every evaluation task of a protocol,
the distance (band units, Chebyshev) in parameter space to the nearest task that a
dataset's generation could solve (every slot, every retry), and a check that fails
when any is closer than ``TOLERANCE``.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import asdict
from pathlib import Path

from wolfvla.files import write_text_atomically
from wolfvla.scene.parameter_split import TOLERANCE, nearest_distance
from wolfvla.scene.seeds import training_task_seed


def training_parameters(dataset_config) -> dict[str, list[dict]]:
    """Parameters of every training task a dataset config's generation may solve: the
    first attempt and every retry of every slot, seeded as the generator seeds them
    (``wolfvla.scene.seeds.training_task_seed``)."""
    from wolfvla.scene.tasks import sample_task

    out: dict[str, list[dict]] = {}
    for family in dataset_config.families:
        out[family] = [
            sample_task(family, training_task_seed(dataset_config.seed, family, slot, attempt), "train",
                        distractors=0, horizon=dataset_config.horizon).params
            for slot in range(dataset_config.plans_per_family) for attempt in range(dataset_config.max_attempts)
        ]
    return out


def cached_training_parameters(dataset_config, folder: Path | str | None) -> dict[str, list[dict]]:
    """``training_parameters`` kept on disk (the paper preset samples ~30,000 tasks)."""
    if folder is None:
        return training_parameters(dataset_config)
    text = json.dumps(asdict(dataset_config), sort_keys=True, default=str)
    path = Path(folder) / f"training-parameters-{hashlib.sha1(text.encode()).hexdigest()[:12]}.json"
    if path.exists():
        return json.loads(path.read_text())
    params = training_parameters(dataset_config)
    write_text_atomically(path, json.dumps(params))
    return params


def dataset_parameters(root: Path | str) -> dict[str, list[dict]]:
    """Parameters of the plans a generated dataset holds (its episodes table)."""
    from wolfvla.dataset.writer import read_episodes_table

    table = read_episodes_table(root)
    out: dict[str, list[dict]] = {}
    for family, part in table.groupby("family"):
        out[str(family)] = [json.loads(p) for p in part.drop_duplicates("plan_id")["params"]]
    return out


def nearest_training_distance(family: str, params: dict, training: dict[str, list[dict]]) -> float:
    return nearest_distance(family, params, training.get(family, []))


def check_unseen(evaluation: list[tuple[str, dict]], training: dict[str, list[dict]],
                 tolerance: float = TOLERANCE) -> list[float]:
    """Distances of the (family, params) evaluation tasks to the nearest training task;
    raises ValueError naming the first task closer than ``tolerance``."""
    distances = []
    for family, params in evaluation:
        d = nearest_training_distance(family, params, training)
        if d < tolerance - 1e-9:
            raise ValueError(f"evaluation task {family} {params} is {d:.3f} bands from a training task "
                             f"(tolerance {tolerance})")
        distances.append(d)
    return distances
