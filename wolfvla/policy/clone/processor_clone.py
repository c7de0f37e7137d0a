"""The clone's inputs: the goal parsed from the instruction and the state features.

Features (all in the base frame): base height, roll and pitch, joint positions, all
velocities, the goal's offset and the heading error to it, the stair or squat height,
the task family (from the instruction's words). No vision.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from wolfvla.instructions.tags import find_tags, numbers
from wolfvla.instructions.templates import read_spatial
from wolfvla.ocp.skills import SKILLS
from wolfvla.scene.tasks import STANDOFF

FAMILIES = tuple(SKILLS)
BODY_DIM = 59  # body_state's columns
GOAL_OFFSET = slice(BODY_DIM, BODY_DIM + 4)  # features' columns of goal_in_base_frame


def family_from_instruction(text: str) -> str:
    """The task family an instruction asks for, from its words (templates and paraphrases)."""
    t = text.lower()
    if any(w in t for w in ("squat", "crouch", "bend your knees")):
        return "squat"
    if any(w in t for w in ("side-step", "sideways", "laterally", "shuffle")):
        return "side_walk"
    if "stair" in t:
        if any(w in t for w in ("double", "down", "descend", "cross", "other side", "far side")):
            return "stairs_up_down"
        return "stairs_up"
    if any(w in t for w in ("turn", "rotate", "pivot", "spin")):
        return "turn"
    if "degrees" in t:
        return "walk_around"
    return "walk_forward"


@dataclass(frozen=True)
class Goal:
    """Where the instruction sends the robot, in the frame of its start pose."""

    family: str
    x: float
    y: float
    heading: float
    height: float

    @classmethod
    def from_instruction(cls, text: str) -> "Goal":
        family = family_from_instruction(text)
        tags = find_tags(text)
        height = numbers(tags["HEIGHT"][0])[0] if "HEIGHT" in tags else 0.0
        spatial = read_spatial(family, tags["DIST"][0]) if "DIST" in tags else {}
        x = y = heading = 0.0
        if family == "walk_forward":
            x = spatial.get("distance", STANDOFF) - STANDOFF
        elif family == "side_walk":
            y = spatial.get("lateral", 0.0)
        elif family in ("stairs_up", "stairs_up_down"):
            x = spatial.get("distance", 0.0)
        elif family == "turn":
            heading = spatial.get("angle", math.pi)
        elif family == "walk_around":
            r = spatial.get("distance", STANDOFF) - STANDOFF
            heading = spatial.get("angle", 0.0)
            x, y = r * math.cos(heading), r * math.sin(heading)
        return cls(family, x, y, heading, height)


def _roll_pitch_yaw(state: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    qx, qy, qz, qw = state[:, 3], state[:, 4], state[:, 5], state[:, 6]
    roll = np.arctan2(2 * (qw * qx + qy * qz), 1 - 2 * (qx * qx + qy * qy))
    pitch = np.arcsin(np.clip(2 * (qw * qy - qz * qx), -1, 1))
    yaw = np.arctan2(2 * (qw * qz + qx * qy), 1 - 2 * (qy * qy + qz * qz))
    return roll, pitch, yaw


def goal_in_base_frame(state: np.ndarray, goal: Goal) -> np.ndarray:
    """[N, 4]: the goal's offset in the base frame (x, y) and the sine and cosine of the
    heading error: how far the task still is, which needs the world pose (N x 63 states)."""
    state = np.atleast_2d(state)
    _, _, yaw = _roll_pitch_yaw(state)
    dx, dy = goal.x - state[:, 0], goal.y - state[:, 1]
    c, s = np.cos(yaw), np.sin(yaw)
    error = goal.heading - yaw
    return np.stack([c * dx + s * dy, -s * dx + c * dy, np.sin(error), np.cos(error)], axis=1)


def body_state(state: np.ndarray) -> np.ndarray:
    """[N, 59] the state without where the robot is in the world: base height, roll, pitch,
    the joints and the velocities (no x, y or yaw; N x 63 states)."""
    state = np.atleast_2d(state)
    roll, pitch, _ = _roll_pitch_yaw(state)
    return np.column_stack([state[:, 2], roll, pitch, state[:, 7:32], state[:, 32:63]]).astype(np.float32)


def features(state: np.ndarray, goal: Goal) -> np.ndarray:
    """The clone's inputs for a batch of states (N x 63) and one goal: the body's state,
    the goal's offset in the base frame, the squat height and the family."""
    state = np.atleast_2d(state)
    family = np.zeros((len(state), len(FAMILIES)))
    family[:, FAMILIES.index(goal.family)] = 1.0
    return np.column_stack([
        body_state(state), goal_in_base_frame(state, goal), np.full(len(state), goal.height), family,
    ]).astype(np.float32)
