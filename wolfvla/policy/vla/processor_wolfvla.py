"""WOLF-VLA's processors: LeRobot's default pipeline (batch, device, mean/std normalisation
of state and action; images pass as [0, 1] floats, E_vis normalises them itself), saved
with every checkpoint as ``policy_preprocessor.json`` / ``policy_postprocessor.json``.

The statistics are the training frames' own, with one guard: a state feature (nearly)
constant over the training frames keeps unit scale, so that a small difference at
evaluation is not blown up by a division by ~0 (the clone's lesson).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import torch

from lerobot.processor import PolicyAction, PolicyProcessorPipeline, make_default_pre_post_processors
from lerobot.utils.constants import ACTION, OBS_STATE

from wolfvla.policy.vla.configuration_wolfvla import WolfVLAConfig

CONSTANT_STD = 1e-3


def training_statistics(states: np.ndarray, actions: np.ndarray) -> dict[str, dict[str, torch.Tensor]]:
    """Mean and std of the state and action frames a policy is trained on."""
    state_std = states.std(0)
    state_std = np.where(state_std < CONSTANT_STD, 1.0, state_std)
    action_std = actions.std(0) + 1e-6

    def pack(mean, std):
        return {"mean": torch.as_tensor(mean, dtype=torch.float32), "std": torch.as_tensor(std, dtype=torch.float32)}

    return {OBS_STATE: pack(states.mean(0), state_std), ACTION: pack(actions.mean(0), action_std)}


def make_wolfvla_pre_post_processors(
    config: WolfVLAConfig, dataset_stats: dict[str, dict[str, torch.Tensor]] | None = None,
) -> tuple[PolicyProcessorPipeline[dict[str, Any], dict[str, Any]], PolicyProcessorPipeline[PolicyAction, PolicyAction]]:
    return make_default_pre_post_processors(config, dataset_stats, normalizer_device=config.device)
