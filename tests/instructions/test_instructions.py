"""Instructions: well-formed tags carrying the episode's values, paraphrase sets, stripping."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wolfvla.instructions import find_tags, instruct, paraphrase, read_spatial, strip_tags, well_formed
from wolfvla.instructions.paraphrase import FRAMES, SYNONYMS
from wolfvla.instructions.templates import HEIGHT_DEFAULTS, goal_from_spatial
from wolfvla.ocp import SKILLS
from wolfvla.scene import sample_task
from wolfvla.scene.tasks import STANDOFF


def tasks(family, n=25, split="train"):
    return [sample_task(family, seed, split) for seed in range(n)]


@pytest.mark.parametrize("family", sorted(SKILLS))
def test_tags_are_well_formed_and_equal_the_episode_parameters(family):
    for seed, task in enumerate(tasks(family)):
        text = instruct(task, seed)["instruction"]
        assert well_formed(text), text
        found = find_tags(text)
        target = task.scene.target
        if "DIST" in found:
            spatial = read_spatial(family, found["DIST"][0])
            if family in ("walk_forward", "squat", "walk_around"):
                assert spatial["distance"] == pytest.approx(math.hypot(target.x, target.y), abs=0.006)
            if family in ("stairs_up", "stairs_up_down"):
                assert spatial["distance"] == pytest.approx(task.params["distance"], abs=0.006)
            if family == "side_walk":
                assert spatial["lateral"] == pytest.approx(target.y, abs=0.006)
            if family in ("turn", "walk_around"):
                assert spatial["angle"] == pytest.approx(math.atan2(target.y, target.x), abs=math.radians(0.6))
        else:
            assert family == "squat"  # some squat templates name no distance
        height = task.params.get("rise", task.params.get("height"))
        if family in HEIGHT_DEFAULTS and abs(height - HEIGHT_DEFAULTS[family]) >= 0.005:
            (content,) = found["HEIGHT"]
            assert float(content.split()[0]) == pytest.approx(height, abs=0.006)
        else:
            assert "HEIGHT" not in found


def test_parsed_tags_give_the_walk_goal():
    task = sample_task("walk_around", 4)
    spatial = read_spatial("walk_around", find_tags(instruct(task, 0)["instruction"])["DIST"][0])
    goal = goal_from_spatial("walk_around", spatial)
    assert (goal["x"], goal["y"]) == pytest.approx((task.params["x"], task.params["y"]), abs=0.02)
    assert STANDOFF > 0


def test_instructions_are_deterministic():
    task = sample_task("stairs_up", 2)
    assert instruct(task, 5) == instruct(task, 5)
    assert len({instruct(task, s)["instruction"] for s in range(20)}) > 3  # several variants


def test_evaluation_paraphrases_never_occur_in_training_text():
    train, evaluation = set(), set()
    for family in SKILLS:
        for seed, task in enumerate(tasks(family, 20)):
            for k in range(4):
                train.add(instruct(task, 100 * seed + k, paraphrase_rate=0.5)["instruction"])
            base = instruct(task, seed, paraphrase_rate=0.0)["instruction"]
            for k in range(4):
                evaluation.add(paraphrase(base, task, np.random.default_rng(1000 * seed + k), "eval"))
    assert not train & evaluation
    eval_only = {w for words in SYNONYMS["eval"].values() for w in words} | {
        f.split("{")[0].strip() for f in FRAMES["eval"] if f.split("{")[0].strip()}
    for text in train:
        for phrase in eval_only:
            assert phrase not in text, (phrase, text)


def test_paraphrases_keep_the_tags():
    task = sample_task("stairs_up_down", 9)
    text = instruct(task, 0, paraphrase_rate=0.0)["instruction"]
    for split in ("train", "eval"):
        for k in range(10):
            out = paraphrase(text, task, np.random.default_rng(k), split)
            assert well_formed(out)
            assert find_tags(out) == find_tags(text) or sorted(sum(find_tags(out).values(), [])) == sorted(
                sum(find_tags(text).values(), []))


def test_strip_tags_removes_spatial_information():
    text = "Walk to the red box <DIST>1.20 m</DIST> ahead and climb its three steps of <HEIGHT>0.14 m</HEIGHT>."
    assert strip_tags(text) == "Walk to the red box ahead and climb its three steps."
    assert strip_tags("Go to the cube; it is <DIST>2.51 m away, 140 degrees right</DIST>.") == "Go to the cube."
    assert not find_tags(strip_tags(text)) and well_formed(strip_tags(text))
