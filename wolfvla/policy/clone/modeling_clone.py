"""The clone baseline: a small MLP behaviour-cloned from a dataset's state -> action
pairs, given the goal parsed from the instruction's tags (no vision).

It is the benchmark's probe of whether a dataset teaches feedback: cloned from nominal
expert rollouts only, errors compound once the policy drives; cloned from the
perturbation-augmented (DART) rollouts, it has seen the expert correct them
(``benchmarks/results/clone_feedback.md``: on unseen tasks of every family, the DART clone
37% and every walk_forward episode; the nominal-only clone 0%, falling in every
episode). The normaliser travels with the checkpoint.
"""

from __future__ import annotations

import warnings
from dataclasses import asdict
from pathlib import Path

import numpy as np
import pandas as pd
import torch
from torch import nn

from wolfvla.policy.clone.configuration_clone import CloneConfig
from wolfvla.policy.clone.processor_clone import Goal, features
from wolfvla.robot.rh5_constants import CONTROL_PERIOD_S


class _MLP(nn.Module):
    def __init__(self, inputs: int, outputs: int, width: int, depth: int):
        super().__init__()
        layers, size = [], inputs
        for _ in range(depth):
            layers += [nn.Linear(size, width), nn.ReLU()]
            size = width
        layers.append(nn.Linear(size, outputs))
        self.net = nn.Sequential(*layers)

    def forward(self, x):
        return self.net(x)


class ClonePolicy:
    """Sees the observation only (state, instruction): the goal comes from the tags."""

    name, needs_images, sees_reference = "clone", False, False

    def __init__(self, net: _MLP, stats: dict, config: CloneConfig, meta: dict):
        self.net = net.eval()
        self.stats = {k: np.asarray(v, dtype=np.float32) for k, v in stats.items()}
        self.config = config
        self.meta = meta
        self.goal = None
        self.steps = 0  # control steps since reset: the clock feature (config.clock)

    def reset(self, observation):
        if len(observation["state"]) != 63:
            raise ValueError("the clone policy reads the full state (63: q, v with the free-flyer pose); "
                             f"got {len(observation['state'])} values (state mode 'proprio'?)")
        self.goal = Goal.from_instruction(observation["instruction"])
        self.steps = 0

    def act(self, observation):
        x = features(observation["state"], self.goal)
        if self.config.clock:
            x = with_clock(x, np.array([self.steps]))
        self.steps += 1
        x = (x - self.stats["x_mean"]) / self.stats["x_std"]
        with torch.no_grad():
            y = self.net(torch.from_numpy(x)).numpy()[0]
        return y * self.stats["y_std"] + self.stats["y_mean"]

    def save(self, path: Path | str) -> Path:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        torch.save({"state_dict": self.net.state_dict(), "stats": {k: v.tolist() for k, v in self.stats.items()},
                    "config": asdict(self.config), "meta": self.meta}, path)
        return path

    @classmethod
    def load(cls, path: Path | str) -> "ClonePolicy":
        """Load without running code from the file (``weights_only``: tensors and plain
        containers only); ValueError, naming the file, when it is not a clone checkpoint."""
        try:
            with warnings.catch_warnings():  # a foreign pickle's protocol warning: it is refused below
                warnings.filterwarnings("ignore", message="Detected pickle protocol")
                blob = torch.load(path, weights_only=True)
            config = CloneConfig(**{"clock": False, **blob["config"]})  # saved before the clock: memoryless
            stats = blob["stats"]
            net = _MLP(len(stats["x_mean"]), len(stats["y_mean"]), config.width, config.depth)
            net.load_state_dict(blob["state_dict"])
            return cls(net, stats, config, blob["meta"])
        except FileNotFoundError:
            raise
        except Exception as exc:  # refused pickles, truncated archives, other blobs: many error types
            # torch's refusal is a paragraph; its cause follows "WeightsUnpickler error:"
            lines = str(exc).split("WeightsUnpickler error:")[-1].strip().splitlines()
            raise ValueError(f"{path} is not a clone checkpoint ({type(exc).__name__}: "
                             f"{lines[0] if lines else ''})") from None


def with_clock(x: np.ndarray, steps: np.ndarray) -> np.ndarray:
    """``x`` with the seconds since the episode's start (``steps`` control steps) appended."""
    return np.column_stack([x, steps * CONTROL_PERIOD_S]).astype(np.float32)


def load_pairs(dataset: Path | str, nominal_only: bool = False,
               clock: bool = False) -> tuple[np.ndarray, np.ndarray, pd.DataFrame]:
    """(features, actions) of every frame of the dataset (of its nominal rollouts only),
    with the clock appended when ``clock`` (each episode's frame k is its k-th step)."""
    from wolfvla.dataset import schema
    from wolfvla.dataset.writer import read_episodes_table

    root = Path(dataset)
    table = read_episodes_table(root)
    frames = pd.concat([pd.read_parquet(f) for f in sorted((root / "data").glob("chunk-*/file-*.parquet"))],
                       ignore_index=True)
    xs, ys = [], []
    for _, row in table.iterrows():
        if nominal_only and row["rollout"] != "nominal":
            continue
        part = frames[frames["episode_index"] == row["episode_index"]]
        goal = Goal.from_instruction(row["instruction"])
        x = features(np.stack(part[schema.STATE_KEY].to_numpy()), goal)
        xs.append(with_clock(x, np.arange(len(x))) if clock else x)
        ys.append(np.stack(part[schema.ACTION_KEY].to_numpy()).astype(np.float32))
    if not xs:
        raise ValueError(f"{root}: no episodes to clone from")
    return np.concatenate(xs), np.concatenate(ys), table


def train_clone(dataset: Path | str, config: CloneConfig = CloneConfig(), out: Path | str | None = None,
                progress: bool = False, init: ClonePolicy | None = None) -> ClonePolicy:
    """Regress the recorded actions on the features (MSE), on the CPU in minutes
    (``CloneConfig.steps_for`` the dataset's frames: about 3 on `small`).
    ``init``: continue from that clone's weights and normaliser (a DAgger round that
    continues rather than starts over); its width and depth must be the config's."""
    from tqdm import tqdm

    x, y, table = load_pairs(dataset, config.nominal_only, config.clock)
    torch.manual_seed(config.seed)
    rng = np.random.default_rng(config.seed)
    # a feature constant in training (one plan's goal height, an absent family's flag) keeps
    # unit scale: dividing by ~0 would turn a small difference at evaluation into a huge input
    x_std = np.where(x.std(0) < 1e-3, 1.0, x.std(0)).astype(np.float32)
    stats = {"x_mean": x.mean(0), "x_std": x_std, "y_mean": y.mean(0), "y_std": y.std(0) + 1e-6}
    net = _MLP(x.shape[1], y.shape[1], config.width, config.depth)
    if init is not None:
        if (init.config.width, init.config.depth) != (config.width, config.depth):
            raise ValueError(f"cannot continue a {init.config.depth} x {init.config.width} clone as "
                             f"{config.depth} x {config.width}")
        stats = {k: np.array(v) for k, v in init.stats.items()}  # the scales its weights learned under
        net.load_state_dict(init.net.state_dict())
    xn = torch.from_numpy((x - stats["x_mean"]) / stats["x_std"])
    yn = torch.from_numpy((y - stats["y_mean"]) / stats["y_std"])
    steps = config.steps_for(len(x))
    optimiser = torch.optim.Adam(net.parameters(), lr=config.lr)
    schedule = torch.optim.lr_scheduler.CosineAnnealingLR(optimiser, steps)
    losses = []
    for _ in tqdm(range(steps), desc="cloning", disable=not progress, leave=False):
        batch = torch.from_numpy(rng.integers(0, len(xn), config.batch))
        loss = ((net(xn[batch]) - yn[batch]) ** 2).mean()
        optimiser.zero_grad()
        loss.backward()
        optimiser.step()
        schedule.step()
        losses.append(loss.item())
    meta = {"dataset": str(dataset), "frames": int(len(x)), "episodes": int(len(table) if not config.nominal_only
                                                                          else (table["rollout"] == "nominal").sum()),
            "steps": steps, "final_loss": float(np.mean(losses[-100:]))}
    policy = ClonePolicy(net, stats, config, meta)
    if out is not None:
        policy.save(out)
    return policy


