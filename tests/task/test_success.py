"""Success that holds: the goal must count (met upright and still) and then hold."""

from __future__ import annotations

import json

import numpy as np
import pinocchio as pin
import pytest

from wolfvla.sim.execute import scene_robot
from wolfvla.task.success import SuccessCriteria, SuccessTracker


def _feed(tracker, states):
    for q, v in states:
        tracker.update(q, v)
    return tracker


def _reference_states(traj, extra_still: int = 0):
    states = list(zip(traj.q, traj.v))
    return states + [(traj.q[-1], np.zeros_like(traj.v[-1]))] * extra_still


@pytest.fixture(scope="module")
def walk(small_trajectories):
    traj = small_trajectories["walk_forward"]
    return traj, scene_robot(traj)[0]


def test_success_needs_the_dwell(walk):
    traj, robot = walk
    tracker = _feed(SuccessTracker(robot, traj), _reference_states(traj))
    counted = tracker.goal_counted_at
    assert counted is not None and not tracker.succeeded  # the reference's own end is < 1 s after
    assert tracker.steps - counted < tracker.dwell_steps == 33
    _feed(tracker, _reference_states(traj, 40)[-40:])
    assert tracker.succeeded and not tracker.fell


def test_meeting_the_goal_then_falling_fails(walk):
    traj, robot = walk
    tracker = _feed(SuccessTracker(robot, traj), _reference_states(traj))
    assert tracker.goal_counted_at is not None
    fallen = traj.q[-1].copy()
    fallen[2] = 0.3
    _feed(tracker, [(fallen, traj.v[-1])] * 40)
    assert tracker.fell and not tracker.finish()


def test_sagging_after_the_goal_breaks_the_hold(walk):
    """Starting to collapse (base 12 cm low, not yet fallen) is not holding the goal."""
    traj, robot = walk
    tracker = _feed(SuccessTracker(robot, traj), _reference_states(traj))
    sagging = traj.q[-1].copy()
    sagging[2] -= 0.12
    _feed(tracker, [(sagging, np.zeros_like(traj.v[-1]))] * 40)
    assert not tracker.fell and tracker.holding_since is None and not tracker.finish()


def test_leaving_the_goal_resets_the_hold_and_the_end_of_the_episode_decides(walk):
    traj, robot = walk
    away = traj.q[-1].copy()
    away[0] += 0.3
    still = np.zeros_like(traj.v[-1])
    tracker = _feed(SuccessTracker(robot, traj), _reference_states(traj) + [(away, still)] * 5)
    assert tracker.holding_since is None and not tracker.succeeded
    _feed(tracker, [(traj.q[-1], still)] * 10)  # back at the goal; the episode ends 10 steps later
    assert not tracker.succeeded and tracker.holding_since is not None
    assert tracker.finish()  # held until the end without a fall


def test_walks_check_the_final_heading(walk):
    traj, robot = walk
    turned = traj.q[-1].copy()
    rotation = pin.utils.rpyToMatrix(0, 0, np.radians(30)) @ pin.Quaternion(turned[3:7]).toRotationMatrix()
    turned[3:7] = pin.Quaternion(rotation).coeffs()
    tracker = _feed(SuccessTracker(robot, traj), [(turned, np.zeros_like(traj.v[-1]))] * 50)
    assert tracker.goal_counted_at is None and not tracker.finish()


def test_the_end_state_says_how_far_from_the_goal_an_upright_failure_stopped(walk):
    """An episode that ends 0.3 m past the goal, still, records 0.3 m and no drop; one that
    ends at the goal while moving records that it was not still."""
    traj, robot = walk
    assert SuccessTracker(robot, traj).end_state() is None
    away = traj.q[-1].copy()
    away[0] += 0.3
    still = np.zeros_like(traj.v[-1])
    end = _feed(SuccessTracker(robot, traj), [(traj.q[-1], still)] * 3 + [(away, still)] * 3).end_state()
    at_goal = _feed(SuccessTracker(robot, traj), [(traj.q[-1], still)]).end_state()
    assert end["goal_distance_m"] == pytest.approx(at_goal["goal_distance_m"] + 0.3, abs=0.02)
    assert at_goal["goal_distance_m"] < 0.05 and end["still"] and abs(end["base_drop_m"]) < 0.02
    assert end["heading_error_deg"] < 1.0 and end["heading_offset_deg"] == pytest.approx(at_goal["heading_offset_deg"])
    ahead, left = np.subtract(end["goal_offset_m"], at_goal["goal_offset_m"])  # the goal faces +x here
    assert ahead == pytest.approx(0.3, abs=0.02) and abs(left) < 0.02
    moving = still.copy()
    moving[0] = 0.3
    assert not _feed(SuccessTracker(robot, traj), [(traj.q[-1], moving)]).end_state()["still"]


def test_the_end_state_of_a_squat_says_it_squatted_in_plain_json(small_trajectories):
    traj = small_trajectories["squat"]
    end = _feed(SuccessTracker(scene_robot(traj)[0], traj), _reference_states(traj)).end_state()
    assert end["squatted"] is True and abs(end["base_drop_m"]) < 0.03
    json.dumps(end)  # an episode record's field: plain JSON values, no numpy scalars


@pytest.mark.parametrize("velocity_index,value", [(0, 0.3), (4, 0.6), (10, 1.0)])
def test_moving_robots_are_not_still(walk, velocity_index, value):
    """Base linear speed, angular speed, a joint speed: each alone stops the goal counting."""
    traj, robot = walk
    moving = np.zeros_like(traj.v[-1])
    moving[velocity_index] = value
    tracker = _feed(SuccessTracker(robot, traj), [(traj.q[-1], moving)] * 50)
    assert tracker.goal_counted_at is None
    assert _feed(SuccessTracker(robot, traj), [(traj.q[-1], 0 * moving)] * 50).succeeded


def test_stair_levels_check_y_against_the_tread(small_trajectories):
    traj = small_trajectories["stairs_up"]
    robot, _ = scene_robot(traj)
    full = _feed(SuccessTracker(robot, traj), _reference_states(traj, 40))
    assert full.soft_success == pytest.approx(1.0) and full.succeeded
    beside = []
    for q, v in _reference_states(traj, 40):
        q = q.copy()
        q[1] += 1.0  # same heights, but off the side of the 1.2 m wide staircase
        beside.append((q, v))
    off = _feed(SuccessTracker(robot, traj), beside)
    assert off.soft_success == 0.0 and not off.finish()


def test_soft_success_counts_the_stairs_reached(small_trajectories):
    traj = small_trajectories["stairs_up_down"]
    robot, _ = scene_robot(traj)
    half = SuccessTracker(robot, traj)
    for q, v in zip(traj.q, traj.v):
        half.update(q, v)
        if half.reached == 1:
            break
    assert half.soft_success == pytest.approx(1 / len(half.levels)) and not half.finish()
    assert len(half.levels) == 2  # the one step's top, then the floor past the stairs


def test_criteria_refuse_nonsense():
    with pytest.raises(ValueError, match="dwell"):
        SuccessCriteria(dwell_s=-1)
