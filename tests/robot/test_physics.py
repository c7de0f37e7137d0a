"""The model in MuJoCo physics: it stands, and the scene steps cleanly under noise."""

from __future__ import annotations

import numpy as np

from wolfvla.robot import RobotModel
from wolfvla.sim.standing import stand, standing_joint_targets
from wolfvla.sim.world import World


def test_servos_hold_standing_for_5_seconds(robot):
    world = World(robot)
    log = stand(world, duration_s=5.0)
    summary = log.summary()
    assert summary["duration_s"] >= 5.0 - 1e-9
    assert not summary["fell"]
    assert summary["base_height_drift_m"] < 0.02
    assert world.warnings() == {}


def test_scene_steps_under_random_target_noise():
    world = World(RobotModel.load())
    rng = np.random.default_rng(0)
    targets = standing_joint_targets(world)
    for _ in range(int(round(1.0 / world.control_period_s))):
        world.step(targets + rng.normal(scale=0.05, size=targets.shape))
    assert world.warnings() == {}
    q, v = world.state()
    assert np.all(np.isfinite(q)) and np.all(np.isfinite(v))


def test_step_rejects_bad_targets(robot):
    import pytest

    world = World(robot)
    with pytest.raises(ValueError, match="25 finite"):
        world.step(np.zeros(24))
    with pytest.raises(ValueError, match="25 finite"):
        world.step(np.full(25, np.nan))
