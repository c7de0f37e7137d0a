"""Every task family solves and passes every check; infeasible requests are rejected."""

from __future__ import annotations

import numpy as np
import pytest

from wolfvla.ocp import SKILLS, make_skill, synthesize
from wolfvla.ocp.skills import Gait

from wolfvla.ocp.skills import SMALL_PARAMS


def test_every_family_has_small_params():
    assert set(SMALL_PARAMS) == set(SKILLS)


@pytest.mark.parametrize("family", sorted(SMALL_PARAMS))
def test_family_solves_and_is_accepted(small_trajectories, family):
    traj = small_trajectories[family]
    report = traj.report
    assert report["accepted"], report["failures"]
    assert report["converged"] and report["dynamics_feasible"]
    assert report["max_joint_limit_ratio"] <= 1.0
    assert report["max_velocity_ratio"] <= 1.0
    assert report["max_torque_ratio"] <= 1.0
    assert report["friction_cone_ok"]
    assert report["final_target_error_m"] < 0.03
    assert traj.q.shape == (traj.knots + 1, 32) and traj.v.shape == (traj.knots + 1, 31)
    assert traj.tau.shape == (traj.knots, 25) and traj.K.shape == (traj.knots, 25, 62)
    assert np.allclose(np.diff(traj.t), 0.03)
    assert set(traj.cost_terms) >= {"com", "torque", "posture", "joint_limits", "wrench_cone"}


def test_families_reach_their_goal(small_trajectories):
    walk = small_trajectories["walk_forward"]
    assert walk.q[-1, 0] - walk.q[0, 0] == pytest.approx(0.5, abs=0.03)
    side = small_trajectories["side_walk"]
    assert side.q[-1, 1] - side.q[0, 1] == pytest.approx(0.15, abs=0.03)
    squat = small_trajectories["squat"]
    assert squat.q[:, 2].min() < squat.q[0, 2] - 0.1  # went down
    assert squat.q[-1, 2] == pytest.approx(squat.q[0, 2], abs=0.02)  # and up again
    stairs = small_trajectories["stairs_up"]
    assert stairs.feet_ref[-1, :, 2] == pytest.approx([0.10, 0.10])
    down = small_trajectories["stairs_up_down"]
    assert down.feet_ref[-1, :, 2] == pytest.approx([0.0, 0.0])
    assert max(step["z"] for step in down.footsteps) == pytest.approx(0.10)


def test_too_fast_squat_is_rejected():
    """Feasible to state, infeasible to do: a 0.25 m squat in 0.15 s breaks velocity limits."""
    traj = synthesize(make_skill("squat", height=0.85, down_knots=5, bottom_knots=2))
    assert not traj.report["accepted"]
    assert traj.report["failures"]


def test_too_short_steps_are_rejected():
    """A 0.25 m step in 4 knots (0.12 s) cannot respect the joint velocity limits."""
    traj = synthesize(make_skill("walk_forward", distance=0.25), gait=Gait(step_knots=4, start_knots=4))
    assert not traj.report["accepted"]


@pytest.mark.parametrize("family,params,match", [
    ("walk_fwd", {}, "unknown task family"),
    ("walk_forward", {"distance": -1.0}, "distance"),
    ("walk_forward", {"speed": 1.0}, "unknown parameter"),
    ("stairs_up", {"rise": 1.0}, "rise"),
    ("side_walk", {"direction": "up"}, "direction"),
    ("turn", {"angle": "fast"}, "not a float"),
])
def test_bad_requests_raise(family, params, match):
    with pytest.raises(ValueError, match=match):
        make_skill(family, **params)
