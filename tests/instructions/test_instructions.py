"""Instructions: well-formed tags carrying the episode's values, paraphrase sets, stripping."""

from __future__ import annotations

import math
import re
from collections import Counter

import numpy as np
import pytest

from wolfvla.instructions import find_tags, instruct, paraphrase, read_spatial, strip_tags, well_formed
from wolfvla.instructions.paraphrase import EVAL_FRAMES, EVAL_HEIGHT_FRAMES, FRAMES, SYNONYMS
from wolfvla.instructions.templates import HEIGHT_DEFAULTS, HEIGHT_TEMPLATES, TEMPLATES, goal_from_spatial
from wolfvla.ocp import SKILLS
from wolfvla.scene import sample_task
from wolfvla.scene.tasks import STANDOFF

FAMILIES = sorted(SKILLS)
METRE_TOLERANCE = 0.005 + 1e-9  # tags write metres with 2 decimals
ANGLE_TOLERANCE = math.radians(0.5) + 1e-4  # ... and degrees with none (params keep 4 decimals)

# the fixed, parseable form of each family's DIST content, and of every HEIGHT content
_METRES = r"\d+\.\d\d m"
_DEGREES = r"\d+ degrees (?:left|right)"
DIST_FORMAT = {
    "walk_forward": _METRES, "squat": _METRES, "stairs_up": _METRES, "stairs_up_down": _METRES,
    "side_walk": _METRES + r" to your (?:left|right)", "turn": _DEGREES,
    "walk_around": _METRES + " away, " + _DEGREES,
}
HEIGHT_FORMAT = _METRES
TAG = re.compile(r"<(DIST|HEIGHT)>(.*?)</\1>")


def tasks(family, n=25, split="train"):
    return [sample_task(family, seed, split) for seed in range(n)]


def true_spatial(task) -> dict:
    """What the DIST tag must say, computed from the scene (target centre; stairs: first riser)."""
    target, family = task.scene.target, task.family
    distance, angle = math.hypot(target.x, target.y), math.atan2(target.y, target.x)
    if family in ("stairs_up", "stairs_up_down"):
        return {"distance": task.params["distance"]}
    return {"walk_forward": {"distance": distance}, "squat": {"distance": distance},
            "side_walk": {"lateral": target.y}, "turn": {"angle": angle},
            "walk_around": {"distance": distance, "angle": angle}}[family]


def true_height(task) -> float | None:
    """The HEIGHT a task's instruction must carry: its stair rise or squat height, unless default."""
    if task.family not in HEIGHT_DEFAULTS:
        return None
    value = task.params["rise" if task.family.startswith("stairs") else "height"]
    return None if abs(value - HEIGHT_DEFAULTS[task.family]) < 0.005 else value


def assert_spatial(parsed: dict, expected: dict):
    assert parsed.keys() == expected.keys()
    for key, value in expected.items():
        tolerance = ANGLE_TOLERANCE if key == "angle" else METRE_TOLERANCE
        assert parsed[key] == pytest.approx(value, abs=tolerance), key


@pytest.mark.parametrize("family", FAMILIES)
@pytest.mark.parametrize("rate", [0.0, 1.0])  # templates as they are, and train paraphrases of them
def test_tags_are_well_formed_and_equal_the_episode_parameters(family, rate):
    dist_seen = False
    for seed, task in enumerate(tasks(family)):
        text = instruct(task, seed, paraphrase_rate=rate)["instruction"]
        assert well_formed(text), text
        found = find_tags(text)
        assert set(found) <= {"DIST", "HEIGHT"}
        if family != "squat" or "DIST" in found:  # some squat templates name no distance
            (dist,) = found["DIST"]
            assert re.fullmatch(DIST_FORMAT[family], dist), dist
            assert_spatial(read_spatial(family, dist), true_spatial(task))
            dist_seen = True
        height = true_height(task)
        if height is None:
            assert "HEIGHT" not in found, text
        else:
            (content,) = found["HEIGHT"]
            assert re.fullmatch(HEIGHT_FORMAT, content), content
            assert float(content.split()[0]) == pytest.approx(height, abs=METRE_TOLERANCE)
    assert dist_seen  # squat too: some of its 25 instructions carry a distance


def test_tags_in_both_orders_are_found_in_order():
    text = "Climb the <HEIGHT>0.14 m</HEIGHT> steps <DIST>1.20 m</DIST> ahead, then <DIST>2.00 m</DIST> more."
    assert find_tags(text) == {"HEIGHT": ["0.14 m"], "DIST": ["1.20 m", "2.00 m"]}
    assert find_tags("No tags here.") == {}


@pytest.mark.parametrize("text", [
    "Walk <DIST>1.20 m ahead.",  # not closed
    "Walk 1.20 m</DIST> ahead.",  # not opened
    "Walk <DIST>1.20 m</HEIGHT> ahead.",  # closed by another tag
    "Walk <DIST><HEIGHT>0.12 m</HEIGHT></DIST> ahead.",  # nested
    "Walk <FAR>1.20 m</FAR> ahead.",  # not one of the tags
    "Walk <dist>1.20 m</dist> ahead.",  # tag names are upper case
])
def test_well_formed_rejects_broken_tags(text):
    assert not well_formed(text)


def test_well_formed_accepts_tagged_and_plain_text():
    assert well_formed("Walk <DIST>1.20 m</DIST> ahead; steps of <HEIGHT>0.12 m</HEIGHT>.")
    assert well_formed("Squat down in front of the red box and stand up again.")


@pytest.mark.parametrize("family", FAMILIES)
def test_parsed_tags_give_the_skill_goal(family):
    """The skill parameters read back from the DIST tag are the task's (up to the tag's rounding)."""
    for seed, task in enumerate(tasks(family, 40)):
        found = find_tags(instruct(task, seed)["instruction"])
        if "DIST" not in found:
            assert family == "squat"
            continue
        goal = goal_from_spatial(family, read_spatial(family, found["DIST"][0]))
        p = task.params
        if family == "walk_forward":
            # the target sits at most 0.15 m aside at >= 1.1 m: its distance exceeds the walk's
            # by <= 10.3 mm, plus 5 mm of rounding
            assert goal == {"distance": pytest.approx(p["distance"], abs=0.016)}
        elif family == "walk_around":
            r = math.hypot(p["x"], p["y"])  # the walk's length; the rounded angle moves its end
            tolerance = METRE_TOLERANCE + r * ANGLE_TOLERANCE
            assert goal.keys() == {"x", "y"}
            assert math.hypot(goal["x"] - p["x"], goal["y"] - p["y"]) <= tolerance, (goal, p)
            assert math.hypot(goal["x"], goal["y"]) + STANDOFF == pytest.approx(
                math.hypot(task.scene.target.x, task.scene.target.y), abs=METRE_TOLERANCE)
        elif family == "side_walk":
            sign = 1 if p["direction"] == "left" else -1
            assert goal == {"lateral": pytest.approx(sign * p["distance"], abs=METRE_TOLERANCE)}
        elif family == "turn":
            assert goal == {"angle": pytest.approx(p["angle"], abs=ANGLE_TOLERANCE)}
        elif family in ("stairs_up", "stairs_up_down"):
            assert goal == {"distance": pytest.approx(p["distance"], abs=METRE_TOLERANCE)}
        else:  # squat: the distance to the target it faces, not a skill parameter
            assert goal == {"distance": pytest.approx(math.hypot(task.scene.target.x, task.scene.target.y),
                                                      abs=METRE_TOLERANCE)}


@pytest.mark.parametrize("family", FAMILIES)
def test_instructions_are_deterministic(family):
    for seed in range(10):
        np.random.seed(seed)  # the global generator plays no part
        first = instruct(sample_task(family, seed), seed)
        np.random.seed(seed + 1)
        assert instruct(sample_task(family, seed), seed) == first
        for split in ("train", "eval"):
            task = sample_task(family, seed)
            assert (paraphrase(first["instruction"], task, np.random.default_rng(seed), split)
                    == paraphrase(first["instruction"], task, np.random.default_rng(seed), split))
    # and the seed matters: over 40 seeds one task gets every template of its family
    task = sample_task(family, 3)
    options = HEIGHT_TEMPLATES[family] if true_height(task) is not None else TEMPLATES[family]
    outputs = [instruct(task, s, paraphrase_rate=0.0) for s in range(40)]
    assert {o["template"] for o in outputs} == set(range(len(options)))
    assert len({o["instruction"] for o in outputs}) == len(options)
    assert not any(o["paraphrased"] for o in outputs)
    assert all(o["paraphrased"] for o in (instruct(task, s, paraphrase_rate=1.0) for s in range(10)))


def _phrases(values) -> set[str]:
    return {v.strip() for v in values if v.strip()}


def _literal_parts(frames, shortest: int = 1) -> set[str]:
    """The fixed text of frames (between their placeholders), ``shortest`` characters or longer."""
    return {part for frame in frames for part in _phrases(re.split(r"\{[a-z_]+\}", frame)) if len(part) >= shortest}


EVAL_SYNONYMS = _phrases(w for words in SYNONYMS["eval"].values() for w in words)
TRAIN_SYNONYMS = _phrases(w for words in SYNONYMS["train"].values() for w in words)
EVAL_FRAME_PARTS = _literal_parts(FRAMES["eval"])
EVAL_SENTENCE_PARTS = _literal_parts((f for frames in (*EVAL_FRAMES.values(), *EVAL_HEIGHT_FRAMES.values())
                                      for f in frames), shortest=8)  # not "with", " lies "
EVAL_ONLY = EVAL_SYNONYMS | EVAL_FRAME_PARTS | EVAL_SENTENCE_PARTS


def test_train_and_eval_paraphrase_sets_are_disjoint():
    assert SYNONYMS["train"].keys() == SYNONYMS["eval"].keys()  # both replace the same words
    for word in SYNONYMS["train"]:
        assert not set(SYNONYMS["train"][word]) & set(SYNONYMS["eval"][word]), word
    assert not TRAIN_SYNONYMS & EVAL_SYNONYMS
    assert not set(FRAMES["train"]) & set(FRAMES["eval"])
    assert not _literal_parts(FRAMES["train"]) & EVAL_FRAME_PARTS
    assert set(EVAL_FRAMES) == set(SKILLS) and set(EVAL_HEIGHT_FRAMES) == set(HEIGHT_TEMPLATES)
    # nothing eval-only is in a template, a train synonym or a train frame
    training_material = [t for ts in (*TEMPLATES.values(), *HEIGHT_TEMPLATES.values()) for t in ts]
    training_material += sorted(TRAIN_SYNONYMS) + FRAMES["train"]
    for phrase in sorted(EVAL_ONLY):
        for text in training_material:
            assert phrase not in text, (phrase, text)


def test_evaluation_paraphrases_never_occur_in_training_text():
    train, evaluation = set(), set()
    for family in SKILLS:
        for seed, task in enumerate(tasks(family, 20)):
            for k in range(4):
                train.add(instruct(task, 100 * seed + k, paraphrase_rate=0.5)["instruction"])
            base = instruct(task, seed, paraphrase_rate=0.0)["instruction"]
            for k in range(4):
                out = paraphrase(base, task, np.random.default_rng(1000 * seed + k), "eval")
                # every eval paraphrase carries at least one eval-only element
                assert any(phrase in out for phrase in EVAL_ONLY), out
                evaluation.add(out)
    assert len(train) > 200 and len(evaluation) > 200
    assert not train & evaluation
    for text in train:
        for phrase in EVAL_ONLY:
            assert phrase not in text, (phrase, text)


@pytest.mark.parametrize("split", ["train", "eval"])
@pytest.mark.parametrize("family", FAMILIES)
def test_paraphrases_keep_the_tags(family, split):
    changed = 0
    for seed, task in enumerate(tasks(family, 15)):
        text = instruct(task, seed, paraphrase_rate=0.0)["instruction"]
        for k in range(4):
            out = paraphrase(text, task, np.random.default_rng(100 * seed + k), split)
            assert well_formed(out), out
            changed += out != text
            before, after = find_tags(text), find_tags(out)
            assert after.get("HEIGHT") == before.get("HEIGHT"), (text, out)
            if family == "squat" and split == "eval":
                # its eval sentence frames name no distance (test_eval_paraphrases_keep_the_squat_distance)
                assert after.get("DIST") in (before.get("DIST"), None), (text, out)
            else:
                assert after == before, (text, out)
            if "DIST" in after:  # and the tags still read back as the task's numbers
                assert_spatial(read_spatial(family, after["DIST"][0]), true_spatial(task))
    assert changed >= (60 if split == "eval" else 30)  # eval paraphrases always differ from the template


def test_eval_paraphrases_keep_the_squat_distance():
    for seed, task in enumerate(tasks("squat", 15)):
        text = instruct(task, seed, paraphrase_rate=0.0)["instruction"]
        for k in range(4):
            out = paraphrase(text, task, np.random.default_rng(100 * seed + k), "eval")
            assert find_tags(out) == find_tags(text), (text, out)


def test_strip_tags_removes_spatial_information():
    text = "Walk to the red box <DIST>1.20 m</DIST> ahead and climb its three steps of <HEIGHT>0.14 m</HEIGHT>."
    assert strip_tags(text) == "Walk to the red box ahead and climb its three steps."
    assert strip_tags("Go to the cube; it is <DIST>2.51 m away, 140 degrees right</DIST>.") == "Go to the cube."
    assert strip_tags("Crouch down to <HEIGHT>0.97 m</HEIGHT> facing the green cylinder, then rise again.") == (
        "Crouch down facing the green cylinder, then rise again.")
    assert strip_tags("Turn to face the box behind you, <DIST>154 degrees right</DIST>.") == (
        "Turn to face the box behind you.")
    plain = "Squat down in front of the red box and stand up again."
    assert strip_tags(plain) == plain


INTRODUCERS = {"of", "to", "it", "is", "at"}  # the words strip_tags may take with a tag


def _words(text: str) -> list[str]:
    return re.findall(r"[A-Za-z-]+", text)


@pytest.mark.parametrize("family", FAMILIES)
def test_strip_tags_removes_exactly_the_tags(family):
    """Stripped: no tag, no number, and the words outside the tags in order, less only the
    word that introduced a tag."""
    for seed, task in enumerate(tasks(family, 15)):
        texts = [instruct(task, seed, paraphrase_rate=rate)["instruction"] for rate in (0.0, 1.0)]
        texts.append(paraphrase(texts[0], task, np.random.default_rng(seed), "eval"))
        for text in texts:
            stripped = strip_tags(text)
            assert not find_tags(stripped) and well_formed(stripped) and "<" not in stripped, stripped
            assert not re.search(r"\d", stripped), stripped
            assert strip_tags(stripped) == stripped
            outside, kept = _words(TAG.sub(" ", text)), _words(stripped)
            rest = iter(outside)
            assert all(word in rest for word in kept), (text, stripped)  # kept: outside's words in order
            removed = Counter(outside) - Counter(kept)
            # ... less only introducers, at most two ("it is") per tag
            assert set(removed) <= INTRODUCERS, (removed, text, stripped)
            assert sum(removed.values()) <= 2 * len(TAG.findall(text))
            assert stripped[-1] in ".!?", stripped
