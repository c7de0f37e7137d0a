"""Scenes: objects, colours, placements, distractors, splits, stairs, serialisation."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from wolfvla.ocp import SKILLS, make_skill
from wolfvla.scene import COLOURS, HELD_OUT, TARGET_TYPES, SceneSpec, build_model, sample_task
from wolfvla.scene.splits import allowed
from wolfvla.scene.tasks import GRID, PLACEMENTS, horizon_of


def test_six_types_six_colours_and_held_out_combinations():
    assert len(TARGET_TYPES) == 6 and len(COLOURS) == 6
    assert len(HELD_OUT) == 6
    assert {kind for kind, _ in HELD_OUT} == set(TARGET_TYPES)
    assert {colour for _, colour in HELD_OUT} == set(COLOURS)  # every colour seen in training


@pytest.mark.parametrize("family", sorted(SKILLS))
def test_splits_are_disjoint_in_object_colour_combinations(family):
    train = [sample_task(family, seed, "train", distractors=3) for seed in range(40)]
    evaluation = [sample_task(family, seed, "eval", distractors=3) for seed in range(40)]
    for task in train:
        for thing in task.scene.objects:
            assert thing.combination not in HELD_OUT
    for task in evaluation:
        assert task.scene.target.combination in HELD_OUT
    assert not ({t.scene.target.combination for t in train} & {t.scene.target.combination for t in evaluation})


def test_every_type_and_colour_combination_can_be_built():
    for kind in TARGET_TYPES:
        for colour in COLOURS:
            assert allowed(kind, colour, "train") != allowed(kind, colour, "eval")


@pytest.mark.parametrize("family", sorted(SKILLS))
def test_tasks_are_reproducible_and_fit_their_grid(family):
    a = sample_task(family, 7)
    b = sample_task(family, 7)
    assert a == b
    assert a != sample_task(family, 8)
    i, j = a.scene.grid_cell
    assert 0 <= i < GRID and 0 <= j < GRID
    placement = PLACEMENTS[family]
    x, y = placement.cell_position(i, j)
    half = (np.diff(placement.x)[0] / (2 * (GRID - 1)), np.diff(placement.y)[0] / (2 * (GRID - 1)))
    assert abs(a.scene.target.x - x) <= half[0] + 1e-4 and abs(a.scene.target.y - y) <= half[1] + 1e-4  # in the cell
    assert placement.x[0] - 1e-4 <= a.scene.target.x <= placement.x[1] + 1e-4
    make_skill(family, **a.params)  # the parameters are valid for the skill
    assert horizon_of(family, a.params) in ("S", "M", "L")


def test_scene_json_round_trip(tmp_path):
    task = sample_task("stairs_up_down", 3, distractors=2)
    path = task.scene.save(tmp_path / "scene.json")
    assert SceneSpec.load(path) == task.scene
    with pytest.raises(ValueError):
        SceneSpec.from_dict({"family": "walk_forward"})


def test_distractors_avoid_the_path_and_the_target():
    task = sample_task("walk_forward", 11, distractors=3)
    assert len(task.scene.distractors) == 3
    for thing in task.scene.distractors:
        assert thing.combination != task.scene.target.combination
        assert abs(thing.y) > 0.5 or thing.x < -0.5 or thing.x > task.scene.target.x + 0.5


def test_stairs_in_the_scene_equal_the_ocp_stairs():
    task = sample_task("stairs_up_down", 5)
    stairs = task.skill().staircase()
    assert task.scene.staircase == stairs
    model = build_model(task.scene)
    for i, (x0, x1, z) in enumerate(stairs.blocks()):
        geom = model.geom(f"target_step{i}")
        np.testing.assert_allclose(geom.size, [(x1 - x0) / 2, stairs.width / 2, z / 2], atol=1e-12)
        np.testing.assert_allclose(model.geom_pos[geom.id], [(x0 + x1) / 2, stairs.center_y, z / 2], atol=1e-12)


def test_scene_model_keeps_the_robot_state_size():
    model = build_model(sample_task("walk_around", 2, distractors=3).scene)
    assert model.nq == 32 and model.nv == 31 and model.nu == 25
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    mujoco.mj_step(model, data, 10)
    assert np.all(np.isfinite(data.qpos))
