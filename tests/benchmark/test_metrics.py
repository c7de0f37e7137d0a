"""ROM per gait step, the protocol-wide normaliser and delta-ROM, against hand-computed cases."""

from __future__ import annotations

import numpy as np
import pytest

from wolfvla.benchmark.metrics import delta_rom, mu_sigma, rom_normaliser, step_roms, swing_windows
from wolfvla.benchmark.results import aggregate
from wolfvla.ocp.terrain import FlatGround


def test_swing_windows_are_runs_of_at_least_three_steps():
    swing = np.zeros((12, 2), bool)
    swing[2:6, 0] = True  # left: a 4-step swing
    swing[8:10, 1] = True  # right: 2 steps, a blip
    swing[7:12, 1] = True  # right: 5 steps to the end
    assert swing_windows(swing) == [(0, 2, 5), (1, 7, 11)]


def test_step_roms_take_the_swinging_legs_joint_over_each_swing(robot):
    """Lift the whole robot 5 cm for frames 3-7: both legs 'swing' there; the knees move
    by hand-set amounts inside and much more outside the window (ignored)."""
    q = np.tile(robot.standing_q, (11, 1))
    q[3:8, 2] += 0.05
    left, right = 7 + robot.joint_indices(["LLKnee", "LRKnee"])
    q[:, left] = [1.5, 0.6, 0.6, 0.2, 0.9, 0.5, 0.3, 0.6, 0.6, 0.0, 1.5]  # window 3..7: 0.2..0.9
    q[:, right] = [0.0, 0.6, 0.6, 0.6, 0.6, 0.1, 0.6, 0.6, 0.6, 1.5, 0.0]  # window: 0.1..0.6
    steps = step_roms(q, robot, FlatGround())
    assert steps["knee"] == pytest.approx([0.7, 0.5])
    assert steps["hip"] == pytest.approx([0.0, 0.0])


def test_a_squat_counts_once_per_leg(robot):
    q = np.tile(robot.standing_q, (5, 1))
    knee = 7 + robot.joint_indices(["LLKnee"])[0]
    q[:, knee] = [0.60, 0.61, 0.62, 0.61, 0.60]  # small: the sole stays below the swing height
    assert step_roms(q, robot, FlatGround())["knee"] == pytest.approx([0.02, 0.0])


def test_detected_swings_match_the_reference_contact_schedule(robot, small_trajectories):
    from wolfvla.benchmark.metrics import SWING_HEIGHT_M, sole_heights, swing_windows
    from wolfvla.ocp.feasibility import terrain_from_dict

    for family in ("walk_forward", "side_walk", "turn", "stairs_up"):
        traj = small_trajectories[family]
        detected = swing_windows(sole_heights(traj.q, robot, terrain_from_dict(traj.terrain)) > SWING_HEIGHT_M)
        planned = swing_windows(~traj.contacts)
        assert len(detected) == len(planned) == len(traj.footsteps), family
        for (leg_d, first_d, last_d), (leg_p, first_p, last_p) in zip(detected, planned):
            assert leg_d == leg_p and first_p <= first_d <= last_d <= last_p  # inside the planned swing


def test_normaliser_and_delta_rom_by_hand():
    steps = {"walk": {"hip": [0.3, 0.5], "knee": [1.0], "ankle": [0.2]},
             "squat": {"hip": [0.8], "knee": [0.4, 0.6], "ankle": [0.4]}}
    assert rom_normaliser(steps) == pytest.approx({"hip": 0.8, "knee": 1.0, "ankle": 0.4})
    assert mu_sigma([0.3, 0.5]) == pytest.approx((0.4, 0.1))
    assert delta_rom([0.5, 0.7], [0.3, 0.5], 0.8) == pytest.approx(100 * 0.2 / 0.8)
    assert np.isnan(delta_rom([], [0.3], 0.8))


def _record(family, success, actual_knee, reference_knee=(1.0, 1.0), soft=None):
    return {"family": family, "horizon": "S", "distractors": False, "success": success, "soft_success": soft,
            "fell": not success, "nearest_train_distance": 0.7,
            "rom_steps": {"hip": [0.5], "knee": list(actual_knee), "ankle": [0.3]},
            "rom_reference_steps": {"hip": [0.5], "knee": list(reference_knee), "ankle": [0.3]}}


def test_aggregate_scores_rom_on_successes_and_reports_all_episodes_beside():
    records = [_record("walk_forward", True, (0.9, 1.1)), _record("walk_forward", False, (0.2, 0.2)),
               _record("stairs_up", True, (1.0, 1.0), soft=1.0), _record("stairs_up", False, (1.0,), (1.0,), 1 / 3)]
    table = aggregate(records, {"hip": 0.5, "knee": 2.0, "ankle": 0.3}).set_index("family")
    assert table.loc["walk_forward", "success"] == pytest.approx(50.0)
    assert np.isnan(table.loc["walk_forward", "soft_success"])
    assert table.loc["stairs_up", "soft_success"] == pytest.approx(100 * (1 + 1 / 3) / 2)
    assert table.loc["walk_forward", "delta_knee"] == pytest.approx(0.0)  # successes: mean 1.0 = reference
    # all episodes: actual (0.9 + 1.1 + 0.2 + 0.2) / 4 = 0.6 against 1.0, over the normaliser 2.0
    assert table.loc["walk_forward", "delta_knee_all"] == pytest.approx(100 * 0.4 / 2.0)
    assert table.loc["walk_forward", "rom_knee_sigma"] == pytest.approx(0.1)
    only_failures = aggregate([_record("turn", False, (0.5,))], {"hip": 1, "knee": 1, "ankle": 1})
    assert np.isnan(only_failures.loc[0, "delta_knee"]) and only_failures.loc[0, "delta_knee_all"] == pytest.approx(50)
