"""Gymnasium ids ``gym_wolfvla/<Task>-v0`` for LeRobot: WOLF-VLA observations renamed to
LeRobot's conventions (``agent_pos``, ``pixels``), the instruction as ``task`` and
``task_description``, success in ``info["is_success"]``, which is all ``info`` holds:
the episode's family, seeds and reference stay inside the environment."""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from wolfvla.env import ENV_IDS
from wolfvla.env.wolfvla_env import WolfVLAEnv


class LeRobotWolfVLAEnv(gym.Wrapper):
    def __init__(self, family: str, **kwargs):
        super().__init__(WolfVLAEnv(family=family, **kwargs))
        inner = self.env.observation_space
        self.observation_space = gym.spaces.Dict({
            "agent_pos": gym.spaces.Box(-np.inf, np.inf, inner["state"].shape, np.float32),
            "pixels": gym.spaces.Dict({"ego": inner["image"]}),
        })
        self.task = self.task_description = ""
        # lerobot-eval reads this bound before the first reset; each episode ends itself at
        # its own time limit (1.5 x its reference + 1 s), always well below it
        self._max_episode_steps = 2000

    def _convert(self, observation: dict) -> dict:
        self.task = self.task_description = observation["instruction"]
        return {"agent_pos": observation["state"].astype(np.float32), "pixels": {"ego": observation["image"]}}

    def reset(self, **kwargs):
        observation, info = self.env.reset(**kwargs)
        return self._convert(observation), info

    def step(self, action):
        observation, reward, terminated, truncated, info = self.env.step(np.asarray(action, dtype=float))
        return self._convert(observation), reward, terminated, truncated, info


for family, env_id in ENV_IDS.items():
    lerobot_id = "gym_wolfvla/" + env_id.split("/", 1)[1]
    if lerobot_id not in gym.registry:
        gym.register(lerobot_id, entry_point="gym_wolfvla:LeRobotWolfVLAEnv", kwargs={"family": family})
