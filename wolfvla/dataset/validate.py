"""Checks of a generated dataset: schema, NaN, limits, episode lengths, video frames,
the OC reference of every plan.

    wolfvla validate DIR      (exit status 1 with the list of problems when invalid)
"""

from __future__ import annotations

import json
from pathlib import Path

import av
import numpy as np
import pandas as pd

from wolfvla.dataset import schema
from wolfvla.dataset.references import load_reference
from wolfvla.dataset.writer import EPISODES_TABLE, INFO

MIN_FRAMES = 10
POSITION_SLACK = 0.05  # rad beyond a joint limit counted as a violation


def _data_frames(root: Path) -> pd.DataFrame:
    files = sorted((root / "data").glob("chunk-*/file-*.parquet"))
    if not files:
        raise FileNotFoundError("no data/chunk-*/file-*.parquet")
    return pd.concat([pd.read_parquet(f) for f in files], ignore_index=True)


def _episodes_meta(root: Path) -> pd.DataFrame:
    files = sorted((root / "meta" / "episodes").glob("chunk-*/file-*.parquet"))
    if not files:
        raise FileNotFoundError("no meta/episodes/chunk-*/file-*.parquet")
    return pd.concat([pd.read_parquet(f) for f in files], ignore_index=True)


def _video_frames(path: Path) -> int:
    with av.open(str(path)) as container:
        return sum(1 for _ in container.decode(video=0))


def _reference_problems(root: Path, table: pd.DataFrame) -> list[str]:
    """Every plan's reference exists, loads, is that plan and of the episode's family."""
    if "reference" not in table.columns:
        return [f"{EPISODES_TABLE}: no reference column (the plans' OC references are not kept)"]
    problems = []
    missing = table["reference"].isna()
    if missing.any():
        problems.append(f"episodes {[int(e) for e in table.loc[missing, 'episode_index']]}: no reference")
    for (plan_id, _), rows in table[~missing].groupby(["plan_id", "reference"], sort=False):
        episodes = [int(e) for e in rows["episode_index"]]
        try:
            traj = load_reference(root, rows.iloc[0])
        except ValueError as exc:
            problems.append(f"episodes {episodes}: {exc}")
            continue
        wrong = sorted(set(rows["family"]) - {traj.family})
        if wrong:
            problems.append(f"episodes {episodes} of plan {plan_id}: family {wrong}, their reference {traj.family}")
    return problems


def validate(root: Path | str, decode_videos: bool = True) -> list[str]:
    """Every problem found (empty when the dataset is valid)."""
    from wolfvla.robot.model import RobotModel

    root = Path(root)
    problems: list[str] = []
    info_path = root / "meta" / "info.json"
    if not info_path.exists():
        return [f"{root}: not a LeRobot dataset (no meta/info.json)"]
    info = json.loads(info_path.read_text())
    if info.get("codebase_version") != "v3.0":
        problems.append(f"codebase_version {info.get('codebase_version')!r}, expected 'v3.0'")
    if info.get("fps") != schema.FPS:
        problems.append(f"fps {info.get('fps')}, expected {schema.FPS}")
    for key, expected in schema.features().items():
        got = info.get("features", {}).get(key)
        if got is None:
            problems.append(f"feature {key} missing")
            continue
        if got["dtype"] != expected["dtype"] or tuple(got["shape"]) != tuple(expected["shape"]):
            problems.append(f"feature {key}: {got['dtype']} {got['shape']}, expected "
                            f"{expected['dtype']} {expected['shape']}")
        if expected["dtype"] != "video" and list(got.get("names") or []) != list(expected["names"]):
            problems.append(f"feature {key}: names differ from the schema")
    for name in (EPISODES_TABLE, INFO):
        if not (root / name).exists():
            problems.append(f"{name} missing")
    try:
        frames = _data_frames(root)
        episodes = _episodes_meta(root)
    except FileNotFoundError as exc:
        return problems + [str(exc)]

    state = np.stack(frames[schema.STATE_KEY].to_numpy())
    action = np.stack(frames[schema.ACTION_KEY].to_numpy())
    if state.shape[1:] != (len(schema.STATE_NAMES),) or action.shape[1:] != (len(schema.ACTION_NAMES),):
        problems.append(f"state/action arrays are {state.shape}/{action.shape}")
        return problems
    for name, values in (("observation.state", state), ("action", action)):
        bad = ~np.isfinite(values)
        if bad.any():
            rows = np.unique(np.nonzero(bad)[0])
            problems.append(f"{name}: {bad.sum()} NaN/inf values in {len(rows)} frames (first frame {rows[0]})")
    robot = RobotModel.load()
    joints = state[:, 7:32]
    low = joints < robot.lower_position_limit - POSITION_SLACK
    high = joints > robot.upper_position_limit + POSITION_SLACK
    if low.any() or high.any():
        problems.append(f"joint positions outside their limits in {int((low | high).any(axis=1).sum())} frames")
    quat_norm = np.linalg.norm(state[:, 3:7], axis=1)
    if np.any(np.abs(quat_norm - 1) > 1e-3):
        problems.append("base quaternions not unit length")
    # a delta target larger than the joint's whole range cannot come from a servo target in range
    bound = robot.upper_position_limit - robot.lower_position_limit
    if np.any(np.abs(action) > bound):
        problems.append(f"actions beyond the joint ranges in {int((np.abs(action) > bound).any(axis=1).sum())} frames")

    lengths = frames.groupby("episode_index").size()
    if list(lengths.index) != list(range(len(lengths))):
        problems.append("episode indices are not 0..N-1")
    if info.get("total_episodes") != len(lengths) or info.get("total_frames") != len(frames):
        problems.append(f"info.json counts ({info.get('total_episodes')} episodes, {info.get('total_frames')} "
                        f"frames) differ from the data ({len(lengths)}, {len(frames)})")
    short = lengths[lengths < MIN_FRAMES]
    if len(short):
        problems.append(f"episodes shorter than {MIN_FRAMES} frames: {list(short.index)}")
    for ep, group in frames.groupby("episode_index"):
        if not np.array_equal(group["frame_index"].to_numpy(), np.arange(len(group))):
            problems.append(f"episode {ep}: frame_index not 0..{len(group) - 1}")
    if (root / EPISODES_TABLE).exists():
        table = pd.read_parquet(root / EPISODES_TABLE)
        if len(table) != len(lengths):
            problems.append(f"{EPISODES_TABLE}: {len(table)} rows for {len(lengths)} episodes")
        else:
            wrong = table.index[table["frames"].to_numpy() != lengths.to_numpy()]
            if len(wrong):
                problems.append(f"{EPISODES_TABLE}: frame counts differ for episodes {list(wrong)}")
        keys = table["plan_id"].astype(str) + "/" + table["rollout_index"].astype(str)
        if keys.duplicated().any():
            problems.append(f"duplicated episodes: {list(keys[keys.duplicated()])}")
        problems += _reference_problems(root, table)

    # videos: every episode's span has as many frames as its data rows
    prefix = f"videos/{schema.IMAGE_KEY}"
    fps = info.get("fps", schema.FPS)
    per_file: dict[tuple[int, int], int] = {}
    for _, row in episodes.iterrows():
        ep = int(row["episode_index"])
        span = (row[f"{prefix}/to_timestamp"] - row[f"{prefix}/from_timestamp"]) * fps
        if ep in lengths.index and abs(span - lengths[ep]) > 0.5:
            problems.append(f"episode {ep}: video span {span:.1f} frames, data {lengths[ep]} rows")
        key = (int(row[f"{prefix}/chunk_index"]), int(row[f"{prefix}/file_index"]))
        per_file[key] = per_file.get(key, 0) + int(lengths.get(ep, 0))
    if decode_videos:
        template = info["video_path"]
        for (chunk, file), rows in sorted(per_file.items()):
            path = root / template.format(video_key=schema.IMAGE_KEY, chunk_index=chunk, file_index=file)
            if not path.exists():
                problems.append(f"video {path.relative_to(root)} missing")
                continue
            count = _video_frames(path)
            if count != rows:
                problems.append(f"video {path.relative_to(root)}: {count} frames for {rows} data rows")
    return problems
