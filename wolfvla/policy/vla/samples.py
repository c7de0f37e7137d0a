"""Training samples for WOLF-VLA from a dataset and its feature cache.

A sample is one frame t of an episode: its state, the action chunk a[t : t + H] (steps
past the episode's end padded and masked, as LeRobot's ``action_is_pad``), the cached
vision features of the refresh a closed-loop run would have used at t (the latest
multiple of m, and the history frames before it, clamped to the episode's first frame),
and the instruction's token states. Everything but the DiT's vision rows sits in memory
(the fast head reads each refresh frame's cells mean-pooled, 1280 values, held in RAM).

With ``instruction_resampling`` each sample reads a random phrasing of its own plan's
task (``plan_phrasings``), drawn with torch's generator so that a resumed run draws as
an uninterrupted one would.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import torch

from wolfvla.dataset import schema
from wolfvla.dataset.writer import read_episodes_table
from wolfvla.policy.vla.cache import FeatureCache, refresh_row
from wolfvla.policy.vla.configuration_wolfvla import ENCODED_STATES, WolfVLAConfig
from wolfvla.policy.vla.modeling_wolfvla import (BASE_HEIGHT, CLOCK, CLOCK_SCALE_S, CLONE_FEATURES, LANGUAGE_MASK,
                                                 LANGUAGE_STATES, LOWEST_HEIGHT, NUMERIC_TAGS, TASK_ESTIMATE,
                                                 VISION_FEATURES)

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


def plan_phrasings(table: pd.DataFrame, count: int, transform=None) -> dict[int, list[str]]:
    """episode_index -> the distinct phrasings of its plan's task: the episode's own
    instruction first, then ``instruct`` (training templates, training paraphrases) with
    seeds 0..count-1, all filled with the plan's own numbers; ``transform`` maps each text
    as the run trains on it (tags stripped, emptied)."""
    import json

    from wolfvla.instructions import instruct
    from wolfvla.scene.spec import SceneSpec
    from wolfvla.scene.tasks import Task

    transform = transform or (lambda text: text)
    by_plan: dict[str, list[str]] = {}
    out = {}
    for row in table.itertuples():
        if row.plan_id not in by_plan:
            task = Task(SceneSpec.from_dict(json.loads(row.scene)), json.loads(row.params))
            by_plan[row.plan_id] = [instruct(task, seed)["instruction"] for seed in range(count)]
        texts = [transform(t) for t in [row.instruction, *by_plan[row.plan_id]]]
        out[int(row.episode_index)] = list(dict.fromkeys(texts))
    return out


def pooled_vision(cache: FeatureCache, block: int = 256) -> torch.Tensor:
    """[rows, 1280] float32: every cached refresh frame's cells averaged (the fast head's input)."""
    rows = cache.vision.shape[0]
    out = torch.empty(rows, cache.vision.shape[1])
    for start in range(0, rows, block):
        out[start:start + block] = torch.from_numpy(np.array(cache.vision[start:start + block], dtype=np.float32)) \
            .mean(dim=(-2, -1))
    return out


def height_drops(height: np.ndarray, episode: np.ndarray) -> np.ndarray:
    """[frames] float32: each frame's drop of the base below its episode's first frame, the
    deepest up to that frame (frames ordered by episode and time, as ``CachedSamples``)."""
    series = pd.Series(height).groupby(episode)
    return (series.transform("first") - series.cummin()).to_numpy(np.float32)


class CachedSamples:
    def __init__(self, dataset: Path | str, cache: FeatureCache, config: WolfVLAConfig, stats: dict | None = None,
                 episodes: pd.DataFrame | None = None, state_mode: str = "full",
                 phrasings: dict[int, list[str]] | None = None, augmented: np.ndarray | None = None):
        """``stats``: the normaliser's; without them, call ``normalise`` before ``batch``
        (training computes them from ``raw_state`` and ``raw_action``). ``phrasings``
        (``plan_phrasings``): the texts each episode's samples draw from; None: its own.
        ``augmented`` ([rows, V, 1280], ``augment.build_augmented_features``): perturbed
        views of each refresh frame, drawn beside the clean one."""
        table = read_episodes_table(dataset) if episodes is None else episodes
        frames = read_frames(dataset)
        frames = frames[frames["episode_index"].isin(set(table["episode_index"]))].reset_index(drop=True)
        if frames.empty:
            raise ValueError(f"{dataset}: no frames for the selected episodes")
        self.config, self.cache = config, cache
        state = np.stack(frames[schema.STATE_KEY].to_numpy()).astype(np.float32)
        texts = dict(zip(table["episode_index"], table["instruction"]))
        self.clone = None
        if config.expert == "mlp" and config.state_encoding in ENCODED_STATES:  # from q, v before any state mode
            from wolfvla.policy.vla.modeling_wolfvla import encoded_state
            self.clone = torch.from_numpy(encoded_state(state, [texts[e] for e in frames["episode_index"]],
                                                        config.state_encoding))
        self.task_labels = self.task_estimate = self.task_family = None
        if config.expert == "mlp" and config.vl_path == "task":  # what the full state says, before any mode
            from wolfvla.policy.vla.modeling_wolfvla import goal_offsets
            self.task_labels = goal_offsets(state, [texts[e] for e in frames["episode_index"]])
            if config.task_family:  # each frame's family (the dataset's), the estimator's class label
                from wolfvla.policy.clone.processor_clone import FAMILIES
                family = dict(zip(table["episode_index"], table["family"]))
                self.task_family = np.array([FAMILIES.index(family[e]) for e in frames["episode_index"]])
        plans = dict(zip(table["episode_index"], table["plan_id"])) if "plan_id" in table else {}
        self.plan = np.array([plans.get(e, e) for e in frames["episode_index"]])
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
        self.height_drop_m = None
        if config.lowest_height:  # the base's drop from the episode's first frame to its lowest so far
            if state_mode != "full":
                raise ValueError("lowest_height reads the base's height: it needs the full state (--state full)")
            self.height_drop_m = height_drops(state[:, BASE_HEIGHT], self.episode)
        phrasings = phrasings or {e: [t] for e, t in texts.items()}
        order = sorted(texts)  # episode -> its row of phrasing choices
        local = {e: k for k, e in enumerate(order)}
        widest = max(len(phrasings[e]) for e in order)
        self.choices = torch.tensor([[cache.text_row(t) for t in phrasings[e]] + [-1] * (widest - len(phrasings[e]))
                                     for e in order])
        self.choice_count = torch.tensor([len(phrasings[e]) for e in order])
        self.local_episode = torch.from_numpy(np.array([local[e] for e in self.episode]))
        self.vision_start = np.array([cache.episode_start[e] for e in self.episode])
        if config.numeric_tags:
            from wolfvla.policy.vla.modeling_wolfvla import numeric_tag_tokens
            self.numeric = numeric_tag_tokens(list(cache.texts), config.numeric_tag_frequencies)  # per text row
        self.shifts = None
        if config.origin_shift_m:
            if state_mode != "full":
                raise ValueError("origin_shift_m moves the world pose: it needs the full state (--state full)")
            from wolfvla.policy.vla.origin_shift import OriginShifts
            families = dict(zip(table["episode_index"], table["family"]))
            self.shifts = OriginShifts.for_rows([families[e] for e in order], [texts[e] for e in order],
                                                config.origin_shift_m)
        self.language_states = torch.from_numpy(np.asarray(cache.language_states))
        self.language_mask = torch.from_numpy(np.asarray(cache.language_mask))
        self.pooled = pooled_vision(cache) if config.expert == "mlp" and config.uses_images else None
        if self.pooled is not None and augmented is not None:  # [rows, 1 + V, 1280]: the clean view first
            self.pooled = torch.cat([self.pooled[:, None], torch.from_numpy(np.array(augmented, dtype=np.float32))], dim=1)
        self.episodes = int(len(table))

    def normalise(self, stats: dict) -> None:
        """Scale states and actions as the saved preprocessor will (LeRobot's mean/std)."""
        s, a = stats[schema.STATE_KEY], stats[schema.ACTION_KEY]
        scale = s["std"].numpy() + NORMALISER_EPS
        self.state_scale = torch.from_numpy(scale).float()  # origin shifts move the world x, y in these units
        self.state_mean = torch.from_numpy(s["mean"].numpy()).float()  # the task estimator's world frame undoes it
        self.state = torch.from_numpy((self.raw_state - s["mean"].numpy()) / scale)
        self.action = torch.from_numpy((self.raw_action - a["mean"].numpy()) / (a["std"].numpy() + NORMALISER_EPS))

    def __len__(self) -> int:
        return len(self.raw_state)

    def text_rows(self, index: torch.Tensor) -> torch.Tensor:
        """The cache's text row each sample reads: one of its episode's phrasings, drawn."""
        episode = self.local_episode[index]
        if self.choices.shape[1] == 1:
            return self.choices[episode, 0]
        pick = (torch.rand(len(index)) * self.choice_count[episode]).long()
        return self.choices[episode, pick]

    def pooled_rows(self, rows: torch.Tensor) -> torch.Tensor:
        """The fast head's pooled features of cache rows [B, F]: with augmented views, each
        frame reads its clean view or one of the others, drawn."""
        if self.pooled.dim() == 2:
            return self.pooled[rows]
        return self.pooled[rows, torch.randint(self.pooled.shape[1], rows.shape)]

    def vision_rows(self, i: np.ndarray) -> np.ndarray:
        """[B, F] the cache rows of the refresh frames a closed-loop run would read at frames ``i``."""
        m = self.cache.refresh_every
        refresh = self.frame[i] - self.frame[i] % m
        offsets = np.array(self.config.frame_offsets)
        return refresh_row(self.vision_start[i][:, None], refresh[:, None] + offsets[None], m)

    def batch(self, index: torch.Tensor) -> dict[str, torch.Tensor]:
        i = index.numpy()
        steps = i[:, None] + np.arange(self.config.chunk_size)[None]
        pad = steps >= self.end[i][:, None]
        steps = np.minimum(steps, self.end[i][:, None] - 1)
        text = self.text_rows(index).numpy()
        out = {schema.STATE_KEY: self.state[i], schema.ACTION_KEY: self.action[steps],
               "action_is_pad": torch.from_numpy(pad)}
        if self.config.expert == "dit" or self.config.vl_path != "none":
            rows = torch.from_numpy(text)  # torch gathers and widens float16 ~10x faster than numpy
            out[LANGUAGE_STATES] = self.language_states[rows].float()
            out[LANGUAGE_MASK] = self.language_mask[rows]
        if self.config.uses_images and (self.config.expert == "dit" or self.config.vl_path != "none"):
            rows = self.vision_rows(i)
            if self.pooled is not None:
                out[VISION_FEATURES] = self.pooled_rows(torch.from_numpy(rows))
            else:
                flat = np.sort(np.unique(rows))  # memmap reads in file order
                block = self.cache.vision[flat]
                out[VISION_FEATURES] = torch.from_numpy(np.ascontiguousarray(block))[torch.from_numpy(
                    np.searchsorted(flat, rows))].float()  # torch converts float16 ~10x faster than numpy
        if self.config.numeric_tags:
            out[NUMERIC_TAGS] = self.numeric[text]
        if self.clone is not None:
            out[CLONE_FEATURES] = self.clone[i]
        if self.config.clock:  # frame k of an episode is its k-th control step, as closed loop counts them
            out[CLOCK] = torch.from_numpy(self.frame[i] * schema.CONTROL_PERIOD_S / CLOCK_SCALE_S).float()[:, None]
        if self.height_drop_m is not None:  # in the state's standardised units, as closed loop measures it
            out[LOWEST_HEIGHT] = torch.from_numpy(self.height_drop_m[i] / self.state_scale[BASE_HEIGHT].item())[:, None]
        if self.task_estimate is not None:
            out[TASK_ESTIMATE] = self.task_estimate[i]
        if self.shifts is not None:  # the world x, y are the state's first two values (q's base position)
            plane, numbers = self.shifts.draw(self.local_episode[index].numpy())
            out[schema.STATE_KEY][:, :2] += plane / self.state_scale[:2]
            out[NUMERIC_TAGS][:, :, 1] += numbers
        return out
