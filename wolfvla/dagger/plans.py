"""The training plans a DAgger round rolls out on: every plan of the dataset it starts
from, with its scene and OC reference as the dataset keeps them
(``meta/wolfvla_episodes.parquet``, ``meta/wolfvla_references``), in a fixed order: by
family, then by the plan's first episode. A plan's place in that order is its *slot*."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from wolfvla.generate.slots import COST_RANK, Chunk


@dataclass(frozen=True)
class Plan:
    family: str
    slot: int  # the plan's index among the family's plans
    plan_id: str
    row: dict  # the plan's first episode row (scene, params, seed, expert errors, reference)

    def task(self):
        """The scene and parameters the plan was solved for."""
        from wolfvla.scene.spec import SceneSpec
        from wolfvla.scene.tasks import Task

        return Task(SceneSpec.from_dict(json.loads(self.row["scene"])), json.loads(self.row["params"]))


def dataset_plans(table: pd.DataFrame) -> list[Plan]:
    """One ``Plan`` per plan of the episodes table."""
    first = table.sort_values("episode_index").drop_duplicates("plan_id")
    plans = []
    for family, rows in first.groupby("family", sort=True):
        for slot, (_, row) in enumerate(rows.iterrows()):
            plans.append(Plan(str(family), slot, str(row["plan_id"]), row.to_dict()))
    return plans


def plan_chunks(plans: list[Plan], chunk_size: int) -> list[Chunk]:
    """The plans' slots in chunks of one family, dearest families first (as generate)."""
    rank = {f: i for i, f in enumerate(COST_RANK)}
    out = []
    for family in sorted({p.family for p in plans}, key=lambda f: (rank.get(f, len(rank)), f)):
        slots = [p.slot for p in plans if p.family == family]
        out += [Chunk(family, tuple(slots[k:k + chunk_size])) for k in range(0, len(slots), chunk_size)]
    return out


def read_plans(dataset: Path | str) -> list[Plan]:
    from wolfvla.dataset.writer import read_episodes_table

    return dataset_plans(read_episodes_table(dataset))
