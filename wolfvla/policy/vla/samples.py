"""Training samples for WOLF-VLA from a dataset and its feature cache.

A sample is one frame t of an episode: its state, the action chunk a[t : t + H] (steps
past the episode's end padded and masked, as LeRobot's ``action_is_pad``), the cached
vision features of the refresh a closed-loop run would have used at t (the latest
multiple of m, and the history frames before it, clamped to the episode's first frame),
and the instruction's token states. Everything but the vision rows sits in memory.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import torch

from wolfvla.dataset import schema
from wolfvla.dataset.writer import read_episodes_table
from wolfvla.policy.vla.cache import FeatureCache, refresh_row
from wolfvla.policy.vla.configuration_wolfvla import WolfVLAConfig
from wolfvla.policy.vla.modeling_wolfvla import LANGUAGE_MASK, LANGUAGE_STATES, NUMERIC_TAGS, VISION_FEATURES

NORMALISER_EPS = 1e-8  # LeRobot's NormalizerProcessorStep adds it to the std


def read_frames(dataset: Path | str) -> pd.DataFrame:
    files = sorted((Path(dataset) / "data").glob("chunk-*/file-*.parquet"))
    columns = [schema.STATE_KEY, schema.ACTION_KEY, "episode_index", "frame_index"]
    frames = pd.concat([pd.read_parquet(f, columns=columns) for f in files], ignore_index=True)
    return frames.sort_values(["episode_index", "frame_index"], ignore_index=True)


def select_episodes(table: pd.DataFrame, nominal_only: bool = False, plans_per_family: int | None = None,
                    seed: int = 0) -> pd.DataFrame:
    """The episodes a run trains on: all, the nominal rollouts only, or the rollouts of a
    random subset of plans per family (the data-scaling curve)."""
    if nominal_only:
        table = table[table["rollout"] == "nominal"]
    if plans_per_family is not None:
        rng = np.random.default_rng(seed)
        keep = []
        for _, plans in table.groupby("family")["plan_id"]:
            unique = sorted(set(plans))
            keep += list(rng.permutation(unique)[:plans_per_family])
        table = table[table["plan_id"].isin(keep)]
    if table.empty:
        raise ValueError("no episodes left to train on")
    return table


class CachedSamples:
    def __init__(self, dataset: Path | str, cache: FeatureCache, config: WolfVLAConfig, stats: dict | None = None,
                 episodes: pd.DataFrame | None = None, state_mode: str = "full"):
        """``stats``: the normaliser's; without them, call ``normalise`` before ``batch``
        (training computes them from ``raw_state`` and ``raw_action``)."""
        table = read_episodes_table(dataset) if episodes is None else episodes
        frames = read_frames(dataset)
        frames = frames[frames["episode_index"].isin(set(table["episode_index"]))].reset_index(drop=True)
        if frames.empty:
            raise ValueError(f"{dataset}: no frames for the selected episodes")
        self.config, self.cache = config, cache
        state = np.stack(frames[schema.STATE_KEY].to_numpy()).astype(np.float32)
        if state_mode != "full":  # what the policy will observe (the dataset keeps q, v)
            from wolfvla.robot.state import state_observation
            state = np.stack([state_observation(s[:32], s[32:], state_mode) for s in state]).astype(np.float32)
        action = np.stack(frames[schema.ACTION_KEY].to_numpy()).astype(np.float32)
        self.raw_state, self.raw_action = state, action
        if stats is not None:
            self.normalise(stats)
        self.episode = frames["episode_index"].to_numpy()
        self.frame = frames["frame_index"].to_numpy()
        first = frames.groupby("episode_index").cumcount().to_numpy() == 0
        start = np.maximum.accumulate(np.where(first, np.arange(len(frames)), 0))
        lengths = frames.groupby("episode_index")["frame_index"].transform("size").to_numpy()
        self.end = start + lengths  # one past each frame's episode's last global index
        texts = dict(zip(table["episode_index"], table["instruction"]))
        text_rows = {e: cache.text_row(t) for e, t in texts.items()}
        self.text = np.array([text_rows[e] for e in self.episode])
        self.vision_start = np.array([cache.episode_start[e] for e in self.episode])
        if config.numeric_tags:
            from wolfvla.policy.vla.modeling_wolfvla import numeric_tag_tokens
            by_episode = {e: numeric_tag_tokens([t], config.numeric_tag_frequencies)[0] for e, t in texts.items()}
            self.numeric = torch.stack([by_episode[e] for e in self.episode])
        self.episodes = int(len(table))

    def normalise(self, stats: dict) -> None:
        """Scale states and actions as the saved preprocessor will (LeRobot's mean/std)."""
        s, a = stats[schema.STATE_KEY], stats[schema.ACTION_KEY]
        self.state = torch.from_numpy((self.raw_state - s["mean"].numpy()) / (s["std"].numpy() + NORMALISER_EPS))
        self.action = torch.from_numpy((self.raw_action - a["mean"].numpy()) / (a["std"].numpy() + NORMALISER_EPS))

    def __len__(self) -> int:
        return len(self.raw_state)

    def batch(self, index: torch.Tensor) -> dict[str, torch.Tensor]:
        i = index.numpy()
        steps = i[:, None] + np.arange(self.config.chunk_size)[None]
        pad = steps >= self.end[i][:, None]
        steps = np.minimum(steps, self.end[i][:, None] - 1)
        out = {schema.STATE_KEY: self.state[i], schema.ACTION_KEY: self.action[steps],
               "action_is_pad": torch.from_numpy(pad),
               LANGUAGE_STATES: torch.from_numpy(self.cache.language_states[self.text[i]]).float(),
               LANGUAGE_MASK: torch.from_numpy(self.cache.language_mask[self.text[i]])}
        if self.config.uses_images:
            m = self.cache.refresh_every
            refresh = self.frame[i] - self.frame[i] % m
            offsets = np.array(self.config.frame_offsets)
            rows = refresh_row(self.vision_start[i][:, None], refresh[:, None] + offsets[None], m)
            flat = np.sort(np.unique(rows))  # memmap reads in file order
            block = self.cache.vision[flat]
            out[VISION_FEATURES] = torch.from_numpy(np.ascontiguousarray(block))[torch.from_numpy(
                np.searchsorted(flat, rows))].float()  # torch converts float16 ~10x faster than numpy
        if self.config.numeric_tags:
            out[NUMERIC_TAGS] = self.numeric[i]
        return out
