"""Offline paraphrases of the instructions (the paper used GPT-4o; nothing here calls a
network): synonyms, politeness frames, and sentence frames that reorder the clauses.

Two disjoint sets: ``train`` paraphrases augment the training text; ``eval``
paraphrases use their own synonyms, frames and reordered sentences, none of which
appears in any training instruction, for the "instruction paraphrasing" ablation.
Tags and their contents are never touched.
"""

from __future__ import annotations

import re

import numpy as np

from wolfvla.instructions.tags import _TAG_RE, find_tags
from wolfvla.instructions.templates import height_value, render
from wolfvla.scene.tasks import Task

SYNONYMS = {
    "train": {
        "walk": ["go", "move"], "Walk": ["Go", "Move"], "stop": ["halt"], "ahead": ["in front"],
        "Approach": ["Head to"], "climb": ["go up"], "Climb": ["Go up"], "Turn": ["Spin"],
        "box": ["cube"], "sphere": ["ball"], "cylinder": ["column"], "staircase": ["stairs"],
    },
    "eval": {
        "walk": ["stroll", "proceed"], "Walk": ["Stroll", "Proceed"], "stop": ["come to rest"],
        "ahead": ["up front"], "Approach": ["Make your way to"], "climb": ["ascend"],
        "Climb": ["Ascend"], "Turn": ["Pivot"], "box": ["crate"], "sphere": ["orb"],
        "cylinder": ["pillar"], "staircase": ["flight of stairs"],
    },
}
FRAMES = {
    "train": ["{s}", "Please {l}", "Your task: {s}", "{s} Thank you."],
    "eval": ["I would like you to {l}", "Next up, {l}", "Kindly {l}", "Here is what to do: {s}"],
}
# Sentence frames that lead with the target and its position (eval only).
EVAL_FRAMES: dict[str, list[str]] = {
    "walk_forward": ["There is {a_obj} {dist} in front of you; make your way over and stop before it."],
    "side_walk": ["The {obj} sits {dist}; shuffle sideways until it is directly ahead."],
    "stairs_up": ["{dist} ahead stands {a_obj}: proceed there and ascend to its top."],
    "stairs_up_down": ["{dist} ahead stands {a_obj}: ascend it and descend on the far side."],
    "turn": ["{a_obj} waits {dist} of where you face; pivot to look at it."],
    "squat": ["Facing the {obj} {dist}, lower your body into a crouch and rise once more."],
    "walk_around": ["Somewhere {dist} lies {a_obj}: head over to it."],
}
EVAL_HEIGHT_FRAMES: dict[str, list[str]] = {
    "stairs_up": ["{dist} ahead stands {a_obj} with {height} steps: proceed there and ascend to its top."],
    "stairs_up_down": ["{dist} ahead stands {a_obj} with {height} steps: ascend it and descend on the far side."],
    "squat": ["Facing the {obj} {dist}, lower your hips to {height} in a crouch and rise once more."],
}


def _substitute(text: str, lexicon: dict[str, list[str]], rng: np.random.Generator, rate: float) -> str:
    """Swap words outside the tags for synonyms."""

    def swap(match):
        word = match.group(0)
        if word in lexicon and rng.random() < rate:
            choices = lexicon[word]
            return choices[int(rng.integers(len(choices)))]
        return word

    # re.split with the tag pattern gives [text, name, content, text, name, content, ..., text]
    parts = _TAG_RE.split(text)
    out = []
    for i in range(0, len(parts), 3):
        out.append(re.sub(r"[A-Za-z]+", swap, parts[i]))
        if i + 2 < len(parts):
            out.append(f"<{parts[i + 1]}>{parts[i + 2]}</{parts[i + 1]}>")
    return "".join(out)


def _frame(text: str, frames: list[str], rng: np.random.Generator) -> str:
    frame = frames[int(rng.integers(len(frames)))]
    lowered = text if text.startswith("<") else text[0].lower() + text[1:]
    return frame.format(s=text, l=lowered)


def paraphrase(text: str, task: Task, rng: np.random.Generator, split: str = "train") -> str:
    """A paraphrase of a tagged instruction from the split's paraphrase set."""
    if split not in SYNONYMS:
        raise ValueError(f"unknown paraphrase split {split!r}; use 'train' or 'eval'")
    if split == "eval" and rng.random() < 0.5:
        height = height_value(task)
        frames = EVAL_HEIGHT_FRAMES[task.family] if height is not None else EVAL_FRAMES[task.family]
        if "DIST" not in find_tags(text):  # a template without a distance (squat): keep it without
            frames = [f.replace(" {dist}", "") for f in frames]
        text = render(frames[int(rng.integers(len(frames)))], task, height)
        return text[0].upper() + text[1:] if not text.startswith("<") else text
    text = _substitute(text, SYNONYMS[split], rng, rate=0.7 if split == "eval" else 0.5)
    if split == "eval":
        # an eval paraphrase always carries at least one eval-only element: its frame
        return _frame(text, FRAMES["eval"], rng)
    return _frame(text, FRAMES["train"], rng)

