"""Train/evaluation split over object-colour combinations (the paper's protocol).

Each target type holds out one colour, a different one per type; those six
combinations appear only in evaluation scenes (as targets), never in training scenes
(neither as targets nor as distractors), although every type and every colour is
seen in training on its own.
"""

from __future__ import annotations

from wolfvla.scene.objects import COLOURS, TARGET_TYPES

SPLITS = ("train", "eval")
_COLOURS = tuple(COLOURS)
HELD_OUT: frozenset[tuple[str, str]] = frozenset(
    (kind, _COLOURS[(i + 1) % len(_COLOURS)]) for i, kind in enumerate(TARGET_TYPES)
)


def check_split(split: str) -> str:
    if split not in SPLITS:
        raise ValueError(f"unknown split {split!r}; splits are {SPLITS}")
    return split


def allowed(kind: str, colour: str, split: str, as_target: bool = True) -> bool:
    """May (kind, colour) appear in a scene of this split (as target or distractor)?"""
    held = (kind, colour) in HELD_OUT
    if check_split(split) == "train":
        return not held
    return held if as_target else True


def target_colours(kind: str, split: str) -> list[str]:
    return [c for c in _COLOURS if allowed(kind, c, split)]
