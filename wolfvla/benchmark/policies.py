"""Policies the benchmark can run, and the interface later policies plug into.

A policy has ``reset(observation, info, reference)`` at the start of an episode and
``act(observation) -> action`` (25 delta joint targets) every 30 ms. ``reference``
is the episode's OC solution; only the reference policies (``expert``, ``replay``)
may use it. ``needs_images`` tells the evaluator whether to render the ego camera.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from wolfvla.robot.model import RobotModel
from wolfvla.sim.action import ACTION_DIM, action_from_targets
from wolfvla.sim.expert import FeedbackExpert
from wolfvla.trajectory import Trajectory


class Policy(Protocol):
    name: str
    needs_images: bool

    def reset(self, observation: dict, info: dict, reference: Trajectory | None = None) -> None: ...

    def act(self, observation: dict) -> np.ndarray: ...


class ExpertPolicy:
    """The OC feedback controller on the episode's reference (an upper bound)."""

    name, needs_images = "expert", False

    def __init__(self, robot: RobotModel | None = None, gain_scale: float = 1.0):
        self.robot = robot or RobotModel.load()
        self.gain_scale = gain_scale

    def reset(self, observation, info, reference=None):
        if reference is None:
            raise ValueError(f"the {self.name} policy needs the episode's reference trajectory")
        self.expert = FeedbackExpert(self.robot, reference, gain_scale=self.gain_scale)
        self.k = 0

    def act(self, observation):
        state = observation["state"]
        q, v = state[:32], state[32:]
        targets = self.expert.joint_targets(self.k, q, v)
        self.k += 1
        return action_from_targets(targets, q[7:])


class ReplayPolicy(ExpertPolicy):
    """Open loop: the planned joint positions and torques (as servo feed-forward), no
    feedback; what falls for a robot of RH5's size (FACTS.md)."""

    name = "replay"

    def __init__(self, robot: RobotModel | None = None):
        super().__init__(robot, gain_scale=0.0)


class ZeroPolicy:
    """Hold where you are: delta targets of zero (the servos then carry no weight)."""

    name, needs_images = "zero", False

    def reset(self, observation, info, reference=None):
        pass

    def act(self, observation):
        return np.zeros(ACTION_DIM)


class RandomPolicy:
    """Uniform noise of +-``scale`` rad on the targets."""

    name, needs_images = "random", False

    def __init__(self, scale: float = 0.05, seed: int = 0):
        self.scale = scale
        self.rng = np.random.default_rng(seed)

    def reset(self, observation, info, reference=None):
        pass

    def act(self, observation):
        return self.rng.uniform(-self.scale, self.scale, ACTION_DIM)


def make_policy(name: str, dataset: str | None = None, checkpoint: str | None = None, **kwargs) -> Policy:
    """A built-in policy by name, or a trained checkpoint (``clone``)."""
    if name == "expert":
        return ExpertPolicy()
    if name == "replay":
        return ReplayPolicy()
    if name == "zero":
        return ZeroPolicy()
    if name == "random":
        return RandomPolicy(**kwargs)
    if name == "clone":
        from wolfvla.policy.clone.modeling_clone import ClonePolicy, train_clone

        if checkpoint:
            return ClonePolicy.load(checkpoint)
        if not dataset:
            raise ValueError("the clone policy needs --dataset DIR (to train on) or --checkpoint PATH")
        return train_clone(dataset, **kwargs)
    raise ValueError(f"unknown policy {name!r}; built in: expert, replay, zero, random, clone")
