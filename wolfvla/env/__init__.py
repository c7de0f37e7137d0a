"""Gymnasium environments of the WOLF-VLA benchmark, one id per task family:
``gym.make("wolfvla/WalkForward-v0")`` ... ``gym.make("wolfvla/WalkAround-v0")``
(registered by ``import wolfvla``, which loads no engine: the environment class is
imported on first use)."""

from __future__ import annotations

from wolfvla.env.registration import ENV_IDS, register

register()

__all__ = ["ENV_IDS", "IMAGE_MODES", "INSTRUCTION_MODES", "WolfVLAEnv", "register"]


def __getattr__(name: str):
    if name in ("WolfVLAEnv", "IMAGE_MODES", "INSTRUCTION_MODES"):
        from wolfvla.env import wolfvla_env

        return getattr(wolfvla_env, name)
    raise AttributeError(f"module 'wolfvla.env' has no attribute {name!r}")
