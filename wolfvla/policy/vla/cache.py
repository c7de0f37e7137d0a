"""Encode once: the frozen encoders' outputs for a dataset, cached on disk.

E_vis and E_lang are frozen, so their features for a dataset never change; training
reads them from here instead of decoding videos and running EfficientNet every step.
Vision features are kept for the frames a closed-loop refresh sees (every
``refresh_every``-th frame of an episode, which is also where the frame history falls),
language token states once per distinct instruction. The cache is keyed on what each part depends on: the vision part on the
videos and episode layout, E_vis and m; the language part on the instructions and E_lang.
Change any of them and that part is built anew. It is written
into a ``.partial`` folder and renamed when complete, so a killed build leaves no cache
that looks finished.

A new dataset that shares episodes with one already cached (a DAgger round's: the old
episodes plus the new; a DART dataset grown from a smaller one) encodes only its new
episodes: each episode is known by a digest of what its frames are a function of (its
recorded states and actions and the video format, ``episode_digests``), and the rows of
an episode another cache of the same encoder and period already holds are copied from it.
"""

from __future__ import annotations

import hashlib
import json
import multiprocessing
import os
import shutil
from dataclasses import dataclass
from pathlib import Path

import numpy as np

DEFAULT_DIR = Path("data/cache/vla_features")
VERSION = "1"
VISION_FILE, INDEX_FILE, LANGUAGE_FILE, MANIFEST = "vision.npy", "index.npz", "language.npz", "manifest.json"


def frames_fingerprint(root: Path | str) -> str:
    """Digest of what the vision part depends on: the dataset's layout (info, per-episode
    metadata) and its video files' names and sizes."""
    root = Path(root)
    h = hashlib.sha256()
    for path in [root / "meta" / "info.json", *sorted((root / "meta" / "episodes").rglob("*.parquet"))]:
        h.update(str(path.relative_to(root)).encode())
        h.update(path.read_bytes())
    for path in sorted((root / "videos").rglob("*")):
        if path.is_file():
            h.update(f"{path.relative_to(root)}:{path.stat().st_size}".encode())
    return h.hexdigest()[:16]


def episode_digests(root: Path | str) -> dict[int, str]:
    """episode_index -> digest of the episode's recorded states and actions, in frame order,
    and the dataset's video format. Rendering is a function of the rollout, and merging
    datasets copies videos without re-encoding, so an episode keeps its digest, and its
    cached features, in every dataset that holds it."""
    import pandas as pd

    from wolfvla.dataset import schema

    root = Path(root)
    info = json.loads((root / "meta" / "info.json").read_text())
    video = json.dumps(info["features"][schema.IMAGE_KEY], sort_keys=True).encode()
    columns = ["episode_index", "frame_index", schema.STATE_KEY, schema.ACTION_KEY]
    table = pd.concat([pd.read_parquet(f, columns=columns) for f in sorted((root / "data").rglob("*.parquet"))],
                      ignore_index=True).sort_values(["episode_index", "frame_index"])
    digests = {}
    for episode, part in table.groupby("episode_index", sort=True):
        h = hashlib.sha256(video)
        for key in (schema.STATE_KEY, schema.ACTION_KEY):
            h.update(np.stack(part[key].to_numpy()).astype(np.float32).tobytes())
        digests[int(episode)] = h.hexdigest()[:24]
    return digests


def _donors(final: Path) -> list[tuple[Path, dict[str, int]]]:
    """Finished vision caches beside ``final`` of the same encoder and period, as
    (folder, episode digest -> its first row there). A cache that predates the digests
    donates when the dataset it was built from is still where its manifest says, unchanged."""
    suffix = final.name.partition("-vision-")[2]
    donors = []
    for folder in sorted(final.parent.glob(f"*-vision-{suffix}")):
        if folder == final or not (folder / MANIFEST).exists():
            continue
        index = np.load(folder / INDEX_FILE)
        if "digests" in index:
            digests = dict(zip(index["episodes"].tolist(), index["digests"].tolist()))
        else:
            source = Path(json.loads((folder / MANIFEST).read_text())["dataset"])
            if not (source / "meta" / "info.json").exists() or frames_fingerprint(source) != folder.name.split("-")[0]:
                continue
            digests = episode_digests(source)
        starts = dict(zip(index["episodes"].tolist(), index["starts"].tolist()))
        donors.append((folder, {d: starts[e] for e, d in digests.items() if e in starts}))
    return donors


def dataset_instructions(root: Path | str) -> list[str]:
    from wolfvla.dataset.writer import read_episodes_table

    return sorted(set(read_episodes_table(root)["instruction"]))


def vision_key(root: Path | str, refresh_every: int) -> str:
    from wolfvla.policy.vla.vision import vision_fingerprint

    return f"{frames_fingerprint(root)}-vision-{vision_fingerprint()[:8]}-m{refresh_every}-{VERSION}"


def language_key(texts: list[str]) -> str:
    from wolfvla.policy.vla.language import language_fingerprint

    digest = hashlib.sha256("\n".join(texts).encode()).hexdigest()[:16]
    return f"{digest}-language-{language_fingerprint()[:8]}-{VERSION}"


def refresh_row(episode_start, frame, refresh_every: int):
    """Vision row of the latest refresh at or before ``frame`` (frame < 0 reads the
    episode's first); scalars or numpy arrays."""
    return episode_start + np.maximum(frame, 0) // refresh_every


@dataclass
class FeatureCache:
    """A built cache: vision rows per episode's refresh frames, language per instruction."""

    path: Path  # the vision part's folder
    vision: np.ndarray  # [rows, 1280, 7, 7] float16 (memory-mapped)
    episode_start: dict[int, int]  # episode_index -> its first vision row
    refresh_every: int
    language_states: np.ndarray  # [texts, L, 384] float16
    language_mask: np.ndarray  # [texts, L] bool
    texts: list[str]

    def vision_row(self, episode: int, frame: int) -> int:
        return int(refresh_row(self.episode_start[episode], frame, self.refresh_every))

    def text_row(self, text: str) -> int:
        return self.texts.index(text)

    @classmethod
    def open(cls, vision: Path | str, language: Path | str) -> "FeatureCache":
        vision, language = Path(vision), Path(language)
        manifest = json.loads((vision / MANIFEST).read_text())
        index = np.load(vision / INDEX_FILE)
        text = np.load(language)
        return cls(vision, np.load(vision / VISION_FILE, mmap_mode="r"),
                   dict(zip(index["episodes"].tolist(), index["starts"].tolist())), manifest["refresh_every"],
                   text["states"], text["mask"], text["texts"].tolist())


def _encode_episodes(job):
    """Worker: encode the refresh frames of some episodes into the shared memmap."""
    import torch

    from wolfvla.dataset.frames import decode_episode
    from wolfvla.policy.vla.vision import load_efficientnet_lite0

    vision_path, episodes, refresh_every, batch = job
    torch.set_num_threads(1)
    net = load_efficientnet_lite0(frozen=True)
    out = np.load(vision_path, mmap_mode="r+")
    done = 0
    for video, from_ts, length, fps, start in episodes:
        wanted = set(range(0, length, refresh_every))
        frames = [img for _, img in decode_episode(video, from_ts, length, fps, wanted)]
        if len(frames) != len(wanted):
            raise RuntimeError(f"{video}: decoded {len(frames)} of {len(wanted)} frames at {from_ts:.3f} s")
        for i in range(0, len(frames), batch):
            x = torch.from_numpy(np.stack(frames[i:i + batch])).permute(0, 3, 1, 2).float() / 255.0
            with torch.no_grad():
                out[start + i:start + i + len(x)] = net.forward_features(x).numpy().astype(np.float16)
        done += 1
    out.flush()
    return done


def build_feature_cache(dataset: Path | str, refresh_every: int = 3, cache_dir: Path | str = DEFAULT_DIR,
                        workers: int = 2, progress: bool = True, batch: int = 3,
                        texts: list[str] | None = None) -> FeatureCache:
    """The dataset's cache, built (vision in ``workers`` processes, with a progress bar)
    unless it exists. Vision and language are kept apart: either encoder's change
    rebuilds only its own part. ``texts``: the instructions to encode (default: the
    dataset's own; a language ablation trains on altered ones)."""
    dataset, cache_dir = Path(dataset), Path(cache_dir)
    vision = cache_dir / vision_key(dataset, refresh_every)
    if not (vision / MANIFEST).exists():
        _build_vision(dataset, vision, refresh_every, workers, progress, batch)
    texts = dataset_instructions(dataset) if texts is None else sorted(set(texts))
    language = cache_dir / f"{language_key(texts)}.{LANGUAGE_FILE}"
    if not language.exists():
        _build_language(texts, language)
    return FeatureCache.open(vision, language)


def run_encoding_jobs(worker, jobs: list, episodes: int, desc: str, workers: int, progress: bool) -> None:
    """Run E_vis ``jobs`` (each returns how many episodes it encoded) in ``workers`` spawned
    processes, or here, with a progress bar counting episodes."""
    from tqdm import tqdm

    bar = tqdm(total=episodes, desc=desc, unit="episode", disable=not progress)
    if workers > 1:
        with multiprocessing.get_context("spawn").Pool(workers) as pool:
            for done in pool.imap_unordered(worker, jobs):
                bar.update(done)
    else:
        for job in jobs:
            bar.update(worker(job))
    bar.close()


def _build_vision(dataset: Path, final: Path, refresh_every: int, workers: int, progress: bool, batch: int) -> None:
    import torch

    from wolfvla.dataset.frames import episode_videos
    from wolfvla.policy.vla.vision import load_efficientnet_lite0

    partial = final.with_name(final.name + ".partial")
    shutil.rmtree(partial, ignore_errors=True)
    partial.mkdir(parents=True)
    videos = episode_videos(dataset).sort_values("episode_index")
    digests = episode_digests(dataset)
    rows = [-(-n // refresh_every) for n in videos["length"]]
    starts = np.concatenate([[0], np.cumsum(rows)[:-1]]).astype(np.int64)
    with torch.no_grad():
        cell = load_efficientnet_lite0(frozen=True).forward_features(torch.zeros(1, 3, 224, 224)).shape[1:]
    out = np.lib.format.open_memmap(partial / VISION_FILE, mode="w+", dtype=np.float16,
                                    shape=(int(sum(rows)), *cell))
    donated = _copy_from_donors(out, final, [(digests[int(e)], int(s), n) for e, s, n in
                                              zip(videos["episode_index"], starts, rows)])
    out.flush()
    del out
    episodes = [(r.video, float(r.from_timestamp), int(r.length), int(r.fps), int(s))
                for r, s in zip(videos.itertuples(), starts) if int(s) not in donated]
    jobs = [(str(partial / VISION_FILE), episodes[i:i + 4], refresh_every, batch) for i in range(0, len(episodes), 4)]
    run_encoding_jobs(_encode_episodes, jobs, len(episodes), "encoding frames (E_vis)", workers, progress)
    np.savez(partial / INDEX_FILE, episodes=videos["episode_index"].to_numpy(), starts=starts,
             digests=np.array([digests[int(e)] for e in videos["episode_index"]]))
    (partial / MANIFEST).write_text(json.dumps({"dataset": str(dataset), "key": final.name,
                                                "refresh_every": refresh_every, "rows": int(sum(rows)),
                                                "episodes_reused": len(donated),
                                                "episodes_encoded": len(episodes)}, indent=1))
    shutil.rmtree(final, ignore_errors=True)
    partial.rename(final)


def _copy_from_donors(out: np.ndarray, final: Path, wanted: list[tuple[str, int, int]]) -> set[int]:
    """Copy into ``out`` the rows of every (digest, first row, rows) another cache holds;
    returns the first rows filled."""
    filled = set()
    for folder, starts in _donors(final):
        vision = np.load(folder / VISION_FILE, mmap_mode="r")
        for digest, start, n in wanted:
            if start not in filled and digest in starts:
                out[start:start + n] = vision[starts[digest]:starts[digest] + n]
                filled.add(start)
    return filled


def _build_language(texts: list[str], path: Path) -> None:
    """Token states of every distinct instruction, padded to the longest."""
    import torch

    from wolfvla.policy.vla.language import load_language_encoder

    encoder = load_language_encoder()
    states, masks = [], []
    for i in range(0, len(texts), 32):
        with torch.no_grad():
            s, m = encoder(texts[i:i + 32])
        states.append(s.float().numpy())
        masks.append(m.numpy())
    length = max(s.shape[1] for s in states)
    states = np.concatenate([np.pad(s, [(0, 0), (0, length - s.shape[1]), (0, 0)]) for s in states])
    masks = np.concatenate([np.pad(m, [(0, 0), (0, length - m.shape[1])]) for m in masks]).astype(bool)
    # each process its own temporary name: two runs encoding the same texts at once must
    # not rename each other's file away
    partial = path.with_name(f"{path.name}.{os.getpid()}.partial.npz")
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savez(partial, states=states.astype(np.float16), mask=masks, texts=np.array(texts))
    partial.rename(path)
