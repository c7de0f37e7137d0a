"""Gymnasium environments of the WOLF-VLA benchmark, one id per task family:
``gym.make("wolfvla/WalkForward-v0")`` ... ``gym.make("wolfvla/WalkAround-v0")``."""

from __future__ import annotations

import gymnasium as gym

from wolfvla.env.wolfvla_env import WolfVLAEnv

ENV_IDS = {
    "walk_forward": "wolfvla/WalkForward-v0", "side_walk": "wolfvla/SideWalk-v0",
    "stairs_up": "wolfvla/StairsUp-v0", "stairs_up_down": "wolfvla/StairsUpDown-v0",
    "turn": "wolfvla/Turn-v0", "squat": "wolfvla/Squat-v0", "walk_around": "wolfvla/WalkAround-v0",
}


def register() -> None:
    for family, env_id in ENV_IDS.items():
        if env_id not in gym.registry:
            gym.register(env_id, entry_point="wolfvla.env.wolfvla_env:WolfVLAEnv", kwargs={"family": family})


register()

__all__ = ["ENV_IDS", "WolfVLAEnv", "register"]
