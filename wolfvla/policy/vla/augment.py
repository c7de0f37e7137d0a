"""Vision augmentation for the fast head: features of shifted, cropped and colour-jittered
refresh frames, a few variants per frame, encoded once into the cache.

Each training episode has its own scene, so a head given clean frames can learn to know
the episode by its pixels. Drawing, per sample, one of a few perturbed views of its frame
(the clean one among them) keeps what the image says about the task (where the target
is, how near it looms) and blurs what merely identifies the scene. Only the pooled cells
are kept (1280 values a frame, 2.5 kB): they are what the fast head reads, where a
7 x 7 x 1280 half-float map would be 125 kB a frame.

The variants are seeded by (row, variant), so the same cache comes out of every build.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np

VERSION = "aug1"  # bump when the perturbations change
MAX_SHIFT = 0.08  # of the image side, each way
SCALE = (0.85, 1.0)  # crop side over the image side
BRIGHTNESS, CONTRAST, SATURATION = 0.25, 0.25, 0.25


def augment_frame(image: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """An HxWx3 uint8 frame cropped (scale, shift), resized back, colour-jittered."""
    h, w, _ = image.shape
    side = rng.uniform(*SCALE)
    ch, cw = int(round(h * side)), int(round(w * side))
    y = int(np.clip((h - ch) / 2 + rng.uniform(-MAX_SHIFT, MAX_SHIFT) * h, 0, h - ch))
    x = int(np.clip((w - cw) / 2 + rng.uniform(-MAX_SHIFT, MAX_SHIFT) * w, 0, w - cw))
    crop = image[y:y + ch, x:x + cw].astype(np.float32)
    rows = np.minimum((np.arange(h) * ch / h).astype(int), ch - 1)  # nearest-neighbour resize
    cols = np.minimum((np.arange(w) * cw / w).astype(int), cw - 1)
    out = crop[rows][:, cols]
    out = out * rng.uniform(1 - BRIGHTNESS, 1 + BRIGHTNESS)
    mean = out.mean()
    out = (out - mean) * rng.uniform(1 - CONTRAST, 1 + CONTRAST) + mean
    grey = out.mean(axis=-1, keepdims=True)
    out = (out - grey) * rng.uniform(1 - SATURATION, 1 + SATURATION) + grey
    return np.clip(out, 0, 255).astype(np.uint8)


def augmented_key(vision_key: str, variants: int) -> str:
    return f"{vision_key}-{VERSION}-x{variants}"


def _encode_augmented(job):
    """Worker: pooled features of every variant of some episodes' refresh frames."""
    import torch

    from wolfvla.dataset.frames import decode_episode
    from wolfvla.policy.vla.vision import load_efficientnet_lite0

    path, episodes, refresh_every, variants = job
    torch.set_num_threads(1)
    net = load_efficientnet_lite0(frozen=True)
    out = np.load(path, mmap_mode="r+")
    for video, from_ts, length, fps, start in episodes:
        frames = [img for _, img in decode_episode(video, from_ts, length, fps, set(range(0, length, refresh_every)))]
        for i, frame in enumerate(frames):
            views = [augment_frame(frame, np.random.default_rng([start + i, v])) for v in range(variants)]
            x = torch.from_numpy(np.stack(views)).permute(0, 3, 1, 2).float() / 255.0
            with torch.no_grad():
                out[start + i] = net.forward_features(x).mean(dim=(-2, -1)).numpy().astype(np.float16)
    out.flush()
    return len(episodes)


def build_augmented_features(dataset: Path | str, vision_folder: Path | str, variants: int, refresh_every: int,
                             workers: int = 2, progress: bool = True) -> np.ndarray:
    """[rows, variants, 1280] float16 beside the vision cache at ``vision_folder`` (its
    rows, its episode order), built once into a ``.partial`` folder and renamed."""
    from wolfvla.dataset.frames import episode_videos
    from wolfvla.policy.vla.cache import run_encoding_jobs

    vision_folder = Path(vision_folder)
    final = vision_folder.with_name(augmented_key(vision_folder.name, variants))
    if not (final / "manifest.json").exists():
        index = np.load(vision_folder / "index.npz")
        starts = dict(zip(index["episodes"].tolist(), index["starts"].tolist()))
        rows = json.loads((vision_folder / "manifest.json").read_text())["rows"]
        partial = final.with_name(final.name + ".partial")
        shutil.rmtree(partial, ignore_errors=True)
        partial.mkdir(parents=True)
        np.lib.format.open_memmap(partial / "features.npy", mode="w+", dtype=np.float16, shape=(rows, variants, 1280))
        videos = episode_videos(dataset).sort_values("episode_index")
        episodes = [(r.video, float(r.from_timestamp), int(r.length), int(r.fps), int(starts[r.episode_index]))
                    for r in videos.itertuples()]
        jobs = [(str(partial / "features.npy"), episodes[i:i + 4], refresh_every, variants)
                for i in range(0, len(episodes), 4)]
        run_encoding_jobs(_encode_augmented, jobs, len(episodes), f"encoding {variants} augmented views (E_vis)",
                          workers, progress)
        (partial / "manifest.json").write_text(json.dumps({"variants": variants, "rows": rows, "version": VERSION}))
        shutil.rmtree(final, ignore_errors=True)
        partial.rename(final)
    return np.load(final / "features.npy", mmap_mode="r")
