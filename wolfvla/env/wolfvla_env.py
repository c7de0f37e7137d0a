"""The WOLF-VLA gymnasium environment: RH5 in MuJoCo physics, an instruction, a task.

Observation (all a policy is told): ``state`` (``full``: q 32 and v 31 in Pinocchio's
convention, the paper's; ``proprio``: 59 values an IMU-equipped robot knows, see
``wolfvla.robot.state``), ``image`` (the ego camera, 224 x 224 x 3 uint8; with
``image="off"`` a black frame, so that every policy keeps one observation layout and
the ablation changes only what the frame carries), ``instruction`` (text with
<DIST>/<HEIGHT> tags; ``stripped`` without them, ``paraphrased`` from the held-out
paraphrase set, ``empty``: "").
Action: 25 delta joint targets relative to the measured joints (``wolfvla.sim.action``),
applied for 30 ms. ``info`` carries only ``is_success``.

Episodes come from the evaluation split: held-out object-colour pairs and motions
whose parameters no training plan shares (``wolfvla.scene.parameter_split``), each
with its OC reference; they start from a seeded perturbation of the standing pose
(``wolfvla.task.start``), may be pushed (``wolfvla.task.pushes``), and end when the
task is solved (``wolfvla.task.success``: goal met, then held for the dwell), on a
fall, or at the time limit (``time_limit_factor`` x the reference's duration + 1 s).
What the episode is (family, horizon, seeds, reference) stays in the environment:
``episode_record()`` is for the examiner, never for a policy.
"""

from __future__ import annotations

import string
from dataclasses import dataclass, field

import gymnasium as gym
import numpy as np

from wolfvla.instructions import instruct, paraphrase, strip_tags
from wolfvla.robot import rh5_constants as rh5
from wolfvla.robot.state import state_dim, state_observation
from wolfvla.scene.mjcf import build_robot
from wolfvla.scene.tasks import Task
from wolfvla.sim.action import ACTION_DIM
from wolfvla.sim.render import EgoCamera
from wolfvla.sim.safety import SafetyMeter
from wolfvla.sim.world import World, all_finite
from wolfvla.task.pushes import Push, PushConfig, push_schedule
from wolfvla.task.references import ReferenceCache, evaluation_task
from wolfvla.task.start import StartPerturbation, perturbed_start
from wolfvla.task.success import SuccessCriteria, SuccessTracker
from wolfvla.trajectory import Trajectory

INSTRUCTION_MODES = ("tagged", "paraphrased", "stripped", "empty")
IMAGE_MODES = ("on", "off")


@dataclass
class EpisodeRecord:
    """What an episode is and what happened in it: the examiner's view."""

    task: Task
    reference: Trajectory
    task_seed: int
    scene_seed: int
    tracker: SuccessTracker
    start: dict
    pushes: list[Push]
    q: list[np.ndarray] = field(default_factory=list)  # the measured configuration, every step
    robot: object = None
    safety: SafetyMeter | None = None  # joint limits and energy, every step


class WolfVLAEnv(gym.Env):
    metadata = {"render_modes": ["rgb_array"], "render_fps": 33}

    def __init__(self, family: str = "walk_forward", split: str = "eval", horizon: str | None = None,
                 distractors: bool = False, instruction_mode: str = "tagged", image: str = "on",
                 state: str = "full", start: StartPerturbation = StartPerturbation(),
                 push: PushConfig = PushConfig(), time_limit_factor: float = 1.5,
                 references: ReferenceCache | None = None, criteria: SuccessCriteria = SuccessCriteria(),
                 render_mode: str | None = "rgb_array", camera_every: int = 1):
        from wolfvla.ocp import SKILLS

        if family not in SKILLS:
            raise ValueError(f"unknown task family {family!r}; families are {list(SKILLS)}")
        if instruction_mode not in INSTRUCTION_MODES:
            raise ValueError(f"unknown instruction mode {instruction_mode!r}; modes are {INSTRUCTION_MODES}")
        if image not in IMAGE_MODES:
            raise ValueError(f"unknown image mode {image!r}; modes are {IMAGE_MODES}")
        if int(camera_every) != camera_every or camera_every < 1:
            raise ValueError(f"camera_every is a whole number of control steps >= 1; got {camera_every!r}")
        self.family, self.split, self.horizon, self.distractors = family, split, horizon, distractors
        self.instruction_mode, self.image_mode, self.state_mode = instruction_mode, image, state
        self.start, self.push = start, push
        self.render_mode = render_mode
        # control steps between ego frames; the steps between repeat the last frame (a camera
        # at 33.33 / camera_every Hz). The examiner sets it to a policy's own image period
        # (``Policy.image_every``) so that frames no policy reads are never rendered: the
        # camera costs most of a step (benchmarks/results/env_speed.md)
        self.camera_every = int(camera_every)
        self._last_image = None
        self.time_limit_factor = time_limit_factor
        self.references = references if references is not None else ReferenceCache()
        self.criteria = criteria
        self.observation_space = gym.spaces.Dict({
            "state": gym.spaces.Box(-np.inf, np.inf, (state_dim(state),), np.float64),
            "image": gym.spaces.Box(0, 255, (*rh5.EGO_IMAGE_SIZE, 3), np.uint8),
            "instruction": gym.spaces.Text(max_length=512, min_length=0, charset=string.printable),
        })
        self.action_space = gym.spaces.Box(-np.pi, np.pi, (ACTION_DIM,), np.float64)
        self.world = None
        self.camera = None
        self._episode: EpisodeRecord | None = None
        self._black = np.zeros((*rh5.EGO_IMAGE_SIZE, 3), np.uint8)
        self._black.flags.writeable = False

    # -- gymnasium -------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """``seed`` draws the episode (its scene, start pose and pushes, and its motion
        unless ``options["task_seed"]`` names the motion's seed); ``options`` may also
        set ``horizon`` and ``distractors``."""
        super().reset(seed=seed)
        options = dict(options or {})
        scene_seed = int(seed if seed is not None else self.np_random.integers(2**31))
        horizon = options.get("horizon", self.horizon)
        distractors = options.get("distractors", self.distractors)
        task, reference, task_seed = evaluation_task(
            self.family, int(options.get("task_seed", scene_seed)), horizon, distractors, self.references,
            self.split, scene_seed=scene_seed)
        robot = build_robot(task.scene)  # every episode has its own scene
        if self.camera is not None:
            self.camera.close()
        self.world = World(robot)
        self.camera = EgoCamera(self.world.model) if self.image_mode == "on" else None
        self._last_image = None
        rng = np.random.default_rng([scene_seed, 7])
        q0, offsets = perturbed_start(robot, reference.q[0], rng, self.start)
        self.world.reset(q0, np.zeros(robot.pin_model.nv))
        self._episode = EpisodeRecord(task, reference, task_seed, scene_seed,
                                      SuccessTracker(robot, reference, self.criteria), offsets,
                                      push_schedule(self.push, rng, reference.knots), [q0], robot,
                                      SafetyMeter(self.world))
        self.steps = 0
        self.time_limit = int(self.time_limit_factor * reference.knots) + 33
        self.instruction = self._instruction(task, scene_seed)
        return self._observation(), self._info()

    def step(self, action):
        if self.world is None:
            raise RuntimeError("call reset() before step()")
        action = np.asarray(action, dtype=float)
        if action.shape != (ACTION_DIM,):
            raise ValueError(f"an action is {ACTION_DIM} delta joint targets; got shape {action.shape}")
        if not all_finite(action):
            raise ValueError("the action contains NaN or infinite values")
        episode, world = self._episode, self.world
        if episode.pushes:  # else no force ever acts (each episode's World starts with none)
            world.push(rh5.TORSO_BODY, self._push_force())
        world.step(world.joint_positions() + action)  # targets_from_action, the action checked above
        self.steps += 1
        q, v = world.state()
        episode.q.append(q)
        episode.safety.update()
        tracker = episode.tracker
        tracker.update(q, v)
        terminated = tracker.succeeded or tracker.fell
        truncated = not terminated and self.steps >= self.time_limit
        if truncated:
            tracker.finish()
        return self._observation(q, v), float(tracker.succeeded), terminated, truncated, self._info()

    def render(self):
        if self.camera is None:
            self.camera = EgoCamera(self.world.model)
        return self.camera.render(self.world.data)

    def close(self):
        if self.camera is not None:
            self.camera.close()
            self.camera = None

    def episode_record(self) -> EpisodeRecord:
        """The examiner's view of the current episode (task, reference, seeds, trace).
        The benchmark reads it to score; it never reaches a policy."""
        if self._episode is None:
            raise RuntimeError("no episode yet: call reset()")
        return self._episode

    # -- parts -----------------------------------------------------------------------------
    def _push_force(self) -> np.ndarray | None:
        for push in self._episode.pushes:
            if push.step <= self.steps < push.step + push.steps:
                return np.array(push.force)
        return None

    def _instruction(self, task: Task, seed: int) -> str:
        if self.instruction_mode == "empty":
            return ""
        text = instruct(task, seed, paraphrase_rate=0.0)["instruction"]
        if self.instruction_mode == "paraphrased":
            text = paraphrase(text, task, np.random.default_rng(seed), "eval")
        elif self.instruction_mode == "stripped":
            text = strip_tags(text)
        return text

    def _observation(self, q: np.ndarray | None = None, v: np.ndarray | None = None) -> dict:
        if q is None:
            q, v = self.world.state()
        if self.camera is None:
            image = self._black
        elif self.steps % self.camera_every == 0 or self._last_image is None:
            image = self._last_image = self.camera.render(self.world.data)
        else:  # a copy: gymnasium's users keep what a step returns
            image = self._last_image.copy()
        return {"state": state_observation(q, v, self.state_mode), "image": image,
                "instruction": self.instruction}

    def _info(self) -> dict:
        return {"is_success": bool(self._episode.tracker.succeeded)}
