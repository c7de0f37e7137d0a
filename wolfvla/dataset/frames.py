"""Reading an episode's ego frames back from the dataset's videos (LeRobot v3.0 layout).

LeRobot v3 concatenates episodes in shared mp4 files; ``meta/episodes`` gives each
episode's file and its [from, to) timestamps there. Frames are decoded with PyAV from
the keyframe before the episode's start, and numbered by their presentation time.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Iterator

import av
import numpy as np
import pandas as pd

from wolfvla.dataset import schema


def episode_videos(root: Path | str) -> pd.DataFrame:
    """One row per episode: episode_index, length, video path, from_timestamp."""
    root = Path(root)
    info = json.loads((root / "meta" / "info.json").read_text())
    files = sorted((root / "meta" / "episodes").glob("chunk-*/file-*.parquet"))
    if not files:
        raise FileNotFoundError(f"{root}: no meta/episodes/chunk-*/file-*.parquet")
    meta = pd.concat([pd.read_parquet(f) for f in files], ignore_index=True)
    prefix = f"videos/{schema.IMAGE_KEY}"
    paths = [root / info["video_path"].format(video_key=schema.IMAGE_KEY, chunk_index=int(c), file_index=int(f))
             for c, f in zip(meta[f"{prefix}/chunk_index"], meta[f"{prefix}/file_index"])]
    return pd.DataFrame({"episode_index": meta["episode_index"].astype(int), "length": meta["length"].astype(int),
                         "video": [str(p) for p in paths], "from_timestamp": meta[f"{prefix}/from_timestamp"],
                         "fps": int(info["fps"])})


def decode_episode(video: Path | str, from_timestamp: float, length: int, fps: int,
                   wanted: set[int] | None = None) -> Iterator[tuple[int, np.ndarray]]:
    """(frame_index, RGB uint8 H x W x 3) of one episode's frames (only ``wanted`` ones if given)."""
    first = round(from_timestamp * fps)
    with av.open(str(video)) as container:
        stream = container.streams.video[0]
        container.seek(max(int(from_timestamp / stream.time_base) - 1, 0), stream=stream, backward=True,
                       any_frame=False)
        for frame in container.decode(stream):
            index = round(frame.time * fps) - first
            if index < 0:
                continue
            if index >= length:
                break
            if wanted is None or index in wanted:
                yield index, frame.to_ndarray(format="rgb24")
