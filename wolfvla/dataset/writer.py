"""Assemble staged episodes into a LeRobot v3.0 dataset, plus wolfvla's own tables.

Written to ``<root>.assembling`` and renamed to ``root`` only when complete, so a
killed assembly never leaves a dataset that looks finished; an existing ``root`` is
replaced only when asked (``finish(overwrite=True)``). Besides LeRobot's files,
``meta/`` holds:

* ``wolfvla_episodes.parquet``: one row per episode (family, target type and colour,
  placement, distractors, horizon, stair rise or squat height, seed, OC solve
  statistics, expert tracking error, nominal/perturbed and noise level, plan id,
  instruction, ``reference``: the path of its plan's OC reference relative to the
  dataset root);
* ``wolfvla_references/<plan_id>.npz`` + ``.json``: the OC reference of every plan, in
  ``Trajectory.save``'s format: arrays t, q, v, tau, K (T, 25, 62) feedback gains,
  contacts (the contact schedule), feet_ref, com_ref, forces; the JSON holds params,
  seed, terrain, footsteps, solver log, cost terms and feasibility report. One per
  plan, shared by its nominal and perturbed episodes (``wolfvla.dataset.references``
  loads them);
* ``wolfvla_statistics.md``: the paper-style statistics table;
* ``wolfvla_info.json``: the generation config, the true control period, counts.
"""

from __future__ import annotations

import json
import os
import shutil
from collections.abc import Iterable
from pathlib import Path

import numpy as np
import pandas as pd
from tqdm import tqdm

from wolfvla.dataset import schema
from wolfvla.dataset.references import copy_reference
from wolfvla.dataset.stats import statistics_markdown

ENCODER_QUEUE = 4096  # frames (2 minutes of episode; at most 0.6 GB)
EPISODES_TABLE = "meta/wolfvla_episodes.parquet"
STATISTICS = "meta/wolfvla_statistics.md"
INFO = "meta/wolfvla_info.json"


class DatasetAssembler:
    """Appends episodes to a LeRobot dataset under ``<root>.assembling``; ``finish``
    writes wolfvla's tables and renames it to ``root``.

    ``add`` takes arrays (state (T, 63), action (T, 25), images (T, 224, 224, 3) uint8),
    one row of the episodes table (with ``instruction`` and ``plan_id``) and the saved
    trajectory the episode executed (copied in as the plan's reference).
    """

    def __init__(self, root: Path, repo_id: str):
        os.environ.setdefault("HF_HUB_OFFLINE", "1")
        import av
        import datasets
        from lerobot.datasets.lerobot_dataset import LeRobotDataset

        datasets.disable_progress_bars()  # one bar per episode otherwise
        av.logging.set_level(av.logging.ERROR)

        self.root = Path(root)
        self.building = self.root.with_name(self.root.name + ".assembling")
        if self.building.exists():  # left by a killed run: rebuilt from the staged episodes
            shutil.rmtree(self.building)
        # streaming encoding is 2x faster, but LeRobot's encoder drops frames when its queue
        # fills (live-capture semantics): a queue longer than any episode never fills
        self.dataset = LeRobotDataset.create(repo_id, schema.FPS, schema.features(), root=self.building,
                                             robot_type=schema.ROBOT_TYPE, use_videos=True,
                                             streaming_encoding=True, encoder_queue_maxsize=ENCODER_QUEUE)
        self.rows: list[dict] = []

    def add(self, arrays: dict, meta: dict, reference: Path | str | None = None) -> None:
        if len(arrays["state"]) > ENCODER_QUEUE:
            raise ValueError(f"episode of {len(arrays['state'])} frames is longer than the encoder queue")
        state = arrays["state"].astype(np.float32)
        action = arrays["action"].astype(np.float32)
        for k in range(len(state)):
            self.dataset.add_frame({schema.STATE_KEY: state[k], schema.ACTION_KEY: action[k],
                                    schema.IMAGE_KEY: arrays["images"][k], "task": meta["instruction"]})
        self.dataset.save_episode()
        row = {"episode_index": len(self.rows), **meta}
        if reference is not None:
            row["reference"] = copy_reference(reference, self.building, meta["plan_id"])
        self.rows.append(row)

    def finish(self, info: dict, overwrite: bool = False) -> pd.DataFrame:
        """Write the tables and move the dataset into place. An existing ``root`` is
        replaced only with ``overwrite``; otherwise FileExistsError, raised before
        anything is touched (``finish`` can be called again)."""
        refuse_existing(self.root, self.building, overwrite)
        self.dataset.finalize()
        table = pd.DataFrame(self.rows)
        write_tables_and_move(self.building, self.root, table, info)
        return table


def refuse_existing(root: Path, building: Path, overwrite: bool) -> None:
    """FileExistsError, before anything is touched, when ``root`` exists and may not be replaced."""
    if root.exists() and not overwrite:
        raise FileExistsError(f"{root} exists; nothing replaced (the episodes stay in "
                              f"{building}, unfinished; finish(overwrite=True) replaces it)")


def write_tables_and_move(building: Path, root: Path, table: pd.DataFrame, info: dict) -> None:
    """wolfvla's tables (episodes, statistics, info) into the LeRobot dataset being built
    at ``building``, then ``building`` renamed to ``root`` (replacing what is there)."""
    table.to_parquet(building / EPISODES_TABLE, index=False)
    (building / STATISTICS).write_text(statistics_markdown(table) + "\n")
    (building / INFO).write_text(json.dumps(info, indent=1, default=str))
    if root.is_dir() and not root.is_symlink():
        shutil.rmtree(root)
    elif root.exists() or root.is_symlink():
        root.unlink()
    building.rename(root)


def write_dataset(root: Path, repo_id: str, episodes: Iterable[tuple], total: int, info: dict,
                  overwrite: bool = False) -> pd.DataFrame:
    """All episodes at once (see ``DatasetAssembler``): each (arrays, meta) or
    (arrays, meta, reference trajectory path)."""
    assembler = DatasetAssembler(root, repo_id)
    for episode in tqdm(episodes, total=total, desc="writing LeRobot dataset", unit="episode", leave=False):
        assembler.add(*episode)
    return assembler.finish(info, overwrite=overwrite)


def read_episodes_table(root: Path) -> pd.DataFrame:
    return pd.read_parquet(Path(root) / EPISODES_TABLE)
