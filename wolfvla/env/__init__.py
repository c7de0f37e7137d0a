"""Gymnasium environments of the WOLF-VLA benchmark, one id per task family:
``gym.make("wolfvla/WalkForward-v0")`` ... ``gym.make("wolfvla/WalkAround-v0")``
(registered by ``import wolfvla``)."""

from __future__ import annotations

from wolfvla.env.registration import ENV_IDS, register
from wolfvla.env.wolfvla_env import IMAGE_MODES, INSTRUCTION_MODES, WolfVLAEnv

register()

__all__ = ["ENV_IDS", "IMAGE_MODES", "INSTRUCTION_MODES", "WolfVLAEnv", "register"]
