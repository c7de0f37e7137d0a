"""The WOLF-VLA gymnasium environment: RH5 in MuJoCo physics, an instruction, a task.

Observation: ``state`` (63: q 32 and v 31, Pinocchio's convention), ``image`` (the ego
camera, 224 x 224 x 3 uint8), ``instruction`` (text with <DIST>/<HEIGHT> tags).
Action: 25 delta joint targets relative to the measured joints (``wolfvla.sim.action``),
applied for 30 ms. Episodes come from the evaluation split (held-out object-colour
combinations) with a held-out OC reference; they end on success, on a fall, or at the
time limit (``time_limit_factor`` x the reference's duration + 1 s).
"""

from __future__ import annotations

import string

import gymnasium as gym
import numpy as np

from wolfvla.benchmark.metrics import SuccessCriteria, SuccessTracker
from wolfvla.benchmark.references import ReferenceCache, evaluation_task
from wolfvla.instructions import instruct, paraphrase, strip_tags
from wolfvla.robot import rh5_constants as rh5
from wolfvla.scene.mjcf import build_robot
from wolfvla.sim.action import ACTION_DIM, targets_from_action
from wolfvla.sim.render import EgoCamera
from wolfvla.sim.world import World

INSTRUCTION_MODES = ("tagged", "paraphrased", "stripped")


class WolfVLAEnv(gym.Env):
    metadata = {"render_modes": ["rgb_array"], "render_fps": 33}

    def __init__(self, family: str = "walk_forward", split: str = "eval", horizon: str | None = None,
                 distractors: bool = False, instruction_mode: str = "tagged", render_images: bool = True,
                 time_limit_factor: float = 1.5, references: ReferenceCache | None = None,
                 criteria: SuccessCriteria = SuccessCriteria(), render_mode: str | None = "rgb_array"):
        from wolfvla.ocp import SKILLS

        if family not in SKILLS:
            raise ValueError(f"unknown task family {family!r}; families are {list(SKILLS)}")
        if instruction_mode not in INSTRUCTION_MODES:
            raise ValueError(f"unknown instruction mode {instruction_mode!r}; modes are {INSTRUCTION_MODES}")
        self.family, self.split, self.horizon, self.distractors = family, split, horizon, distractors
        self.instruction_mode = instruction_mode
        self.render_images = render_images
        self.render_mode = render_mode
        self.time_limit_factor = time_limit_factor
        self.references = references if references is not None else ReferenceCache()
        self.criteria = criteria
        self.observation_space = gym.spaces.Dict({
            "state": gym.spaces.Box(-np.inf, np.inf, (rh5.NQ + rh5.NV,), np.float64),
            "image": gym.spaces.Box(0, 255, (*rh5.EGO_IMAGE_SIZE, 3), np.uint8),
            "instruction": gym.spaces.Text(max_length=512, charset=string.printable),
        })
        self.action_space = gym.spaces.Box(-np.pi, np.pi, (ACTION_DIM,), np.float64)
        self.world = None
        self.camera = None
        self.reference = None
        self.task = None

    # -- gymnasium -------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        options = dict(options or {})
        task_seed = int(seed if seed is not None else self.np_random.integers(2**31))
        horizon = options.get("horizon", self.horizon)
        distractors = options.get("distractors", self.distractors)
        self.task, self.reference, self.task_seed = evaluation_task(
            self.family, task_seed, horizon, distractors, self.references, self.split)
        robot = build_robot(self.task.scene)  # every episode has its own scene
        if self.camera is not None:
            self.camera.close()
        self.world = World(robot)
        self.camera = EgoCamera(self.world.model) if self.render_images else None
        self.world.reset(self.reference.q[0], self.reference.v[0])
        self.tracker = SuccessTracker(robot, self.reference, self.criteria)
        self.steps = 0
        self.time_limit = int(self.time_limit_factor * self.reference.knots) + 33
        self.instruction = self._instruction(task_seed)
        return self._observation(), self._info()

    def step(self, action):
        if self.world is None:
            raise RuntimeError("call reset() before step()")
        action = np.asarray(action, dtype=float)
        if action.shape != (ACTION_DIM,):
            raise ValueError(f"an action is {ACTION_DIM} delta joint targets; got shape {action.shape}")
        if not np.all(np.isfinite(action)):
            raise ValueError("the action contains NaN or infinite values")
        q, _ = self.world.state()
        self.world.step(targets_from_action(action, q[7:]))
        self.steps += 1
        q, v = self.world.state()
        success = self.tracker.update(q, v)
        terminated = success or self.tracker.fell
        truncated = not terminated and self.steps >= self.time_limit
        return self._observation(), float(success), terminated, truncated, self._info()

    def render(self):
        if self.camera is None:
            self.camera = EgoCamera(self.world.model)
        return self.camera.render(self.world.data)

    def close(self):
        if self.camera is not None:
            self.camera.close()
            self.camera = None

    # -- parts -----------------------------------------------------------------------------
    def _instruction(self, seed: int) -> str:
        text = instruct(self.task, seed, paraphrase_rate=0.0)["instruction"]
        if self.instruction_mode == "paraphrased":
            text = paraphrase(text, self.task, np.random.default_rng(seed), "eval")
        elif self.instruction_mode == "stripped":
            text = strip_tags(text)
        return text

    def _observation(self) -> dict:
        q, v = self.world.state()
        image = (self.camera.render(self.world.data) if self.camera is not None
                 else np.zeros((*rh5.EGO_IMAGE_SIZE, 3), np.uint8))
        return {"state": np.r_[q, v], "image": image, "instruction": self.instruction}

    def _info(self) -> dict:
        return {
            "is_success": bool(self.tracker.succeeded), "soft_success": self.tracker.soft_success,
            "fell": bool(self.tracker.fell), "reference_id": self.reference.id, "family": self.family,
            "horizon": self.task.horizon, "distractors": len(self.task.scene.distractors),
            "task_seed": self.task_seed, "steps": self.steps,
        }
