"""One dataset from two: every episode of the first, then every episode of the second
(a DAgger round's dataset: the dataset it started from plus the round's episodes).

LeRobot's own ``aggregate_datasets`` copies the frames and the videos (files copied,
never re-encoded: the old episodes' frames stay the bytes they were), renumbers the
episodes and merges the tasks and statistics; wolfvla's tables follow: the episodes
tables concatenated with the second's episode indices shifted, every plan's OC
reference copied, the statistics table made anew. Built under ``<out>.assembling`` and
renamed into place when complete, as ``DatasetAssembler`` does.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pandas as pd

from wolfvla.dataset.references import copy_reference, reference_path
from wolfvla.dataset.writer import read_episodes_table, refuse_existing, write_tables_and_move


def merged_table(first: pd.DataFrame, second: pd.DataFrame) -> pd.DataFrame:
    """The episodes table of the merged dataset (the second's indices after the first's)."""
    second = second.assign(episode_index=second["episode_index"] + len(first))
    return pd.concat([first, second], ignore_index=True)


def merge_datasets(first: Path | str, second: Path | str, out: Path | str, repo_id: str, info: dict,
                   table: pd.DataFrame | None = None, overwrite: bool = False) -> pd.DataFrame:
    """Write ``out``: ``first``'s episodes then ``second``'s, with ``info`` as its
    ``wolfvla_info.json``; ``table``: its episodes table when the caller has extended
    ``merged_table``'s (same rows, in order). Returns the episodes table."""
    os.environ.setdefault("HF_HUB_OFFLINE", "1")
    import datasets
    from lerobot.datasets.aggregate import aggregate_datasets

    first, second, out = Path(first), Path(second), Path(out)
    building = out.with_name(out.name + ".assembling")
    refuse_existing(out, building, overwrite)
    if building.exists():  # left by a killed merge
        shutil.rmtree(building)
    datasets.disable_progress_bars()
    aggregate_datasets([repo_id, f"{repo_id}-part"], repo_id, roots=[first, second], aggr_root=building,
                       concatenate_videos=False)
    tables = [read_episodes_table(first), read_episodes_table(second)]
    if table is None:
        table = merged_table(*tables)
    if len(table) != sum(len(t) for t in tables):
        raise ValueError(f"the merged episodes table has {len(table)} rows for {sum(len(t) for t in tables)} episodes")
    for root, part in zip((first, second), tables):
        for _, row in part.drop_duplicates("plan_id").iterrows():
            copy_reference(reference_path(root, row), building, str(row["plan_id"]))
    write_tables_and_move(building, out, table, info)
    return table
