"""The motion split: evaluation tasks use parameters no training task comes near."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wolfvla.ocp.skills import SKILLS
from wolfvla.scene.parameter_split import TOLERANCE, parameter_distance, region_of
from wolfvla.scene.tasks import GRID, HORIZON_EDGES, HORIZONS, PLACEMENTS, _main_quantity, _params_for, sample_task


@pytest.mark.parametrize("distance,region", [(0.25, "eval"), (0.21, None), (0.3, "eval"), (0.36, None),
                                             (0.4, None), (0.5, "train"), (0.7, "eval"), (0.79, None)])
def test_bands_alternate_with_margins(distance, region):
    """walk_forward: 0.2 m bands from 0, a quarter band empty on each side of an edge."""
    assert region_of("walk_forward", {"distance": distance}) == region


def test_checkerboard_over_several_parameters():
    base = {"distance": 0.75, "rise": 0.09, "tread": 0.295, "lateral": 0.0, "n_steps": 3}
    assert region_of("stairs_up", base) == "train"  # bands (0, 0, 0)
    assert region_of("stairs_up", {**base, "rise": 0.11}) == "eval"  # (0, 1, 0)
    assert region_of("stairs_up", {**base, "rise": 0.11, "tread": 0.325}) == "train"  # (0, 1, 1)
    assert region_of("side_walk", {"direction": "right", "distance": 0.5}) == "eval"  # -0.5 m: band -3
    assert parameter_distance("stairs_up", base, {**base, "rise": 0.11}) == pytest.approx(1.0)
    assert parameter_distance("stairs_up", base, {**base, "distance": 0.6}) == pytest.approx(0.5)


@pytest.mark.parametrize("family", list(SKILLS))
def test_sampled_tasks_lie_in_their_split_region(family):
    for horizon in HORIZONS:
        for seed in range(3):
            for split in ("train", "eval"):
                task = sample_task(family, 1000 * seed + 7, split, horizon=horizon)
                assert region_of(family, task.params) == split
                assert task.horizon == horizon


@pytest.mark.parametrize("family", list(SKILLS))
def test_horizon_edges_are_thirds_of_the_family_range(family):
    """Each family's horizon edges split the range of its main quantity over the
    placement grid's cells (centres and corners) into thirds, within 5 cm or 0.05 rad
    (the comments on HORIZON_EDGES state these ranges)."""
    placement, rng = PLACEMENTS[family], np.random.default_rng(0)
    hx, hy = (np.diff(placement.x)[0] / (2 * (GRID - 1)), np.diff(placement.y)[0] / (2 * (GRID - 1)))
    values = []
    for i in range(GRID):
        for j in range(GRID):
            if not placement.usable(i, j):
                continue
            cx, cy = placement.cell_position(i, j)
            for x, y in [(cx, cy)] + [(cx + a * hx, cy + b * hy) for a in (-1, 1) for b in (-1, 1)]:
                x, y = float(np.clip(x, *placement.x)), float(np.clip(y, *placement.y))
                params, _ = _params_for(family, x, y, rng)
                values.append(_main_quantity(family, params))
    if family == "squat":  # the height is drawn in [0.85, 1.0], not placed
        values = [1.0968 - 1.0, 1.0968 - 0.85]
    low, high = min(values), max(values)
    thirds = (low + (high - low) / 3, low + 2 * (high - low) / 3)
    assert HORIZON_EDGES[family] == pytest.approx(thirds, abs=0.05), (low, high)
    if family == "turn":  # targets behind the robot: 130 to 180 degrees
        assert math.degrees(low) == pytest.approx(129.8, abs=0.5) and high == pytest.approx(math.pi, abs=1e-3)


def _protocol_tasks(preset):
    from wolfvla.benchmark.protocol import episode_specs, get_benchmark

    return [(s.family, sample_task(s.family, s.task_seed, "eval", horizon=s.horizon).params)
            for s in episode_specs(get_benchmark(preset)) if not s.distractors]


@pytest.mark.parametrize("preset", ["tiny", "small"])
def test_no_evaluation_task_is_near_a_training_task(preset):
    from wolfvla.benchmark.unseen import check_unseen, training_parameters
    from wolfvla.config import get_preset

    distances = check_unseen(_protocol_tasks(preset), training_parameters(get_preset(preset).dataset))
    assert min(distances) >= TOLERANCE


@pytest.mark.slow
def test_paper_protocol_is_unseen_by_the_paper_dataset():
    from wolfvla.benchmark.unseen import check_unseen, training_parameters
    from wolfvla.config import get_preset

    assert min(check_unseen(_protocol_tasks("paper"), training_parameters(get_preset("paper").dataset))) >= TOLERANCE


def test_the_check_fails_on_a_near_task():
    from wolfvla.benchmark.unseen import check_unseen

    with pytest.raises(ValueError, match="bands from a training task"):
        check_unseen([("squat", {"height": 0.90})], {"squat": [{"height": 0.905}]})
