"""Figures drawn from a generated dataset: ego frames decoded from its videos, third-person
views re-rendered from its recorded states in the episode's scene."""

from __future__ import annotations

import json
import os
from pathlib import Path

import mujoco
import numpy as np
import pandas as pd

from wolfvla.dataset import schema
from wolfvla.dataset.writer import EPISODES_TABLE
from wolfvla.reports.figures import snapshot_grid
from wolfvla.robot.state import pinocchio_to_mujoco
from wolfvla.scene.mjcf import build_robot
from wolfvla.scene.spec import SceneSpec
from wolfvla.sim.render import ChaseCamera


def snapshot_rows(root: Path, per_family: int = 1) -> list[dict]:
    os.environ.setdefault("HF_HUB_OFFLINE", "1")
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    root = Path(root)
    table = pd.read_parquet(root / EPISODES_TABLE)
    dataset = LeRobotDataset("wolfvla/dataset", root=root)  # the repo id is not used for a local root
    starts = np.r_[0, np.cumsum(table["frames"].to_numpy())]
    rows = []
    for _, episodes in table.groupby("family", sort=False):
        for _, row in episodes.head(per_family).iterrows():
            first = int(starts[row["episode_index"]])
            picks = [first, first + row["frames"] // 2, first + row["frames"] - 1]
            ego = [(dataset[i][schema.IMAGE_KEY].permute(1, 2, 0).numpy() * 255).astype(np.uint8) for i in picks]
            scene = SceneSpec.from_dict(json.loads(row["scene"]))
            robot = build_robot(scene)
            data = mujoco.MjData(robot.mj_model)
            state = dataset[picks[1]][schema.STATE_KEY].numpy().astype(float)
            pinocchio_to_mujoco(robot, state[:32], state[32:], data.qpos, data.qvel)
            mujoco.mj_forward(robot.mj_model, data)
            chase = ChaseCamera(robot.mj_model, distance=4.5).render(data)
            label = f"{row['family']} ({row['rollout']})\n{row['target_colour']} {row['target_type']}"
            rows.append({"label": label, "ego": ego, "chase": chase,
                         "ego_titles": ["ego, start", "ego, middle", "ego, end"]})
    return rows


SNAPSHOTS = "fig1_snapshots.png"  # the figure's name, in a paper's folder and in the dataset's records


def dataset_snapshots(root: Path, path: Path) -> Path:
    return snapshot_grid(snapshot_rows(root), path,
                         "WOLF-VLA episodes: ego frames from the dataset, third person re-rendered from its states")
