"""Instruction templates per task family, filled from a task's scene and parameters.

``{obj}`` is the target ("red box"), ``{dist}`` the DIST-tagged spatial information,
``{height}`` the HEIGHT-tagged height; templates with ``{height}`` are used only when
the height differs from the default (``HEIGHT_DEFAULTS``), as in the paper.
"""

from __future__ import annotations

import math

import numpy as np

from wolfvla.instructions.tags import degrees, metres, numbers, signed_angle, tag
from wolfvla.scene.tasks import STANDOFF, Task

NOUNS = {
    "box": "box", "cylinder": "cylinder", "sphere": "sphere", "ground_marker": "ground marker",
    "single_staircase": "staircase", "double_staircase": "double staircase",
}
HEIGHT_DEFAULTS = {"stairs_up": 0.10, "stairs_up_down": 0.10, "squat": 0.90}

TEMPLATES: dict[str, list[str]] = {
    "walk_forward": [
        "Walk forward to the {obj} {dist} ahead of you and stop in front of it.",
        "Go straight to the {obj}, {dist} in front of you.",
        "Approach the {obj} that is {dist} ahead.",
        "Walk to the {obj} {dist} away.",
    ],
    "side_walk": [
        "Side-step until the {obj} is straight ahead; it is {dist}.",
        "Walk sideways, without turning, until you face the {obj} {dist}.",
        "Move laterally to line up with the {obj}, {dist}.",
    ],
    "stairs_up": [
        "Walk to the {obj} {dist} ahead and climb its three steps.",
        "Go to the {obj} {dist} in front of you and walk up to the top.",
        "Climb the {obj} that starts {dist} ahead.",
    ],
    "stairs_up_down": [
        "Walk to the {obj} {dist} ahead, climb over it and come down the other side.",
        "Go up the {obj} {dist} in front of you and down again to the floor.",
        "Cross the {obj} starting {dist} ahead: three steps up, three steps down.",
    ],
    "turn": [
        "Turn around to face the {obj} behind you, {dist}.",
        "Turn in place until the {obj} is in front of you; it is {dist}.",
        "Rotate on the spot toward the {obj}, {dist}.",
    ],
    "squat": [
        "Squat down in front of the {obj} and stand up again.",
        "Crouch facing the {obj} {dist} ahead, then rise.",
        "Bend your knees to squat while looking at the {obj}, then stand back up.",
    ],
    "walk_around": [
        "Walk to the {obj} {dist}.",
        "Go to the {obj}; it is {dist}.",
        "Find the {obj} {dist} and walk up to it.",
    ],
}
HEIGHT_TEMPLATES: dict[str, list[str]] = {
    "stairs_up": [
        "Walk to the {obj} {dist} ahead and climb its three steps of {height}.",
        "Go to the {obj} {dist} in front of you and climb its {height} steps.",
    ],
    "stairs_up_down": [
        "Walk to the {obj} {dist} ahead and cross it, steps of {height} up and down.",
        "Climb the {height} steps of the {obj} {dist} ahead and descend on the other side.",
    ],
    "squat": [
        "Squat in front of the {obj} {dist} ahead, lowering your hips to {height}, then stand up.",
        "Crouch down to {height} facing the {obj}, then rise again.",
    ],
}


def spatial_content(task: Task) -> str:
    """The DIST content: how far / where the target is, from the robot's start."""
    target, family, p = task.scene.target, task.family, task.params
    if family in ("walk_forward", "squat"):
        return metres(math.hypot(target.x, target.y))
    if family == "side_walk":
        return f"{metres(abs(target.y))} to your {'left' if target.y > 0 else 'right'}"
    if family in ("stairs_up", "stairs_up_down"):
        return metres(p["distance"])
    if family == "turn":
        return degrees(math.atan2(target.y, target.x))
    if family == "walk_around":
        return f"{metres(math.hypot(target.x, target.y))} away, {degrees(math.atan2(target.y, target.x))}"
    raise ValueError(f"unknown task family {family!r}")


def height_value(task: Task) -> float | None:
    """The stepping or squat height when it differs from the family's default, else None."""
    p = task.params
    value = p.get("rise") if task.family in ("stairs_up", "stairs_up_down") else p.get("height")
    default = HEIGHT_DEFAULTS.get(task.family)
    if value is None or default is None or abs(float(value) - default) < 0.005:
        return None
    return float(value)


def describe_target(task: Task) -> str:
    return f"{task.scene.target.colour} {NOUNS[task.scene.target.type]}"


def templates_for(task: Task) -> tuple[list[str], float | None]:
    height = height_value(task)
    if height is not None:
        return HEIGHT_TEMPLATES[task.family], height
    return TEMPLATES[task.family], None


def render(template: str, task: Task, height: float | None) -> str:
    obj = describe_target(task)
    return template.format(obj=obj, a_obj=("an " if obj[0] in "aeiou" else "a ") + obj,
                           dist=tag("DIST", spatial_content(task)),
                           height=tag("HEIGHT", metres(height)) if height is not None else "")


def instruction(task: Task, rng: np.random.Generator) -> tuple[str, int]:
    """A tagged instruction for the task and the index of the template it used."""
    options, height = templates_for(task)
    index = int(rng.integers(len(options)))
    return render(options[index], task, height), index


def read_spatial(family: str, dist: str) -> dict:
    """Back from a DIST content to numbers: distance [m], lateral [m], angle [rad]."""
    values = numbers(dist)
    if family in ("walk_forward", "squat", "stairs_up", "stairs_up_down"):
        return {"distance": values[0]}
    if family == "side_walk":
        return {"lateral": values[0] if "left" in dist else -values[0]}
    if family == "turn":
        return {"angle": math.radians(signed_angle(dist))}
    if family == "walk_around":
        distance, angle_part = dist.split(",", 1)
        return {"distance": numbers(distance)[0], "angle": math.radians(signed_angle(angle_part))}
    raise ValueError(f"unknown task family {family!r}")


def goal_from_spatial(family: str, spatial: dict) -> dict:
    """Skill-parameter view of parsed tags (the walk ends STANDOFF before the target)."""
    if family == "walk_forward":
        return {"distance": spatial["distance"] - STANDOFF}
    if family == "walk_around":
        r = spatial["distance"] - STANDOFF
        return {"x": r * math.cos(spatial["angle"]), "y": r * math.sin(spatial["angle"])}
    return dict(spatial)
