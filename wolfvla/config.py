"""Presets: tiny (CI, minutes on 2 cores), small (hours on a CPU), paper (cluster).

A preset is a config object, not an ``if`` branch: each pipeline stage reads its
own dataclass from it. ``WOLFVLA_SMOKE=1`` (set by the test command) makes the
notebooks pick the tiny preset.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING

from wolfvla.generate import DatasetConfig
from wolfvla.policy.clone.configuration_clone import CloneConfig

if TYPE_CHECKING:
    from wolfvla.policy.vla.train import TrainSettings


@dataclass(frozen=True)
class StandConfig:
    """The standing check that opens the main job.

    duration_s: seconds of physics with the standing servos.
    video_s: seconds of ego-camera video written from it.
    """

    duration_s: float = 3.0
    video_s: float = 3.0

    def __post_init__(self):
        if self.duration_s <= 0 or not 0 < self.video_s <= self.duration_s:
            raise ValueError("need duration_s > 0 and 0 < video_s <= duration_s")


@dataclass(frozen=True)
class VLAPreset:
    """How long WOLF-VLA trains on a preset (the settings of ``wolfvla train``).

    steps: optimiser steps at the expert's batch size (256 for the default MLP head);
    save_every: checkpoint period (validation picks among them); validation_families: the
    families whose validation tasks choose the checkpoint (None: every family);
    overrides: WolfVLAConfig fields changed from their defaults. The small preset trains
    the fast head 25k steps (6.4M samples, the walk-forward probe's budget), with its
    from-scratch 1e-3 learning rate (the paper's 1e-4 was set for fine-tuning a
    pretrained 3B model).
    """

    steps: int = 30_000
    save_every: int = 5_000
    log_every: int = 50
    overrides: tuple[tuple[str, object], ...] = ()
    validation_families: tuple[str, ...] | None = None

    def training(self, steps: int | None = None, save_every: int | None = None, overrides: dict | None = None,
                 **switches) -> tuple[TrainSettings, dict]:
        """A WOLF-VLA run on this preset, the one place runs are put together (``wolfvla
        train``, the main job, every ablation variant): TrainSettings with the preset's
        steps and periods unless given, ``switches`` its other fields (seed, state, image,
        instruction...); and the WolfVLAConfig overrides, ``overrides`` (``--set``) over
        the preset's."""
        from wolfvla.policy.vla.train import TrainSettings

        settings = TrainSettings(steps=self.steps if steps is None else steps,
                                 save_every=self.save_every if save_every is None else save_every,
                                 log_every=self.log_every, **switches)
        return settings, {**dict(self.overrides), **(overrides or {})}


@dataclass(frozen=True)
class BaselinePreset:
    """How LeRobot trains the ACT and Diffusion baselines on a preset.

    steps: optimiser steps when no wall-clock budget is given; budget_minutes: the
    training wall-clock that sets the steps instead (WOLF-VLA's CPU budget on small);
    batch_size: LeRobot's default for ACT (8); overrides: per policy type, LeRobot config
    fields beyond the 33 Hz chunking (the tiny preset shrinks the networks to seconds).
    """

    steps: int = 2_000
    budget_minutes: float | None = None
    batch_size: int = 8
    save_every: int = 500
    log_every: int = 50
    overrides: tuple[tuple[str, tuple[tuple[str, object], ...]], ...] = ()

    def policy_overrides(self, policy: str) -> dict:
        return dict(dict(self.overrides).get(policy, ()))


@dataclass(frozen=True)
class AblationPreset:
    """How ``wolfvla ablate`` trains and examines each variant of WOLF-VLA on a preset.

    budget_minutes: training wall-clock per trained variant; its steps come from a timed
    calibration run (None: ``steps`` exactly, as the tiny preset does for speed);
    max_steps: a cap on the calibrated steps; batch_size: None, the expert's own (256 for
    the MLP, the recipe's 32 for the DiT); overrides:
    WolfVLAConfig fields every variant shares (the preset's learning rate).
    families, horizons, episodes: the part of the preset's protocol each variant is
    examined on (None: the whole protocol); the same for every variant, and the part the
    robustness table examines too. variants: the ones run by default (None: all).
    """

    variants: tuple[str, ...] | None = None
    budget_minutes: float | None = 20.0
    steps: int = 2_000
    max_steps: int = 200_000
    batch_size: int | None = None
    overrides: tuple[tuple[str, object], ...] = ()
    families: tuple[str, ...] | None = None
    horizons: tuple[str, ...] | None = None
    episodes: int | None = None

    def vla(self, steps: int) -> VLAPreset:
        """A variant's run of ``steps`` steps: four checkpoints, a log row every tenth of the
        run (at most 50 steps apart), the study's shared overrides."""
        return VLAPreset(steps=steps, save_every=max(1, steps // 4), log_every=max(1, min(50, steps // 10)),
                         overrides=self.overrides)


TINY_BASELINES = BaselinePreset(
    steps=2, batch_size=2, save_every=2, log_every=1,
    overrides=(("act", (("dim_model", 32), ("n_heads", 2), ("dim_feedforward", 64), ("n_encoder_layers", 1),
                        ("n_vae_encoder_layers", 1), ("chunk_size", 8), ("n_action_steps", 8))),
               ("diffusion", (("down_dims", (16, 32)), ("horizon", 8), ("n_action_steps", 4),
                              ("drop_n_last_frames", 3), ("diffusion_step_embed_dim", 16),
                              ("spatial_softmax_num_keypoints", 8), ("num_inference_steps", 4)))))


@dataclass(frozen=True)
class Preset:
    """Everything the main job needs, one field per pipeline stage."""

    name: str
    stand: StandConfig = field(default_factory=StandConfig)
    dataset: DatasetConfig = field(default_factory=DatasetConfig)
    benchmark: str = "tiny"  # wolfvla.benchmark.protocol.BENCHMARK_PRESETS
    clone: CloneConfig = field(default_factory=CloneConfig)
    vla: VLAPreset = field(default_factory=VLAPreset)
    baselines: BaselinePreset = field(default_factory=BaselinePreset)
    ablations: AblationPreset = field(default_factory=AblationPreset)


PRESETS: dict[str, Preset] = {
    # minutes on 2 cores: one plan per family (a nominal and two perturbed rollouts), short horizons
    "tiny": Preset("tiny", stand=StandConfig(duration_s=3.0, video_s=3.0),
                   dataset=DatasetConfig(plans_per_family=1, perturbed_per_plan=2, horizon="S",
                                         repo_id="wolfvla/tiny"),
                   # the task estimator's six fits (five folds and the whole) at 200 steps, not 1500
                   vla=VLAPreset(steps=300, save_every=150, log_every=25, validation_families=("squat",),
                                 overrides=(("task_steps", 200),)),
                   baselines=TINY_BASELINES,
                   ablations=AblationPreset(variants=("full", "no_spatial", "no_language", "paraphrase", "no_vision"),
                                            budget_minutes=None, steps=4, families=("squat",), episodes=1,
                                            overrides=(("mlp_width", 32), ("hidden_dim", 32), ("num_heads", 2),
                                                       ("expert_layers", 2), ("task_steps", 20),
                                                       ("task_width", 32)))),
    # hours on a CPU: 20 plans per family, two perturbed rollouts each (420 episodes)
    "small": Preset("small", stand=StandConfig(duration_s=5.0, video_s=5.0),
                    dataset=DatasetConfig(plans_per_family=20, perturbed_per_plan=2, chunk_size=5,
                                          repo_id="wolfvla/small"), benchmark="small",
                    vla=VLAPreset(steps=25_000, save_every=5_000),
                    baselines=BaselinePreset(budget_minutes=120.0),
                    # 20 min of training per variant; each examined on 2 episodes per cell (84)
                    ablations=AblationPreset(budget_minutes=20.0, episodes=2)),
    # paper scale, for a cluster (--backend ray): about 15,400 episodes
    "paper": Preset("paper", stand=StandConfig(duration_s=5.0, video_s=5.0),
                    dataset=DatasetConfig(plans_per_family=1100, perturbed_per_plan=1, chunk_size=10,
                                          repo_id="wolfvla/paper"), benchmark="paper"),
}


def get_preset(name: str, **overrides) -> Preset:
    if name not in PRESETS:
        raise ValueError(f"unknown preset {name!r}; choose one of {', '.join(PRESETS)}")
    return replace(PRESETS[name], **overrides) if overrides else PRESETS[name]


def smoke_mode() -> bool:
    """True when notebooks should run their tiny, fast variant (CI, nbval)."""
    return os.environ.get("WOLFVLA_SMOKE", "0") not in ("", "0", "false", "False")


SMOKE_RUN = "WOLFVLA_SMOKE_RUN"  # set by the test command once its tiny main job has run


def smoke_run() -> Path | None:
    """The tiny main job's results folder (dataset, feature cache, evaluations) that the test
    command made earlier in the same session, for a notebook's smoke run to train and
    evaluate on instead of generating a dataset of its own; None when there is none (a
    notebook run alone), and the notebook then makes its own."""
    path = os.environ.get(SMOKE_RUN)
    if smoke_mode() and path and (Path(path) / "dataset" / "meta" / "info.json").exists():
        return Path(path)
    return None
