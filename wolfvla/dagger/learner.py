"""The learner's side of a DAgger rollout: what it observes and who acts each step.

The learner is any policy the benchmark runs (``wolfvla.benchmark.policies.make_policy``:
the clone, WOLF-VLA or a LeRobot baseline) and sees what the exam shows it, nothing
more: the state in its mode, the ego frame (black when it was trained without one) and
the instruction as its training altered the texts. The reference, the knot index and
the expert's action never reach it.
"""

from __future__ import annotations

import numpy as np

from wolfvla.instructions import altered
from wolfvla.policy.seeding import seed_sampling
from wolfvla.robot import rh5_constants as rh5
from wolfvla.robot.state import state_observation
from wolfvla.sim.action import targets_from_action

_BLACK = np.zeros((*rh5.EGO_IMAGE_SIZE, 3), np.uint8)


def observation_modes(policy) -> dict:
    """state, image, instruction modes the policy was trained to observe (its checkpoint's
    record where it has one; else the full state, the camera on, tagged texts)."""
    recorded = getattr(policy, "observation", None)
    modes = {"state": "full", "image": "on", "instruction": "tagged"}
    for key in modes:
        value = getattr(recorded, key, None) if recorded is not None else None
        modes[key] = value or modes[key]
    return modes


class MixedActor:
    """``execute``'s actor: at every step the expert acts with probability ``beta`` (drawn
    per step, or once per episode), the learner otherwise; the draws come from ``seed``
    alone, so they do not depend on what the learner does. ``expert_steps`` records who
    acted (True: the expert)."""

    def __init__(self, policy, instruction: str, beta: float, beta_mode: str, seed: int,
                 sampling_seed: int | None = None):
        self.policy = policy
        self.modes = observation_modes(policy)
        self.instruction = altered(instruction, self.modes["instruction"])  # as its training texts were
        self.beta, self.beta_mode = beta, beta_mode
        self.rng = np.random.default_rng(seed)
        self.sampling_seed = sampling_seed  # the learner's own draws (flow noise), seeded after its reset
        self.episode_expert = bool(self.rng.random() < beta)
        self.expert_steps: list[bool] = []
        self.started = False

    def observation(self, q, v, image) -> dict:
        shown = image if (image is not None and self.modes["image"] == "on") else _BLACK
        return {"state": state_observation(q, v, self.modes["state"]), "image": shown,
                "instruction": self.instruction}

    def __call__(self, k, q, v, image, expert_targets):
        expert = self.episode_expert if self.beta_mode == "episode" else bool(self.rng.random() < self.beta)
        if self.beta >= 1.0:  # the expert throughout: the learner is never asked
            self.expert_steps.append(True)
            return expert_targets
        observation = self.observation(q, v, image)
        if not self.started:
            self.policy.reset(observation)  # a checkpoint loads here: seed after it (policy.seeding)
            if self.sampling_seed is not None:
                seed_sampling(self.sampling_seed)
            self.started = True
        action = self.policy.act(observation)  # asked every step: a chunked policy keeps its clock
        self.expert_steps.append(expert)
        return expert_targets if expert else targets_from_action(np.asarray(action, dtype=float), q[7:])
