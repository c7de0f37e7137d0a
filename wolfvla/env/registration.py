"""Gymnasium ids of the benchmark, one per task family, registered by ``import wolfvla``.

Registering needs only gymnasium (the entry point is a string), so importing the
package stays light; ``gym.make("wolfvla/WalkForward-v0")`` imports the environment.
"""

from __future__ import annotations

ENV_IDS = {
    "walk_forward": "wolfvla/WalkForward-v0", "side_walk": "wolfvla/SideWalk-v0",
    "stairs_up": "wolfvla/StairsUp-v0", "stairs_up_down": "wolfvla/StairsUpDown-v0",
    "turn": "wolfvla/Turn-v0", "squat": "wolfvla/Squat-v0", "walk_around": "wolfvla/WalkAround-v0",
}


def register() -> None:
    import gymnasium as gym

    for family, env_id in ENV_IDS.items():
        if env_id not in gym.registry:
            gym.register(env_id, entry_point="wolfvla.env.wolfvla_env:WolfVLAEnv", kwargs={"family": family})
