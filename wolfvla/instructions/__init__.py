"""Natural-language task instructions with <DIST>/<HEIGHT> tags, paraphrases, tag stripping."""

from __future__ import annotations

import numpy as np

from wolfvla.instructions.paraphrase import paraphrase
from wolfvla.instructions.tags import find_tags, strip_tags, well_formed
from wolfvla.instructions.templates import instruction, read_spatial
from wolfvla.scene.tasks import Task

__all__ = ["altered", "find_tags", "instruction", "instruct", "paraphrase", "read_spatial", "strip_tags",
           "well_formed"]


def altered(text: str, mode: str) -> str:
    """An instruction as a language ablation's ``mode`` alters it: ``tagged`` as it is,
    ``stripped`` without its spatial tags, ``empty`` none (what a run of that mode trains
    on, and what a learner of that mode reads)."""
    if mode == "empty":
        return ""
    return strip_tags(text) if mode == "stripped" else text


def instruct(task: Task, seed: int, paraphrase_rate: float = 0.5) -> dict:
    """The training instruction of one episode, deterministic for the seed: a template,
    paraphrased (train set) with probability ``paraphrase_rate``."""
    rng = np.random.default_rng(seed)
    text, template = instruction(task, rng)
    paraphrased = bool(rng.random() < paraphrase_rate)
    if paraphrased:
        text = paraphrase(text, task, rng, "train")
    return {"instruction": text, "template": template, "paraphrased": paraphrased}
