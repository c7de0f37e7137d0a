"""OC trajectories executed in MuJoCo physics by the feedback expert."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from wolfvla.ocp import SKILLS
from wolfvla.scene import COLOURS, build_robot
from wolfvla.scene.tasks import scene_for_params
from wolfvla.sim.action import action_from_targets, targets_from_action
from wolfvla.sim.execute import ExecutionConfig, execute, scene_robot
from wolfvla.sim.render import EgoCamera, colour_fraction
from wolfvla.sim.world import World


@pytest.mark.parametrize("family", sorted(SKILLS))
def test_default_trajectory_executes_without_falling(default_trajectories, family):
    traj = default_trajectories[family]
    assert traj.accepted, traj.report["failures"]
    robot, _ = scene_robot(traj)
    episode = execute(traj, robot)
    report = episode.report
    assert not report["fell"]
    assert report["max_base_error_m"] < 0.03
    assert report["accepted"]
    assert episode.state.shape == (traj.knots, 63) and episode.action.shape == (traj.knots, 25)


def test_stairs_end_on_the_right_level(default_trajectories):
    up = default_trajectories["stairs_up"]
    robot, scene = scene_robot(up)
    heights = execute(up, robot).report["final_sole_heights_m"]
    assert heights == pytest.approx([3 * scene.staircase.rise] * 2, abs=0.01)
    both = default_trajectories["stairs_up_down"]
    robot, _ = scene_robot(both)
    assert execute(both, robot).report["final_sole_heights_m"] == pytest.approx([0.0, 0.0], abs=0.01)


def test_open_loop_replay_falls_and_is_detected(default_trajectories):
    traj = default_trajectories["walk_forward"]
    robot, _ = scene_robot(traj)
    report = execute(traj, robot, ExecutionConfig(mode="replay")).report
    assert report["fell"] and not report["accepted"]


def test_ego_camera_sees_the_target_ahead_not_behind():
    ahead = scene_for_params("walk_forward", {"distance": 1.5}, seed=0)
    behind = scene_for_params("turn", {"angle": 3.1}, seed=0)
    for scene, visible in ((ahead, True), (behind, False)):
        world = World(build_robot(scene))
        image = EgoCamera(world.model).render(world.data)
        fraction = colour_fraction(image, COLOURS[scene.target.colour])
        assert (fraction > 1e-4) == visible, (scene.target, fraction)


def test_same_seed_same_episode(small_trajectories):
    traj = small_trajectories["walk_forward"]
    robot, _ = scene_robot(traj)
    config = ExecutionConfig(target_noise=0.03, noise_seed=4, render=True)
    a, b = execute(traj, robot, config), execute(traj, robot, config)
    np.testing.assert_array_equal(a.state, b.state)
    np.testing.assert_array_equal(a.action, b.action)
    np.testing.assert_array_equal(a.images, b.images)
    c = execute(traj, robot, ExecutionConfig(target_noise=0.03, noise_seed=5))
    assert not np.array_equal(a.state, c.state)
    # rendering leaves the physics alone: the generator keeps or discards a perturbed
    # rollout from its physics-only run and renders the kept ones again
    unrendered = execute(traj, robot, ExecutionConfig(target_noise=0.03, noise_seed=4))
    assert unrendered.images is None
    np.testing.assert_array_equal(a.state, unrendered.state)
    assert a.report["max_base_error_m"] == unrendered.report["max_base_error_m"]


def test_recorded_action_is_the_clean_expert_action(small_trajectories):
    traj = small_trajectories["turn"]
    robot, _ = scene_robot(traj)
    episode = execute(traj, robot, ExecutionConfig(target_noise=0.02, noise_seed=1))
    q_joints = episode.state[:, 7:32]
    clean = targets_from_action(episode.action[3], q_joints[3])
    assert not np.allclose(clean, episode.executed_targets[3])  # noise was executed ...
    np.testing.assert_allclose(action_from_targets(clean, q_joints[3]), episode.action[3])  # ... not recorded
    assert np.std(episode.executed_targets - (q_joints + episode.action)) == pytest.approx(0.02, rel=0.1)


def test_kinematic_replay_reproduces_the_plan(small_trajectories):
    traj = small_trajectories["squat"]
    robot, _ = scene_robot(traj)
    episode = execute(traj, robot, ExecutionConfig(mode="kinematic"))
    np.testing.assert_allclose(episode.state[:, :32], traj.q[:-1], atol=1e-9)


def test_actions_reject_bad_input():
    with pytest.raises(ValueError, match="25 delta"):
        targets_from_action(np.zeros(24), np.zeros(25))
    with pytest.raises(ValueError, match="NaN"):
        targets_from_action(np.full(25, np.nan), np.zeros(25))


def test_execute_cli(small_trajectories, tmp_path):
    path = small_trajectories["walk_forward"].save(tmp_path / "walk.npz")
    out = tmp_path / "run"
    result = subprocess.run([sys.executable, "-m", "wolfvla.cli", "execute", str(path), "--render",
                             "--out", str(out)], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    for key in ("fell", "max_base_error_m", "final_target_error_m", "frames", "render_fps",
                "realtime_factor", "accepted"):
        assert key in report
    assert report["frames"] == small_trajectories["walk_forward"].knots
    for name in ("ego.mp4", "chase.mp4", "chase.gif", "episode.npz", "report.json", "scene.json"):
        assert (out / name).exists(), name
    bad = subprocess.run([sys.executable, "-m", "wolfvla.cli", "execute", str(tmp_path / "missing.npz"),
                          "--out", str(tmp_path / "x")], capture_output=True, text=True)
    assert bad.returncode == 2 and "error" in bad.stderr
    (tmp_path / "bad.json").write_text("{}")
    bad = subprocess.run([sys.executable, "-m", "wolfvla.cli", "execute", str(path), "--scene",
                          str(tmp_path / "bad.json"), "--out", str(tmp_path / "y")], capture_output=True, text=True)
    assert bad.returncode == 2 and not (tmp_path / "y").exists()
