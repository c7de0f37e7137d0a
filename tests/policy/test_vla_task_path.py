"""``vl_path="task"``: vision and language reach the head only as a four-value estimate of
how far the task still is; the head trains on cross-fitted estimates (each from an
estimator that never saw the frame's plan), closed loop reads the policy's own estimator,
and the head's loss never trains it."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from wolfvla.policy.vla.fast_head import TASK_DIM
from wolfvla.policy.vla.modeling_wolfvla import TASK_ESTIMATE, WolfVLAPolicy, goal_offsets
from wolfvla.policy.vla.task_path import fit_task_path, plan_folds

from test_vla import small_config, synthetic_batch


def test_plan_folds_never_split_a_plan_and_use_every_fold():
    plans = np.repeat(np.array([f"p{k}" for k in range(7)]), 5)
    fold = plan_folds(plans, 3, seed=0)
    for plan in set(plans):
        assert len(set(fold[plans == plan])) == 1
    assert set(fold) == {0, 1, 2}
    np.testing.assert_array_equal(fold, plan_folds(plans, 3, seed=0))  # seeded
    fewer = plan_folds(plans, 8, seed=0)  # seven plans: seven folds of one plan each
    assert set(fewer) == set(range(7)) and all(len(set(plans[fewer == k])) == 1 for k in range(7))
    with pytest.raises(ValueError, match="two or more"):
        plan_folds(plans[:5], 5, seed=0)  # one plan: nothing to hold out


def test_goal_offsets_read_the_distance_still_to_go():
    state = np.zeros((2, 63))
    state[:, 6] = 1.0  # identity orientation
    state[1, 0] = 0.5  # half a metre along
    text = "Walk to the red cube <DIST>1.50 m</DIST> ahead."
    offsets = goal_offsets(state, [text, text])
    assert offsets.shape == (2, TASK_DIM)
    assert offsets[0, 0] - offsets[1, 0] == pytest.approx(0.5)  # the goal came half a metre closer
    np.testing.assert_allclose(offsets[:, 2:], [[0.0, 1.0], [0.0, 1.0]], atol=1e-6)  # facing the goal


def test_the_head_reads_the_estimate_and_its_loss_never_trains_the_estimator():
    torch.manual_seed(0)
    policy = WolfVLAPolicy(small_config(vl_path="task"))
    batch = synthetic_batch(policy.config, b=4)
    batch = {**batch, "vision_features": batch["vision_features"].mean(dim=(-2, -1))}
    condition = policy._condition(batch).shape[1]
    assert policy.head.linears[0].in_features == 16 * 25 + 64 + condition + TASK_DIM
    closed_loop, _ = policy.vision_language(batch)  # no estimate in the batch: the policy's estimator
    assert closed_loop.shape == (4, TASK_DIM)
    training = {**batch, TASK_ESTIMATE: torch.zeros(4, TASK_DIM)}
    assert torch.equal(policy.vision_language(training)[0], training[TASK_ESTIMATE])
    loss, _ = policy(training)
    loss.backward()
    assert all(p.grad is None for p in policy.task.parameters())
    assert any(p.grad is not None for p in policy.head.parameters())


class FakeSamples:
    """What fitting reads from ``CachedSamples``: each plan has its own scene (so an
    estimator can recognise a plan it saw), its targets a part the image shows and a
    per-plan constant that only recognising the plan can tell."""

    def __init__(self, config, plans: int = 10, frames_per_plan: int = 20, seed: int = 0):
        rng = np.random.default_rng(seed)
        n = plans * frames_per_plan
        self.plan = np.repeat(np.arange(plans), frames_per_plan)
        seen = rng.normal(size=n)  # what the image shows: a pattern's strength on a fixed scene
        scenes, pattern = rng.normal(size=(plans, 1280)), rng.normal(size=1280)  # each plan its own scene
        views = scenes[self.plan] + 0.3 * seen[:, None] * pattern + 0.05 * rng.normal(size=(n, 1280))
        self.pooled = torch.from_numpy(views.astype(np.float32))  # one cache row per frame
        hidden = rng.normal(size=plans)[self.plan]  # the plan's own, in no input
        self.task_labels = np.stack([seen + hidden, seen, hidden, np.zeros(n)], axis=1).astype(np.float32)
        self.choices = torch.zeros(plans, 1, dtype=torch.long)  # one text shared by all
        self.local_episode = torch.from_numpy(self.plan)
        self.language_states = torch.zeros(1, 3, 384)
        self.language_mask = torch.ones(1, 3, dtype=torch.bool)
        self.numeric = torch.zeros(1, 4, 2 * config.numeric_tag_frequencies + 2)
        self.frames_per_row = len(config.frame_offsets)
        self.task_estimate = None
        self.state_mean, self.state_scale = torch.zeros(63), torch.ones(63)  # the normaliser's, as training's

    def __len__(self) -> int:
        return len(self.plan)

    def vision_rows(self, i: np.ndarray) -> np.ndarray:
        return np.repeat(np.asarray(i)[:, None], self.frames_per_row, axis=1)


# the base-frame estimator with a wide view of the image (the defaults until 2026-12-24): the
# fake samples below say what the image shows, and no world pose
BASE = dict(task_frame="base", task_vision_width=32, task_vision_dropout=0.0)
CROSS_FITTED = dict(task_training_estimate="cross_fitted")  # the head reads the labels by default


def test_cross_fitted_estimates_are_honest_about_what_no_input_predicts(tmp_path):
    torch.manual_seed(0)
    policy = WolfVLAPolicy(small_config(vl_path="task", task_steps=200, task_folds=5, task_width=32, **BASE,
                                        **CROSS_FITTED))
    samples = FakeSamples(policy.config)
    report = fit_task_path(policy, samples, seed=0, out=tmp_path)
    rmse, spread = report["cross_fitted_rmse"], report["target_std"]
    # what the image shows is learnt; the plan's constant cannot be known for a plan the
    # estimator never saw, whereas one that saw the plan recognises its scene (below)
    assert rmse["goal_y_m"] < 0.5 * spread["goal_y_m"]
    assert rmse["sin_heading_error"] > 0.8 * spread["sin_heading_error"]
    assert samples.task_estimate.shape == (len(samples), TASK_DIM)
    assert (tmp_path / "task_estimates.npy").exists() and (tmp_path / "task_fit.json").exists()
    # the policy's own estimator, fitted on every plan, does know their constants: what the
    # head would have trained on without cross-fitting
    from wolfvla.policy.vla.task_path import EstimatorInputs

    with torch.no_grad():
        own = EstimatorInputs(policy, samples)(policy.task.eval(), torch.arange(len(samples)))
    targets = (samples.task_labels - samples.task_labels.mean(0)) / np.maximum(samples.task_labels.std(0), 1e-3)
    in_sample = float(np.sqrt(((own[:, 2].numpy() - targets[:, 2]) ** 2).mean()))
    cross = float(np.sqrt(((samples.task_estimate[:, 2].numpy() - targets[:, 2]) ** 2).mean()))
    assert in_sample < 0.7 * cross


def test_with_labels_the_head_reads_the_targets_and_the_policy_still_fits_its_own_estimator(tmp_path):
    """task_training_estimate=labels: the head's training estimates are the standardised
    targets (no folds fitted), and the policy's own estimator, the one closed loop reads, is
    still fitted on every plan."""
    torch.manual_seed(0)
    settings = dict(vl_path="task", task_steps=200, task_folds=5, task_width=32, **BASE)
    policy = WolfVLAPolicy(small_config(task_training_estimate="labels", **settings))
    samples = FakeSamples(policy.config)
    report = fit_task_path(policy, samples, seed=0, out=tmp_path)
    targets = (samples.task_labels - samples.task_labels.mean(0)) / np.maximum(samples.task_labels.std(0), 1e-3)
    np.testing.assert_allclose(samples.task_estimate.numpy(), targets, atol=1e-6)
    np.testing.assert_allclose(np.load(tmp_path / "task_estimates.npy"), targets, atol=1e-6)
    assert report["folds"] == 0 and report["head_reads"] == "labels" and "cross_fitted_rmse" not in report
    # fitted on every plan, it recognises each plan's constant (in sample, nearly exact)
    assert report["in_sample_rmse"]["sin_heading_error"] < 0.5 * report["target_std"]["sin_heading_error"]
    with pytest.raises(ValueError, match="task_training_estimate"):
        small_config(task_training_estimate="truth", **settings)


def test_an_estimator_that_reads_the_state_learns_what_only_the_state_says_and_follows_it_every_step(tmp_path):
    """task_state: the estimator reads the (normalised) state beside vision and words, so a
    target that only the state predicts is learnt across plans; closed loop the estimate is
    recomputed every step from the current state, vision and words kept from the refresh."""
    torch.manual_seed(0)
    config = small_config(vl_path="task", task_state=True, task_steps=600, task_folds=5, task_width=32, chunk_size=1,
                          **BASE, **CROSS_FITTED)
    policy = WolfVLAPolicy(config)
    samples = FakeSamples(config)
    rng = np.random.default_rng(1)
    samples.state = torch.zeros(len(samples), 63)
    samples.state[:, 0] = torch.from_numpy(rng.normal(size=len(samples)).astype(np.float32))  # the base's x
    samples.task_labels[:, 3] = samples.state[:, 0].numpy()  # what only the state says (goal_x of the base)
    report = fit_task_path(policy, samples, seed=0, out=tmp_path)
    assert report["cross_fitted_rmse"]["cos_heading_error"] < 0.6 * report["target_std"]["cos_heading_error"]
    blind = WolfVLAPolicy(small_config(vl_path="task", task_steps=600, task_folds=5, task_width=32, chunk_size=1,
                                       **BASE, **CROSS_FITTED))
    blind_samples = FakeSamples(blind.config)
    blind_samples.task_labels = samples.task_labels
    (tmp_path / "blind").mkdir()
    blind_report = fit_task_path(blind, blind_samples, seed=0, out=tmp_path / "blind")
    assert blind_report["cross_fitted_rmse"]["cos_heading_error"] > 0.8 * blind_report["target_std"]["cos_heading_error"]

    policy.eval()
    batch = synthetic_batch(config, b=1)
    closed = {k: v for k, v in batch.items() if k not in ("action", "action_is_pad")}
    closed["vision_features"] = closed["vision_features"].mean(dim=(-2, -1))  # as if encoded: pooled cells
    seen, sample = [], policy._sample
    policy._sample = lambda condition, context: seen.append(context[0].clone()) or sample(condition, context)
    encoded = []
    refresh = policy.vision_language
    policy.vision_language = lambda *a, **k: encoded.append(1) or refresh(*a, **k)
    for k in range(3):  # one refresh (vl_refresh_every = 3), three states
        state = closed["observation.state"].clone()
        state[..., 0] += k
        policy.select_action({**closed, "observation.state": state})
    assert len(encoded) == 1 and not torch.equal(seen[0], seen[1]) and not torch.equal(seen[1], seen[2])
    with pytest.raises(ValueError, match="task_state"):
        small_config(task_state=True, vl_path="variational")  # not the task path


def _poses(n: int, rng) -> np.ndarray:
    """[n, 63] full states at random places and headings on the floor, a little tilted."""
    state = np.zeros((n, 63))
    state[:, :2] = rng.uniform(-1.0, 2.0, size=(n, 2))
    state[:, 2] = 0.9
    yaw, roll = rng.uniform(-np.pi, np.pi, size=n), rng.normal(scale=0.05, size=n)
    state[:, 3] = np.sin(roll / 2) * np.cos(yaw / 2)  # quaternion (x, y, z, w) of yaw after roll
    state[:, 4] = -np.sin(roll / 2) * np.sin(yaw / 2)
    state[:, 5] = np.cos(roll / 2) * np.sin(yaw / 2)
    state[:, 6] = np.cos(roll / 2) * np.cos(yaw / 2)
    return state


def test_the_world_frame_is_moved_into_the_base_frame_as_the_clone_does():
    """task_frame=world: the network's world-frame goal goes through the (normalised) state's
    own pose, and comes out as goal_in_base_frame of the raw state."""
    from wolfvla.policy.clone.processor_clone import Goal, goal_in_base_frame
    from wolfvla.policy.vla.fast_head import TaskEstimator

    rng = np.random.default_rng(0)
    raw = _poses(50, rng)
    goal = Goal("walk_around", 1.2, -0.7, 0.9, 0.0)
    mean, scale = rng.normal(size=63), rng.uniform(0.5, 2.0, size=63)
    estimator = TaskEstimator(None, 1, 384, 0, 8, frame="world")
    target_mean, target_std = rng.normal(size=TASK_DIM), rng.uniform(0.5, 2.0, size=TASK_DIM)
    estimator.set_statistics(torch.tensor(mean[:7]), torch.tensor(scale[:7]), torch.tensor(target_mean),
                             torch.tensor(target_std))
    world = torch.tensor([[goal.x, goal.y, np.sin(goal.heading), np.cos(goal.heading)]], dtype=torch.float64)
    normalised = torch.from_numpy((raw - mean) / scale)
    moved = estimator.double().into_base_frame(world.expand(len(raw), -1), normalised)
    np.testing.assert_allclose(moved.numpy(), goal_in_base_frame(raw, goal), atol=1e-5)  # float32 buffers


def test_a_polar_goal_is_the_range_and_bearing_the_clone_parses():
    """task_frame=polar: (range before its softplus, bearing, heading) becomes the Cartesian
    goal the clone parses from a walk-around instruction (range less the standoff, bearing =
    heading); a range is never negative."""
    from wolfvla.policy.clone.processor_clone import Goal
    from wolfvla.policy.vla.fast_head import cartesian_goal
    from wolfvla.scene.tasks import STANDOFF

    goal = Goal.from_instruction("Go to the blue box; it is <DIST>2.82 m away, 144 degrees left</DIST>.")
    r = 2.82 - STANDOFF
    polar = torch.tensor([[np.log(np.expm1(r)), np.radians(144.0), np.radians(144.0)]], dtype=torch.float64)
    np.testing.assert_allclose(cartesian_goal(polar)[0].numpy(),
                               [goal.x, goal.y, np.sin(goal.heading), np.cos(goal.heading)], atol=1e-9)
    behind = cartesian_goal(torch.tensor([[-5.0, 0.0, 0.0]]))  # a range can only shrink to zero
    assert 0.0 < behind[0, 0] < 0.01


@pytest.mark.parametrize("frame", ["world", "polar"])
def test_a_world_frame_estimator_carries_one_goal_to_every_pose_where_a_base_frame_one_cannot(tmp_path, frame):
    """One goal for every plan, the robot at random poses: in the world frame (Cartesian or
    polar) it is a constant (learnt across plans at once); in the base frame it moves with a
    pose the estimator does not read. Closed loop the world-frame estimate follows the state
    every step."""
    torch.manual_seed(0)
    rng = np.random.default_rng(0)
    raw = None
    reports = {}
    for name in (frame, "base"):
        config = small_config(vl_path="task", task_frame=name, task_steps=400, task_folds=5, task_width=32,
                              chunk_size=1, **CROSS_FITTED)
        policy = WolfVLAPolicy(config)
        samples = FakeSamples(config)
        if raw is None:
            from wolfvla.policy.clone.processor_clone import Goal, goal_in_base_frame

            raw = _poses(len(samples), rng)
            labels = goal_in_base_frame(raw, Goal("walk_around", 1.5, 0.5, 0.8, 0.0)).astype(np.float32)
        samples.task_labels = labels
        samples.state = torch.from_numpy(raw).float()  # normalised with mean 0, scale 1 (FakeSamples)
        samples.pooled = samples.pooled[:1].expand(len(samples), -1)  # one scene: the pose is all that varies
        (tmp_path / name).mkdir()
        reports[name] = fit_task_path(policy, samples, seed=0, out=tmp_path / name)
    world, base = reports[frame]["cross_fitted_rmse"], reports["base"]["cross_fitted_rmse"]
    spread = reports[frame]["target_std"]
    assert world["goal_x_m"] < 0.1 * spread["goal_x_m"] and world["sin_heading_error"] < 0.1 * spread["sin_heading_error"]
    assert base["goal_x_m"] > 0.8 * spread["goal_x_m"]

    world_policy = WolfVLAPolicy(small_config(vl_path="task", task_frame=frame, task_width=32, chunk_size=1))
    world_policy.eval()
    batch = synthetic_batch(world_policy.config, b=1)
    closed = {k: v for k, v in batch.items() if k not in ("action", "action_is_pad")}
    closed["vision_features"] = closed["vision_features"].mean(dim=(-2, -1))
    seen, sample = [], world_policy._sample
    world_policy._sample = lambda condition, context: seen.append(context[0].clone()) or sample(condition, context)
    for k in range(3):  # one refresh (vl_refresh_every = 3), three states
        state = closed["observation.state"].clone()
        state[..., 0] += k
        world_policy.select_action({**closed, "observation.state": state})
    assert not torch.equal(seen[0], seen[1]) and not torch.equal(seen[1], seen[2])


def test_task_frame_is_checked(tiny_vla):
    assert small_config(vl_path="variational").task_frame == "polar"  # the default, unread off the task path
    with pytest.raises(ValueError, match="task_frame"):
        small_config(vl_path="task", task_frame="start")
    from lerobot.configs.types import FeatureType, PolicyFeature

    config = small_config(vl_path="task", task_frame="world")
    config.input_features["observation.state"] = PolicyFeature(FeatureType.STATE, (59,))  # proprio: no world pose
    with pytest.raises(ValueError, match="full state"):
        WolfVLAPolicy(config)
    # a proprio run estimates in the base frame unless it names a frame (and then is refused)
    from wolfvla.policy.vla.train import make_config

    assert make_config(tiny_vla["dataset"], state="proprio").task_frame == "base"
    assert make_config(tiny_vla["dataset"], state="full").task_frame == "polar"
    # and reads its state as observed: the default body encoding drops the world pose it lacks
    assert make_config(tiny_vla["dataset"], state="proprio").state_encoding == "raw"
    assert make_config(tiny_vla["dataset"], state="full").state_encoding == "body"
    with pytest.raises(ValueError, match="full state"):
        WolfVLAPolicy(make_config(tiny_vla["dataset"], state="proprio", task_frame="polar"))


def test_the_estimators_vision_and_words_widths_and_dropout_reach_its_network():
    policy = WolfVLAPolicy(small_config(vl_path="task", task_frame="polar", task_vision_width=4,
                                        task_vision_dropout=0.5, task_width=16, task_words_width=3))
    vision, frames = policy.task.vision, len(policy.config.frame_offsets)
    assert vision[-1].out_features == 4 and vision[1].p == 0.5 and policy.task.words.out_features == 3
    assert policy.task.net[0].in_features == 3 + 4 * frames + policy.numeric_mean.numel()
    twin = type(policy.task)(*policy.task.arguments)  # the cross-fit's fresh estimators are built alike
    assert twin.words.out_features == 3 and twin.net[0].in_features == policy.task.net[0].in_features
    with pytest.raises(ValueError, match="task_vision"):
        small_config(vl_path="task", task_vision_dropout=1.0)
    with pytest.raises(ValueError, match="task_words_width"):
        small_config(vl_path="task", task_words_width=0)


def test_task_family_is_read_from_the_words_and_reaches_the_head_as_probabilities(tmp_path):
    """task_family: the estimator also classifies the family; its cross-fitted probabilities
    follow the goal in what the head trains on (and reads closed loop), and a family the
    words say is learnt for plans the fit never saw, where the goal's per-plan constant is not."""
    from wolfvla.policy.clone.processor_clone import FAMILIES

    torch.manual_seed(0)
    settings = dict(vl_path="task", task_steps=200, task_folds=5, task_width=32, **BASE, **CROSS_FITTED)
    policy = WolfVLAPolicy(small_config(task_family=True, **settings))
    assert policy.task.dim == TASK_DIM + len(FAMILIES)
    samples = FakeSamples(policy.config)
    # two sentences, each asking for its own family: plans 0-4 walk forward, 5-9 squat
    samples.choices = torch.from_numpy((np.arange(10) >= 5).astype(np.int64))[:, None]
    samples.language_states = torch.from_numpy(np.random.default_rng(3).normal(size=(2, 3, 384)).astype(np.float32))
    samples.language_mask = torch.ones(2, 3, dtype=torch.bool)
    samples.numeric = torch.zeros(2, 4, 2 * policy.config.numeric_tag_frequencies + 2)
    samples.task_family = np.where(samples.plan >= 5, FAMILIES.index("squat"), FAMILIES.index("walk_forward"))
    torch.manual_seed(0)  # the folds' estimators drawn alike whatever the head's size
    report = fit_task_path(policy, samples, seed=0, out=tmp_path)
    assert samples.task_estimate.shape == (len(samples), TASK_DIM + len(FAMILIES))
    probabilities = samples.task_estimate[:, TASK_DIM:]
    np.testing.assert_allclose(probabilities.sum(-1).numpy(), 1.0, atol=1e-5)
    # chance is 0.5 on plans it never saw; over 12 draws of the initialisation 0.88-1.0
    assert report["cross_fitted_family_accuracy"] > 0.8
    assert report["cross_fitted_rmse"]["sin_heading_error"] > 0.8 * report["target_std"]["sin_heading_error"]
    # the head reads the goal and the seven probabilities; closed loop the estimator gives both
    batch = synthetic_batch(policy.config, b=4)
    batch = {**batch, "vision_features": batch["vision_features"].mean(dim=(-2, -1))}
    condition = policy._condition(batch).shape[1]
    assert policy.head.linears[0].in_features == 16 * 25 + 64 + condition + TASK_DIM + len(FAMILIES)
    closed_loop, _ = policy.vision_language(batch)
    assert closed_loop.shape == (4, TASK_DIM + len(FAMILIES))
    np.testing.assert_allclose(closed_loop[:, TASK_DIM:].sum(-1).detach().numpy(), 1.0, atol=1e-5)
    with pytest.raises(ValueError, match="task_family"):
        small_config(task_family=True, vl_path="narrow")
