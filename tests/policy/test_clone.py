"""The clone baseline: the goal read from an instruction, the feature layout, training
that fits its data, checkpoints that round-trip."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pandas as pd
import pytest

from wolfvla.instructions import find_tags, instruct
from wolfvla.instructions.templates import HEIGHT_DEFAULTS
from wolfvla.ocp import SKILLS
from wolfvla.policy.clone.configuration_clone import CloneConfig
from wolfvla.policy.clone.processor_clone import FAMILIES, Goal, features
from wolfvla.scene.tasks import STANDOFF, sample_task

METRES = 0.005 + 1e-6  # tags write metres with 2 decimals
ANGLE = math.radians(0.5) + 1e-4  # ... degrees with none


# -- the goal ---------------------------------------------------------------------------------
def expected_goal(task) -> dict:
    """Where the task sends the robot (start frame), from its skill parameters and scene."""
    p, target = task.params, task.scene.target
    x = y = heading = 0.0
    if task.family == "walk_forward":
        x = p["distance"]
    elif task.family == "side_walk":
        y = p["distance"] if p["direction"] == "left" else -p["distance"]
    elif task.family in ("stairs_up", "stairs_up_down"):
        x = p["distance"]
    elif task.family == "turn":
        heading = p["angle"]
    elif task.family == "walk_around":
        x, y, heading = p["x"], p["y"], math.atan2(target.y, target.x)
    if task.family in HEIGHT_DEFAULTS:
        value = p["rise" if task.family.startswith("stairs") else "height"]
        # 0.0 codes "the default height": the instruction names a height only when it differs
        height = 0.0 if abs(value - HEIGHT_DEFAULTS[task.family]) < 0.005 else value
    else:
        height = 0.0
    return {"x": x, "y": y, "heading": heading, "height": height}


def position_tolerance(task) -> float:
    if task.family == "walk_forward":
        # the target is at most 0.15 m aside at >= 1.1 m ahead: the tagged distance to it
        # exceeds the walk's length plus STANDOFF by <= 10.2 mm (and both are rounded to 0.1 mm)
        return METRES + 0.0105
    if task.family == "walk_around":  # the rounded angle moves the walk's end sideways
        return METRES + math.hypot(task.params["x"], task.params["y"]) * ANGLE
    return METRES


@pytest.mark.parametrize("family", sorted(SKILLS))
def test_goal_from_instruction_gives_the_family_and_the_task_numbers(family):
    for seed in range(30):
        task = sample_task(family, seed)
        text = instruct(task, seed)["instruction"]
        goal = Goal.from_instruction(text)
        assert goal.family == family, text
        want, tolerance = expected_goal(task), position_tolerance(task)
        assert math.hypot(goal.x - want["x"], goal.y - want["y"]) <= tolerance, (text, goal, want)
        assert goal.heading == pytest.approx(want["heading"], abs=ANGLE), text
        assert goal.height == pytest.approx(want["height"], abs=METRES), text
        if family == "walk_forward":  # exactly what the tag says, less the standoff
            (dist,) = find_tags(text)["DIST"]
            assert goal.x == pytest.approx(float(dist.split()[0]) - STANDOFF, abs=1e-9)
            assert goal.y == 0.0 and goal.heading == 0.0


def test_goal_of_an_instruction_without_tags_is_the_family_default():
    goal = Goal.from_instruction("Squat down in front of the red box and stand up again.")
    assert goal == Goal("squat", 0.0, 0.0, 0.0, 0.0)  # in place, default depth
    turn = Goal.from_instruction("Turn around to face the blue sphere behind you.")
    assert (turn.family, turn.x, turn.y, turn.height) == ("turn", 0.0, 0.0, 0.0)
    assert turn.heading == pytest.approx(math.pi)  # turn around


# -- the features -----------------------------------------------------------------------------
def quaternion_xyzw(roll, pitch, yaw):
    """Base orientation (Pinocchio order x, y, z, w) of yaw about z, then pitch, then roll."""
    cr, sr = np.cos(roll / 2), np.sin(roll / 2)
    cp, sp = np.cos(pitch / 2), np.sin(pitch / 2)
    cy, sy = np.cos(yaw / 2), np.sin(yaw / 2)
    return np.stack([sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
                     cr * cp * sy - sr * sp * cy, cr * cp * cy + sr * sp * sy], axis=-1)


def states(rng, n, xy=None, z=None, yaw=None, roll=None, pitch=None, rest=None):
    """n states (63: base position, quaternion, 25 joints, 6 base + 25 joint velocities) and
    their parts."""
    xy = rng.uniform(-2, 2, (n, 2)) if xy is None else xy
    z = rng.uniform(0.8, 1.1, n) if z is None else z
    yaw = rng.uniform(-np.pi, np.pi, n) if yaw is None else yaw
    roll = rng.uniform(-0.3, 0.3, n) if roll is None else roll
    pitch = rng.uniform(-0.3, 0.3, n) if pitch is None else pitch
    rest = rng.normal(size=(n, 56)) if rest is None else rest  # joints, velocities (base frame)
    state = np.column_stack([xy, z, quaternion_xyzw(roll, pitch, yaw), rest])
    return state, dict(xy=xy, z=z, yaw=yaw, roll=roll, pitch=pitch, rest=rest)


def test_features_have_the_documented_layout():
    rng = np.random.default_rng(0)
    state, parts = states(rng, 50)
    goal = Goal("stairs_up", 1.4, -0.3, 0.7, 0.12)
    f = features(state, goal)
    assert f.shape == (50, 1 + 2 + 25 + 31 + 2 + 2 + 1 + len(FAMILIES)) and f.dtype == np.float32
    np.testing.assert_allclose(f[:, 0], parts["z"], atol=1e-6)  # base height
    np.testing.assert_allclose(f[:, 1], parts["roll"], atol=1e-5)
    np.testing.assert_allclose(f[:, 2], parts["pitch"], atol=1e-5)
    np.testing.assert_allclose(f[:, 3:28], state[:, 7:32], atol=1e-6)  # joint positions
    np.testing.assert_allclose(f[:, 28:59], state[:, 32:63], atol=1e-6)  # base and joint velocities
    # the goal's offset in the base frame
    dx, dy = goal.x - parts["xy"][:, 0], goal.y - parts["xy"][:, 1]
    c, s = np.cos(parts["yaw"]), np.sin(parts["yaw"])
    np.testing.assert_allclose(f[:, 59], c * dx + s * dy, atol=1e-5)  # ahead
    np.testing.assert_allclose(f[:, 60], -s * dx + c * dy, atol=1e-5)  # to the left
    np.testing.assert_allclose(f[:, 61], np.sin(goal.heading - parts["yaw"]), atol=1e-5)
    np.testing.assert_allclose(f[:, 62], np.cos(goal.heading - parts["yaw"]), atol=1e-5)
    np.testing.assert_allclose(f[:, 63], 0.12, atol=1e-7)
    one_hot = np.zeros(len(FAMILIES))
    one_hot[FAMILIES.index("stairs_up")] = 1
    np.testing.assert_array_equal(f[:, 64:], np.tile(one_hot, (50, 1)))
    assert sorted(FAMILIES) == sorted(SKILLS)
    # a batch is its rows, one at a time
    np.testing.assert_array_equal(np.concatenate([features(row, goal) for row in state]), f)


def test_a_goal_straight_ahead_is_ahead_whatever_the_heading():
    rng = np.random.default_rng(1)
    yaw = np.array([0.0, np.pi / 2, np.pi, -np.pi / 2, 0.3])
    xy = np.column_stack([np.ones(5), -np.ones(5)])  # all at (1, -1)
    state, _ = states(rng, 5, xy=xy, yaw=yaw, roll=np.zeros(5), pitch=np.zeros(5))
    goal_xy = xy + 2.0 * np.column_stack([np.cos(yaw), np.sin(yaw)])  # 2 m along each heading
    for k in range(5):
        f = features(state[k], Goal("walk_around", *goal_xy[k], float(yaw[k]), 0.0))[0]
        np.testing.assert_allclose(f[59:63], [2.0, 0.0, 0.0, 1.0], atol=1e-5)


def test_features_are_invariant_to_rotating_the_base_and_the_goal_together():
    rng = np.random.default_rng(2)
    n = 40
    state, parts = states(rng, n)
    goal = Goal("walk_around", 2.2, 1.3, 0.5, 0.0)
    base = features(state, goal)
    for angle in (0.4, -2.0, np.pi, 5.0):
        c, s = np.cos(angle), np.sin(angle)
        rotation = np.array([[c, -s], [s, c]])
        turned, _ = states(rng, n, xy=parts["xy"] @ rotation.T, z=parts["z"], yaw=parts["yaw"] + angle,
                           roll=parts["roll"], pitch=parts["pitch"], rest=parts["rest"])
        gx, gy = rotation @ [goal.x, goal.y]
        moved = Goal(goal.family, float(gx), float(gy), goal.heading + angle, goal.height)
        np.testing.assert_allclose(features(turned, moved), base, atol=2e-5)
        # the same for a shift of both
        shifted = state.copy()
        shifted[:, :2] += [3.0 * c, -1.5]
        np.testing.assert_allclose(features(shifted, Goal(goal.family, goal.x + 3.0 * c, goal.y - 1.5,
                                                          goal.heading, goal.height)), base, atol=2e-5)
        # and it is the pair that counts: turning the base alone moves the goal in its frame
        assert not np.allclose(features(turned, goal)[:, 59:63], base[:, 59:63], atol=1e-2)


# -- training and checkpoints -----------------------------------------------------------------
@pytest.fixture(scope="module")
def squat_dataset(tmp_path_factory):
    """One squat plan, its nominal and one perturbed rollout (about 15 s to generate)."""
    from wolfvla.generate import DatasetConfig, generate

    root = tmp_path_factory.mktemp("clone") / "ds"
    config = DatasetConfig(families=("squat",), plans_per_family=1, perturbed_per_plan=1, horizon="S",
                           repo_id="wolfvla/test")
    summary = generate(config, root, workers=1, progress=False)
    assert summary["episodes"] == 2
    return root


FAST = CloneConfig(width=128, depth=3, steps=300, epochs=0, batch=128)


def episodes(root):
    """(instruction, states, actions) of every episode of a dataset."""
    from wolfvla.dataset import schema
    from wolfvla.dataset.writer import read_episodes_table

    frames = pd.concat([pd.read_parquet(f) for f in sorted((root / "data").glob("chunk-*/*.parquet"))])
    out = []
    for _, row in read_episodes_table(root).iterrows():
        part = frames[frames["episode_index"] == row["episode_index"]]
        out.append((row["instruction"], np.stack(part[schema.STATE_KEY].to_numpy()),
                    np.stack(part[schema.ACTION_KEY].to_numpy()), row["rollout"]))
    return out


def act_all(policy, data) -> np.ndarray:
    """The policy's actions on every recorded frame, episode by episode (reset per episode)."""
    actions = []
    for instruction, state, _, _ in data:
        policy.reset({"state": state[0], "instruction": instruction})
        actions += [policy.act({"state": s, "instruction": instruction}) for s in state]
    return np.array(actions)


def action_error(policy, data) -> tuple[float, float]:
    """(RMS action error on the frames, RMS of the actions' own standard deviation)."""
    recorded = np.concatenate([a for _, _, a, _ in data])
    error = np.sqrt(np.mean((act_all(policy, data) - recorded) ** 2))
    return float(error), float(np.sqrt(np.mean(recorded.var(axis=0))))


@pytest.fixture(scope="module")
def trained(squat_dataset, tmp_path_factory):
    from wolfvla.policy.clone.modeling_clone import train_clone

    path = tmp_path_factory.mktemp("checkpoint") / "clone.pt"
    return train_clone(squat_dataset, FAST, out=path), path


def test_train_clone_fits_its_training_actions(squat_dataset, trained):
    from wolfvla.policy.clone.modeling_clone import train_clone

    data = episodes(squat_dataset)
    policy, _ = trained
    error, spread = action_error(policy, data)
    assert spread > 0.01  # the squat's joint targets move by centimetres of radians
    assert error < 0.5 * spread, (error, spread)
    untrained = train_clone(squat_dataset, replace(FAST, steps=1))
    untrained_error, _ = action_error(untrained, data)
    assert untrained_error > 0.8 * spread, (untrained_error, spread)
    assert policy.meta["frames"] == sum(len(s) for _, s, _, _ in data)
    assert policy.meta["episodes"] == len(data) == 2
    assert policy.meta["final_loss"] < 0.25  # MSE in units of the actions' std


def test_clone_trains_the_more_of_its_steps_and_its_epochs(squat_dataset):
    """A dataset that grows (DAgger rounds) gets proportionally more steps: a fixed count
    underfit `small` (23% at 8000 steps, 69% at 24,000)."""
    from wolfvla.policy.clone.modeling_clone import train_clone

    config = CloneConfig(steps=10, epochs=2.0, batch=64)
    assert config.steps_for(100) == 10 and config.steps_for(1000) == 32 and config.steps_for(320) == 10
    assert replace(config, epochs=0).steps_for(10**6) == 10
    frames = sum(len(s) for _, s, _, _ in episodes(squat_dataset))
    policy = train_clone(squat_dataset, replace(config, epochs=5.0, width=16, depth=1))
    assert policy.meta["steps"] == math.ceil(5 * frames / 64) > 10
    for bad in ({"epochs": -1.0}, {"steps": 0}, {"batch": 0}):
        with pytest.raises(ValueError):
            CloneConfig(**bad)


def test_clock_clone_reads_the_seconds_since_its_reset(squat_dataset, tmp_path):
    """With ``clock`` the features end with the episode's elapsed time: frame k of every
    episode in training, the k-th ``act`` since ``reset`` when it drives; a reset starts the
    count again, so the same episode twice gives the same actions."""
    from wolfvla.policy.clone.modeling_clone import ClonePolicy, load_pairs, train_clone

    x, _, _ = load_pairs(squat_dataset, clock=True)
    plain, _, _ = load_pairs(squat_dataset)
    data = episodes(squat_dataset)
    np.testing.assert_array_equal(x[:, :-1], plain)
    first = len(data[0][1])
    np.testing.assert_allclose(x[:first, -1], 0.03 * np.arange(first), atol=1e-6)
    assert x[first, -1] == 0.0  # the next episode's clock starts again
    policy = train_clone(squat_dataset, replace(FAST, clock=True), out=tmp_path / "clock.pt")
    assert len(policy.stats["x_mean"]) == plain.shape[1] + 1
    once, twice = act_all(policy, data[:1]), act_all(policy, data[:1])
    np.testing.assert_array_equal(once, twice)
    assert policy.steps == first
    loaded = ClonePolicy.load(tmp_path / "clock.pt")
    assert loaded.config.clock
    np.testing.assert_array_equal(act_all(loaded, data[:1]), once)
    instruction, state, _, _ = data[0]
    late = ClonePolicy.load(tmp_path / "clock.pt")
    late.reset({"state": state[0], "instruction": instruction})
    late.steps = 50  # the same state, later in the episode, is another input
    assert not np.array_equal(late.act({"state": state[0], "instruction": instruction}), once[0])


def test_the_clock_is_on_by_default_and_an_older_checkpoint_loads_memoryless(squat_dataset, tmp_path):
    """The default clone reads the clock; a checkpoint written before the setting existed
    (no ``clock`` in its config) loads as the memoryless clone it was, its input width
    unchanged, and acts the same as before it was re-saved."""
    import torch

    from wolfvla.policy.clone.modeling_clone import ClonePolicy, load_pairs, train_clone

    assert CloneConfig().clock
    plain, _, _ = load_pairs(squat_dataset)
    policy = train_clone(squat_dataset, replace(FAST, steps=20, clock=False), out=tmp_path / "old.pt")
    blob = torch.load(tmp_path / "old.pt", weights_only=True)
    del blob["config"]["clock"]
    torch.save(blob, tmp_path / "old.pt")
    loaded = ClonePolicy.load(tmp_path / "old.pt")
    assert not loaded.config.clock and len(loaded.stats["x_mean"]) == plain.shape[1]
    data = episodes(squat_dataset)
    np.testing.assert_array_equal(act_all(loaded, data[:1]), act_all(policy, data[:1]))


def test_train_clone_nominal_only_uses_the_nominal_rollouts(squat_dataset):
    from wolfvla.policy.clone.modeling_clone import train_clone

    data = episodes(squat_dataset)
    policy = train_clone(squat_dataset, replace(FAST, steps=1, nominal_only=True))
    nominal = [d for d in data if d[3] == "nominal"]
    assert len(nominal) == 1
    assert policy.meta["episodes"] == 1 and policy.meta["frames"] == len(nominal[0][1])
    np.testing.assert_allclose(policy.stats["y_mean"], nominal[0][2].mean(axis=0), atol=1e-6)


def test_train_clone_is_deterministic_for_its_seed(squat_dataset, trained):
    from wolfvla.policy.clone.modeling_clone import train_clone

    data = episodes(squat_dataset)
    again = train_clone(squat_dataset, FAST)
    np.testing.assert_array_equal(act_all(again, data), act_all(trained[0], data))
    other = train_clone(squat_dataset, replace(FAST, seed=1))
    assert not np.array_equal(act_all(other, data), act_all(trained[0], data))


def test_save_and_load_give_identical_actions(squat_dataset, trained, tmp_path):
    from wolfvla.policy.clone.modeling_clone import ClonePolicy

    data = episodes(squat_dataset)
    policy, written = trained  # train_clone(out=...) wrote it
    expected = act_all(policy, data)
    for path in (written, policy.save(tmp_path / "sub" / "again.pt")):
        loaded = ClonePolicy.load(path)
        np.testing.assert_array_equal(act_all(loaded, data), expected)
        assert loaded.config == policy.config and loaded.meta == policy.meta
        assert loaded.stats.keys() == policy.stats.keys()
        for key in policy.stats:
            np.testing.assert_array_equal(loaded.stats[key], policy.stats[key])


def test_train_command_gives_the_clone_its_seed_and_steps_and_refuses_the_vla_flags(squat_dataset, tmp_path):
    """``wolfvla train --policy clone --seed S --steps N`` trains that clone (two seeds are
    two clones); a flag only WOLF-VLA reads is refused, nothing written."""
    from wolfvla.cli import main
    from wolfvla.policy.clone.modeling_clone import ClonePolicy

    for seed in (0, 1):
        assert main(["train", "--policy", "clone", "--dataset", str(squat_dataset), "--seed", str(seed),
                     "--steps", "3", "--batch-size", "64", "--out", str(tmp_path / f"seed{seed}")]) == 0
    first, second = (ClonePolicy.load(tmp_path / f"seed{s}" / "clone.pt") for s in (0, 1))
    assert (first.config.seed, first.config.steps, first.config.batch) == (0, 3, 64) and second.config.seed == 1
    assert first.meta["steps"] == 3 and first.config.epochs == 0  # --steps is exact, not a floor
    data = episodes(squat_dataset)
    assert not np.array_equal(act_all(first, data), act_all(second, data))
    assert main(["train", "--policy", "clone", "--dataset", str(squat_dataset), "--image", "off",
                 "--out", str(tmp_path / "refused")]) == 2
    assert not (tmp_path / "refused").exists()
