"""Policies the benchmark can run, and the interface later policies plug into.

A policy has ``reset(observation)`` at the start of an episode and
``act(observation) -> action`` (25 delta joint targets) every 30 ms, where an
observation is the environment's and nothing else: ``state``, ``image``,
``instruction``. A policy declares what more it may see: only the reference policies
(``expert``, ``replay``) set ``sees_reference`` and are handed the episode's OC
solution (``give_reference``) before ``reset``; the evaluator hands nothing to any
other policy. ``needs_images`` tells the evaluator whether to render the ego camera, and
an optional ``image_every`` (default 1) how often: a policy that reads the frame only every
m-th step since ``reset`` says m, and the camera renders only those (the frames between
repeat the last one, which such a policy never reads).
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
    sees_reference: bool

    def reset(self, observation: dict) -> None: ...

    def act(self, observation: dict) -> np.ndarray: ...


def _full_state(observation: dict, who: str) -> tuple[np.ndarray, np.ndarray]:
    state = observation["state"]
    if len(state) != 63:
        raise ValueError(f"the {who} policy reads the full state (63: q, v); got {len(state)} values")
    return state[:32], state[32:]


class ExpertPolicy:
    """The OC feedback controller on the episode's reference (an upper bound)."""

    name, needs_images, sees_reference = "expert", False, True

    def __init__(self, robot: RobotModel | None = None, gain_scale: float = 1.0):
        self.robot = robot
        self.gain_scale = gain_scale
        self.reference: Trajectory | None = None

    def __getstate__(self):  # sent to worker processes without the compiled models
        return {"gain_scale": self.gain_scale, "robot": None, "reference": None}

    def give_reference(self, reference: Trajectory) -> None:
        self.reference = reference

    def reset(self, observation):
        if self.reference is None:
            raise ValueError(f"the {self.name} policy needs the episode's reference trajectory")
        self.robot = self.robot or RobotModel.load()
        self.expert = FeedbackExpert(self.robot, self.reference, gain_scale=self.gain_scale)
        self.k = 0

    def act(self, observation):
        q, v = _full_state(observation, self.name)
        targets = self.expert.joint_targets(self.k, q, v)
        self.k += 1
        return action_from_targets(targets, q[7:])


class ReplayPolicy(ExpertPolicy):
    """Open loop: the planned joint positions and torques (as servo feed-forward), no
    feedback; RH5 falls with it (``tests/sim/test_execution.py``: the default walk)."""

    name = "replay"

    def __init__(self, robot: RobotModel | None = None):
        super().__init__(robot, gain_scale=0.0)

    def __getstate__(self):
        return {**super().__getstate__(), "gain_scale": 0.0}


class ZeroPolicy:
    """Hold where you are: delta targets of zero (the servos then carry no weight)."""

    name, needs_images, sees_reference = "zero", False, False

    def reset(self, observation):
        pass

    def act(self, observation):
        return np.zeros(ACTION_DIM)


class StandPolicy:
    """Stand upright where you start: servo targets at the robot's standing posture (its
    keyframe, which every episode starts near) plus the static torque of that pose over
    the servo stiffness (what ``wolfvla.sim.standing`` does). It does not fall and goes
    nowhere, so it must fail every family: the benchmark's check that success needs the
    task done, not just a robot that stays up. (Holding the *perturbed* start angles
    instead tips the robot over within 5 s.) Reads the joints from either state layout."""

    name, needs_images, sees_reference = "stand", False, False

    def __init__(self, robot: RobotModel | None = None):
        self.robot = robot

    def __getstate__(self):
        return {"robot": None}

    def _joints(self, state: np.ndarray) -> np.ndarray:
        return state[7:32] if len(state) == 63 else state[:25]

    def reset(self, observation):
        from wolfvla.dynamics import static_standing_torques

        self.robot = self.robot or RobotModel.load()
        tau, _ = static_standing_torques(self.robot.pin_model, self.robot.standing_q)
        self.targets = self.robot.standing_q[7:] + tau / self.robot.servo_kp

    def act(self, observation):
        return action_from_targets(self.targets, self._joints(observation["state"]))


class RandomPolicy:
    """Uniform noise of +-``scale`` rad on the targets."""

    name, needs_images, sees_reference = "random", False, False

    def __init__(self, scale: float = 0.05, seed: int = 0):
        self.scale = scale
        self.rng = np.random.default_rng(seed)

    def reset(self, observation):
        pass

    def act(self, observation):
        return self.rng.uniform(-self.scale, self.scale, ACTION_DIM)


BUILT_IN = ("expert", "replay", "zero", "stand", "random", "clone")


def make_policy(name: str, dataset: str | None = None, checkpoint: str | None = None, **kwargs) -> Policy:
    """A built-in policy by name, a trained clone (``checkpoint``), or any LeRobot checkpoint
    folder given as ``name`` (wolfvla, act, diffusion, ...)."""
    simple = {"expert": ExpertPolicy, "replay": ReplayPolicy, "zero": ZeroPolicy, "stand": StandPolicy}
    if name in simple:
        return simple[name]()
    if name == "random":
        return RandomPolicy(**kwargs)
    if name == "clone":
        from wolfvla.policy.clone.modeling_clone import ClonePolicy, train_clone

        if checkpoint:
            return ClonePolicy.load(checkpoint)
        if not dataset:
            raise ValueError("the clone policy needs --dataset DIR (to train on) or --checkpoint PATH")
        return train_clone(dataset, **kwargs)
    from pathlib import Path

    if Path(name).exists():
        from wolfvla.benchmark.lerobot_policy import LeRobotCheckpointPolicy

        return LeRobotCheckpointPolicy(name, **kwargs)
    raise ValueError(f"unknown policy {name!r}; built in: {', '.join(BUILT_IN)}, or a LeRobot checkpoint folder")
