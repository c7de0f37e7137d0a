"""Label quality: the knot nearest in phase, the phase clock, whether the expert recovers.

On the session's one squat plan (``one_squat``); the measurement over a round's dataset
and nearest-phase labels in a round need the round's learner, so they are in
``test_dagger.py`` beside it."""

from __future__ import annotations

import numpy as np
import pytest

from wolfvla.dagger.label_quality import PhaseClock, expert_recovers, nearest_phase_knot, sample_states


@pytest.fixture(scope="module")
def squat(one_squat):
    from wolfvla.scene.mjcf import build_robot
    from wolfvla.dagger.plans import read_plans

    return one_squat[1], build_robot(read_plans(one_squat[0])[0].task().scene)


def test_a_state_shifted_in_phase_maps_to_its_knot(squat):
    from wolfvla.robot import rh5_constants as rh5

    traj, robot = squat
    assert robot.actuated_joints == rh5.ACTUATED_JOINTS  # the order LEG_INDEX reads q in
    for j, k in ((30, 40), (45, 35), (60, 60), (20, 34), (5, 0), (100, 110)):
        assert nearest_phase_knot(traj, traj.q[j], k, window=15, tolerance_m=0) == j
    # beyond the window: the window's knot nearest to it (the squat descends monotonically)
    assert nearest_phase_knot(traj, traj.q[20], 40, window=10, tolerance_m=0) == 30
    assert nearest_phase_knot(traj, traj.q[20], 40, window=0) == 40
    # within the tolerance the index stays nearer k: all of the standing start (knots
    # 0-10 within 5 mm), a knot or two of the descent
    assert nearest_phase_knot(traj, traj.q[5], 0, window=15) == 0
    assert 30 < nearest_phase_knot(traj, traj.q[30], 40, window=15) <= 32
    # a robot between two knots of the descent maps to one of them
    between = (traj.q[30] + traj.q[34]) / 2
    assert nearest_phase_knot(traj, between, 20, window=15, tolerance_m=0) in (31, 32, 33)
    with pytest.raises(ValueError, match="window"):
        nearest_phase_knot(traj, traj.q[0], 0, window=-1)


def test_the_phase_clock_follows_a_lagging_robot_and_jumps(squat):
    traj, _ = squat
    clock = PhaseClock(traj, window=3, tolerance_m=0)
    assert [clock(k, traj.q[k // 2], None) for k in range(60)] == [k // 2 for k in range(60)]  # half speed
    clock = PhaseClock(traj, window=3)
    stalled = [clock(k, traj.q[40], None) for k in range(40)]
    assert stalled[:10] == list(range(10))  # the standing start: within the tolerance, it ticks as time
    assert max(np.diff(stalled)) == 3 and 40 <= stalled[-1] <= 42 == max(stalled)  # then it jumps and stays


def test_the_expert_started_on_the_plan_at_a_knot_recovers(squat):
    from wolfvla.sim.execute import ExecutionConfig, execute

    traj, robot = squat
    k = traj.knots // 2
    run = execute(traj, robot, ExecutionConfig(), start_knot=k)
    assert run.frames == traj.knots - k and run.t[0] == pytest.approx(k * traj.dt) and run.report["accepted"]
    np.testing.assert_allclose(run.state[0], np.r_[traj.q[k], traj.v[k]], atol=1e-9)
    on_plan = expert_recovers(traj, robot, traj.q[k], traj.v[k], k, extra_steps=5)
    assert on_plan["recovered"] and not on_plan["fell"] and on_plan["steps"] == traj.knots - k + 5
    tipped = traj.q[k].copy()
    tipped[3:7] = [np.sin(0.5), 0.0, 0.0, np.cos(0.5)]  # 57 degrees of roll: down at once
    down = expert_recovers(traj, robot, tipped, traj.v[k], k, extra_steps=5)
    assert down["fell"] and not down["recovered"] and down["steps"] == 1
    with pytest.raises(ValueError, match="start_knot"):
        execute(traj, robot, ExecutionConfig(), start_knot=traj.knots)


def test_states_are_sampled_per_family_from_the_seed():
    from wolfvla.dagger.label_quality import Sample

    frames = [Sample(f, "p", e, k, np.zeros(63)) for f, e in (("turn", 1), ("squat", 2)) for k in range(40)]
    def keys(seed):
        return [(s.family, s.frame_index) for s in sample_states(frames, 5, seed)]

    assert [family for family, _ in keys(0)] == ["squat"] * 5 + ["turn"] * 5
    assert keys(0) == keys(0) != keys(1)
    assert len(sample_states(frames, 100, seed=0)) == 80  # all of them where a family has fewer
