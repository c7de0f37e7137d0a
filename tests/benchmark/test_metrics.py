"""Metric functions against hand-computed cases."""

from __future__ import annotations

import numpy as np
import pytest

from wolfvla.benchmark.metrics import SuccessTracker, delta_rom, rom
from wolfvla.benchmark.results import aggregate
from wolfvla.robot import rh5_constants as rh5


def test_rom_is_max_minus_min_averaged_over_legs(robot):
    q = np.tile(robot.standing_q, (5, 1))
    left, right = 7 + robot.joint_indices(["LLKnee", "LRKnee"])
    q[:, left] = [0.2, 0.9, 0.5, 0.3, 0.6]  # ROM 0.7
    q[:, right] = [0.6, 0.6, 0.1, 0.6, 0.6]  # ROM 0.5
    assert rom(q, robot)["knee"] == pytest.approx(0.6)
    assert rom(q, robot)["hip"] == pytest.approx(0.0)


def test_delta_rom_normalises_by_the_largest_reference_rom():
    reference = {"walk": {"hip": 0.4, "knee": 1.0, "ankle": 0.2}, "squat": {"hip": 0.8, "knee": 0.5, "ankle": 0.4}}
    actual = {"walk": {"hip": 0.5, "knee": 1.0, "ankle": 0.1}, "squat": {"hip": 0.8, "knee": 0.2, "ankle": 0.4}}
    d = delta_rom(actual, reference)
    assert d["walk"]["hip"] == pytest.approx(100 * 0.1 / 0.8)
    assert d["walk"]["knee"] == pytest.approx(0.0)
    assert d["squat"]["knee"] == pytest.approx(100 * 0.3 / 1.0)
    assert d["walk"]["ankle"] == pytest.approx(100 * 0.1 / 0.4)


def test_aggregate_rates_and_delta_rom():
    def record(family, success, soft, hip_actual):
        return {"family": family, "horizon": "S", "distractors": False, "success": success, "soft_success": soft,
                "fell": not success, "rom": {"hip": hip_actual, "knee": 1.0, "ankle": 0.3},
                "rom_reference": {"hip": 0.5, "knee": 1.0, "ankle": 0.3}}

    records = [record("walk_forward", True, None, 0.6), record("walk_forward", False, None, 0.4),
               record("stairs_up", True, 1.0, 0.5), record("stairs_up", False, 1 / 3, 0.5)]
    table = aggregate(records).set_index("family")
    assert table.loc["walk_forward", "success"] == pytest.approx(50.0)
    assert np.isnan(table.loc["walk_forward", "soft_success"])
    assert table.loc["stairs_up", "soft_success"] == pytest.approx(100 * (1 + 1 / 3) / 2)
    assert table.loc["walk_forward", "delta_hip"] == pytest.approx(0.0)  # mean 0.5 = reference


def test_soft_success_counts_the_stairs_reached(robot, small_trajectories):
    """Replaying the reference's own states reaches every level; stopping halfway, some."""
    from wolfvla.scene.mjcf import build_robot
    from wolfvla.sim.execute import scene_robot

    traj = small_trajectories["stairs_up_down"]
    model, _ = scene_robot(traj)
    full = SuccessTracker(model, traj)
    for q, v in zip(traj.q, traj.v):
        full.update(q, v)
    assert full.soft_success == pytest.approx(1.0) and full.succeeded
    half = SuccessTracker(model, traj)
    first_level_done = None
    for k, (q, v) in enumerate(zip(traj.q, traj.v)):
        half.update(q, v)
        if half.reached == 1:
            first_level_done = k
            break
    assert first_level_done is not None
    assert half.soft_success == pytest.approx(1 / len(half.levels)) and not half.succeeded
    assert build_robot is not None and rh5.NU == 25
