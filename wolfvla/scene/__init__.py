"""Scenes: target objects and colours, placement grid, distractors, stairs, splits, MJCF."""

from wolfvla.scene.mjcf import build_model, build_robot
from wolfvla.scene.objects import COLOURS, TARGET_TYPES, SceneObject
from wolfvla.scene.spec import SceneSpec
from wolfvla.scene.splits import HELD_OUT
from wolfvla.scene.tasks import HORIZONS, Task, sample_task, scene_for_params

__all__ = [
    "COLOURS", "HELD_OUT", "HORIZONS", "TARGET_TYPES", "SceneObject", "SceneSpec", "Task",
    "build_model", "build_robot", "sample_task", "scene_for_params",
]
