"""The fast head (expert=mlp): the VL bottleneck's width reaches the network, the gated
path starts shut and stays shut while training holds it, resampling draws phrasings of
the sample's own plan only, the clone encoding equals the clone's features, and the
probe's rungs differ only in the settings they name; the variational summary samples in
training, reads its mean closed loop, and the loss pays for its nats."""

from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import torch

from wolfvla.policy.vla.modeling_wolfvla import CLONE_FEATURES, WolfVLAPolicy, encoded_state, encoded_state_dim
from wolfvla.policy.vla.processor_wolfvla import training_statistics

from test_vla import small_config, synthetic_batch

ROOT = Path(__file__).resolve().parents[2]


def pooled(batch: dict) -> dict:
    """The cache's rows as the fast head trains on them: cells mean-pooled."""
    return {**batch, "vision_features": batch["vision_features"].mean(dim=(-2, -1))}


@pytest.mark.parametrize("width", [3, 8])
def test_bottleneck_width_reaches_the_network(width):
    config = small_config(vl_path="narrow", vl_width=width)
    policy = WolfVLAPolicy(config)
    frames = len(config.frame_offsets)
    assert policy.summary.dim == width * (1 + frames)
    summary, nats = policy.vision_language(pooled(synthetic_batch(config, b=4)))
    assert nats is None  # only the variational summary prices its nats
    assert summary.shape == (4, width * (1 + frames))
    # the narrow summary is concatenated to the conditioning: the first layer reads it
    condition = policy._condition(synthetic_batch(config, b=4)).shape[1]
    assert policy.head.linears[0].in_features == 16 * 25 + 64 + condition + width * (1 + frames)
    wide = WolfVLAPolicy(small_config(vl_path="wide"))
    assert wide.summary.dim == 384 + 128 * frames


def test_gated_summary_starts_shut_and_opens_only_with_its_gate():
    torch.manual_seed(0)
    policy = WolfVLAPolicy(small_config(vl_path="gated", vl_dropout=0.0)).eval()
    batch = pooled(synthetic_batch(policy.config, b=3))
    other = {**batch, "vision_features": batch["vision_features"] + 5.0, "language_states":
             batch["language_states"] * -1.0}
    tau = torch.full((3,), 0.4)
    condition = policy._condition(batch)

    def velocity(b):
        return policy._velocity(batch["action"], tau, condition, policy.vision_language(b))

    assert torch.equal(velocity(batch), velocity(other))  # gate 0 at the start: VL adds nothing
    with torch.no_grad():
        policy.head.gates.fill_(0.3)
    assert (velocity(batch) - velocity(other)).abs().max() > 1e-3
    policy.vl_open = False  # training's state-first phase: shut whatever the gate says
    assert torch.equal(velocity(batch), velocity(other))
    # the gate penalty counts only while the path is open
    policy.train()
    shut = policy(batch)[0]
    policy.vl_open = True
    opened, info = policy(batch)
    assert "gate" in info and info["gate"] == pytest.approx(np.tanh(0.3), abs=1e-6)
    assert opened.item() != shut.item()


def test_variational_summary_samples_in_training_and_pays_for_its_nats():
    torch.manual_seed(0)
    config = small_config(vl_path="variational", vl_width=4, vl_information_cost=0.5)
    policy = WolfVLAPolicy(config)
    batch = pooled(synthetic_batch(config, b=3))
    frames = len(config.frame_offsets)
    policy.eval()
    mean, nats = policy.vision_language(batch)
    assert mean.shape == (3, 4 * (1 + frames)) and nats.shape == (3,)
    again, _ = policy.vision_language(batch)
    assert torch.equal(mean, again)  # closed loop: the mean, no noise
    # the nats are the KL of N(mean, var) to N(0, 1), from the summary's own (mean, log-var) halves
    summary = policy.summary
    parts = [summary.language(batch["language_states"].float(), batch["language_mask"].bool()),
             summary.vision(batch["vision_features"].float()).flatten(1)]
    halves = torch.cat(parts, -1).unflatten(-1, (1 + frames, 2, 4))
    mu, log_var = halves[:, :, 0].flatten(1), halves[:, :, 1].clamp(-10, 4).flatten(1)
    assert torch.allclose(mean, mu)
    expected = 0.5 * (mu ** 2 + log_var.exp() - 1 - log_var).sum(-1)
    assert torch.allclose(nats, expected, atol=1e-6) and (nats > 0).all()
    policy.train()
    first, _ = policy.vision_language(batch)
    second, _ = policy.vision_language(batch)
    assert not torch.allclose(first, second)  # training reads samples mean + sigma * eps
    torch.manual_seed(1)
    loss, info = policy(batch)
    torch.manual_seed(1)
    policy.config.vl_information_cost = 0.0
    free, _ = policy(batch)
    assert loss.item() == pytest.approx(free.item() + 0.5 * info["vl_nats"], rel=1e-5)
    assert info["vl_nats"] > 0
    # free nats: below them the nats cost a constant (no gradient), above them each one costs
    policy.config.vl_information_cost = 0.5
    for free_nats, priced in ((info["vl_nats"] + 1.0, info["vl_nats"] + 1.0), (info["vl_nats"] / 2, info["vl_nats"])):
        policy.config.vl_free_nats = free_nats
        torch.manual_seed(1)
        loss, _ = policy(batch)
        assert loss.item() == pytest.approx(free.item() + 0.5 * priced, rel=1e-5)
    policy.config.vl_free_nats = info["vl_nats"] + 1.0
    policy.zero_grad()
    torch.manual_seed(1)
    policy(batch)[0].backward()
    with_free = [p.grad.clone() for p in policy.summary.parameters() if p.grad is not None]
    policy.config.vl_information_cost, policy.config.vl_free_nats = 0.0, 0.0
    policy.zero_grad()
    torch.manual_seed(1)
    policy(batch)[0].backward()
    unpriced = [p.grad for p in policy.summary.parameters() if p.grad is not None]
    assert all(torch.allclose(a, b) for a, b in zip(with_free, unpriced))  # under the free nats, no pressure
    with pytest.raises(ValueError, match="vl_free_nats"):
        small_config(vl_path="variational", vl_free_nats=-1.0)


def test_resampling_draws_phrasings_of_its_own_plan_only():
    from wolfvla.instructions import instruct
    from wolfvla.policy.vla.language import parse_numeric_tags
    from wolfvla.policy.vla.samples import plan_phrasings
    from wolfvla.scene.tasks import sample_task

    rows = []
    for k, seed in enumerate((3, 11)):
        task = sample_task("walk_forward", seed, "train")
        own = instruct(task, 1000 + k)["instruction"]  # as generation writes it
        rows.append({"episode_index": k, "plan_id": f"plan{k}", "instruction": own,
                     "scene": json.dumps(task.scene.to_dict()), "params": json.dumps(task.params)})
    table = pd.DataFrame(rows)
    phrasings = plan_phrasings(table, count=12)
    numbers = [parse_numeric_tags(rows[k]["instruction"])[0] for k in range(2)]
    assert not np.allclose(numbers[0], numbers[1])  # two plans, two distances
    for k in range(2):
        texts = phrasings[k]
        assert texts[0] == rows[k]["instruction"] and len(set(texts)) == len(texts) >= 4
        for text in texts:  # every phrasing carries its own plan's numbers, never the other's
            values, present = parse_numeric_tags(text)
            assert present[0] and values[0] == pytest.approx(numbers[k][0], abs=0.006)
    stripped = plan_phrasings(table, count=12, transform=lambda t: "")
    assert all(texts == [""] for texts in stripped.values())


def test_samples_draw_among_their_episodes_phrasings():
    from wolfvla.policy.vla.samples import CachedSamples

    samples = CachedSamples.__new__(CachedSamples)  # only the drawing: two episodes, 3 and 1 phrasings
    samples.choices = torch.tensor([[4, 7, 9], [2, -1, -1]])
    samples.choice_count = torch.tensor([3, 1])
    samples.local_episode = torch.tensor([0, 0, 1, 1])
    torch.manual_seed(0)
    drawn = torch.stack([samples.text_rows(torch.tensor([0, 1, 2, 3])) for _ in range(200)])
    assert set(drawn[:, :2].flatten().tolist()) == {4, 7, 9}
    assert set(drawn[:, 2:].flatten().tolist()) == {2}


def test_clone_encoding_reads_the_clones_features():
    from wolfvla.policy.clone.processor_clone import Goal, features

    rng = np.random.default_rng(0)
    states = rng.normal(size=(50, 63))
    states[:, 3:7] = [0.0, 0.0, 0.1, 1.0]
    stats = training_statistics(states, rng.normal(size=(50, 25)))
    config = small_config(state_encoding="clone", numeric_tags=False, vl_path="none")
    policy = WolfVLAPolicy(config)
    text = "Walk forward <DIST>1.40 m</DIST> to the red cube"
    raw = features(states, Goal.from_instruction(text))
    assert raw.shape[1] == encoded_state_dim("clone")
    policy.set_clone_statistics(stats["observation.state"], raw.mean(0), raw.std(0) + 1.0)
    normalised = (torch.as_tensor(states, dtype=torch.float32) - stats["observation.state"]["mean"]) / \
        stats["observation.state"]["std"]
    from_state = policy._condition({"observation.state": normalised, "task": [text] * 50})
    from_cache = policy._condition({"observation.state": normalised,
                                    CLONE_FEATURES: torch.as_tensor(raw, dtype=torch.float32)})
    assert torch.allclose(from_state, from_cache, atol=1e-4)
    assert torch.allclose(from_cache, torch.as_tensor((raw - raw.mean(0)) / (raw.std(0) + 1.0),
                                                      dtype=torch.float32), atol=1e-5)
    with pytest.raises(ValueError, match="full state"):
        from lerobot.configs.types import FeatureType, PolicyFeature

        from wolfvla.policy.vla.configuration_wolfvla import WolfVLAConfig

        WolfVLAPolicy(WolfVLAConfig(input_features={"observation.state": PolicyFeature(FeatureType.STATE, (59,))},
                                    output_features={"action": PolicyFeature(FeatureType.ACTION, (25,))},
                                    state_encoding="clone", device="cpu", push_to_hub=False))


def test_body_encoding_hides_where_the_robot_is_in_the_world():
    """``state_encoding="body"``: two states that differ only in the world x, y and yaw give
    the head the same conditioning; one that leans differs."""
    from wolfvla.policy.clone.processor_clone import body_state

    rng = np.random.default_rng(1)
    states = rng.normal(size=(40, 63))
    states[:, 3:7] = [0.0, 0.0, 0.0, 1.0]
    stats = training_statistics(states, rng.normal(size=(40, 25)))
    policy = WolfVLAPolicy(small_config(state_encoding="body", numeric_tags=False, vl_path="none"))
    raw = body_state(states)
    assert raw.shape[1] == encoded_state_dim("body") == 59
    policy.set_clone_statistics(stats["observation.state"], raw.mean(0), raw.std(0) + 1.0)
    moved = states.copy()
    moved[:, :2] += [3.0, -2.0]
    yaw = 0.7  # a turn about z: the quaternion (x, y, z, w)
    moved[:, 3:7] = [0.0, 0.0, np.sin(yaw / 2), np.cos(yaw / 2)]
    leaning = states.copy()
    leaning[:, 3:7] = [np.sin(0.1), 0.0, 0.0, np.cos(0.1)]

    def condition(raw_states):
        normalised = (torch.as_tensor(raw_states, dtype=torch.float32) - stats["observation.state"]["mean"]) / \
            stats["observation.state"]["std"]
        return policy._condition({"observation.state": normalised, "task": ["Walk forward."] * len(raw_states)})

    assert torch.allclose(condition(states), condition(moved), atol=1e-4)
    assert not torch.allclose(condition(states), condition(leaning), atol=1e-2)


def test_the_clock_reaches_the_head_and_counts_the_steps_since_reset():
    from wolfvla.policy.vla.modeling_wolfvla import CLOCK, CLOCK_SCALE_S

    config = small_config(clock=True, vl_path="none")
    policy = WolfVLAPolicy(config).eval()
    plain = WolfVLAPolicy(small_config(vl_path="none"))
    assert policy.head.linears[0].in_features == plain.head.linears[0].in_features + 1
    batch = synthetic_batch(config, b=2)
    at = {t: policy._condition({**batch, CLOCK: torch.full((2, 1), t)}) for t in (0.0, 0.7)}
    changed = (at[0.0] != at[0.7]).any(0)
    assert changed.sum() == 1 and torch.equal(at[0.7][:, changed], torch.full((2, 1), 0.7))
    seen = []
    sample = policy._sample
    policy._sample = lambda condition, context: seen.append(condition[:, changed].clone()) or sample(condition, context)
    closed = {k: v for k, v in batch.items() if k not in ("action", "action_is_pad")}
    for _ in range(3):
        policy.select_action(closed)
    policy.reset()
    policy.select_action(closed)
    step = 0.03 / CLOCK_SCALE_S  # one 30 ms control step
    assert [round(float(c[0, 0]) / step, 6) for c in seen] == [0, 1, 2, 0]
    with pytest.raises(ValueError, match="clock"):
        small_config(clock=True, expert="dit")


def test_training_samples_read_each_frames_clock():
    from wolfvla.policy.vla.modeling_wolfvla import CLOCK, CLOCK_SCALE_S
    from wolfvla.policy.vla.samples import CachedSamples

    samples = CachedSamples.__new__(CachedSamples)  # two episodes of 3 and 2 frames
    samples.config = small_config(clock=True, vl_path="none", numeric_tags=False)
    samples.frame = np.array([0, 1, 2, 0, 1])
    samples.end = np.array([3, 3, 3, 5, 5])
    samples.state, samples.action = torch.zeros(5, 63), torch.zeros(5, 25)
    samples.clone = samples.task_estimate = samples.shifts = samples.height_drop_m = None
    samples.choices, samples.choice_count = torch.tensor([[0], [0]]), torch.tensor([1, 1])
    samples.local_episode = torch.tensor([0, 0, 0, 1, 1])
    clock = samples.batch(torch.tensor([2, 3, 4]))[CLOCK]
    assert torch.allclose(clock[:, 0], torch.tensor([2, 0, 1]) * 0.03 / CLOCK_SCALE_S)


def test_the_lowest_height_remembers_the_deepest_drop_since_reset():
    """lowest_height: closed loop the head reads how far the base has dropped below its start
    at most (a squat that has ended reads its depth, one not begun reads 0); reset forgets."""
    from wolfvla.policy.vla.modeling_wolfvla import LOWEST_HEIGHT

    config = small_config(lowest_height=True, vl_path="none", state_encoding="raw")
    policy = WolfVLAPolicy(config).eval()
    plain = WolfVLAPolicy(small_config(vl_path="none", state_encoding="raw"))
    assert policy.head.linears[0].in_features == plain.head.linears[0].in_features + 1
    batch = {k: v for k, v in synthetic_batch(config, b=1).items() if k not in ("action", "action_is_pad")}
    column = 63  # after the raw state, before the tags' numbers
    given = policy._condition({**batch, LOWEST_HEIGHT: torch.tensor([[0.4]])})
    assert given[0, column].item() == pytest.approx(0.4)
    seen, sample = [], policy._sample
    policy._sample = lambda condition, context: seen.append(condition[0, column].item()) or sample(condition, context)
    heights = [0.0, -0.5, -1.0, -0.3, 0.0]  # standardised base z: down into a squat and back up
    for z in heights:
        state = batch["observation.state"].clone()
        state[0, 2] = z
        policy.select_action({**batch, "observation.state": state})
    assert seen == pytest.approx([0.0, 0.5, 1.0, 1.0, 1.0])
    policy.reset()
    policy.select_action(batch)
    assert seen[-1] == 0.0
    with pytest.raises(ValueError, match="lowest_height"):
        small_config(lowest_height=True, expert="dit")


def test_training_samples_read_each_frames_deepest_drop_in_the_states_units():
    from wolfvla.policy.vla.modeling_wolfvla import LOWEST_HEIGHT
    from wolfvla.policy.vla.samples import CachedSamples, height_drops

    height = np.array([1.0, 0.9, 0.95, 1.0, 0.8, 0.7, 0.75])  # episodes of 4 and 3 frames
    episode = np.array([3, 3, 3, 3, 5, 5, 5])
    np.testing.assert_allclose(height_drops(height, episode), [0, 0.1, 0.1, 0.1, 0, 0.1, 0.1], atol=1e-6)
    samples = CachedSamples.__new__(CachedSamples)
    samples.config = small_config(lowest_height=True, vl_path="none", numeric_tags=False)
    samples.frame, samples.end = np.array([0, 1, 2, 3, 0, 1, 2]), np.array([4, 4, 4, 4, 7, 7, 7])
    samples.state, samples.action = torch.zeros(7, 63), torch.zeros(7, 25)
    samples.state_scale = torch.full((63,), 0.05)
    samples.clone = samples.task_estimate = samples.shifts = None
    samples.height_drop_m = height_drops(height, episode)
    samples.choices, samples.choice_count = torch.tensor([[0], [0]]), torch.tensor([1, 1])
    samples.local_episode = torch.tensor([0, 0, 0, 0, 1, 1, 1])
    drop = samples.batch(torch.tensor([0, 2, 6]))[LOWEST_HEIGHT]
    assert torch.allclose(drop[:, 0], torch.tensor([0.0, 2.0, 2.0]), atol=1e-5)  # 0.1 m over a std of 0.05 m


WALKS = ["Walk <DIST>1.00 m</DIST> to the red box.", "Walk <DIST>2.00 m</DIST> to the red box.",
         "Walk to the cone <DIST>2.10 m away, 90 degrees left</DIST>.", "Turn <DIST>158 degrees left</DIST>.",
         "Walk to the cone <DIST>1.60 m away, 30 degrees right</DIST>."]


def test_origin_shifts_move_the_start_along_the_tasks_axis_within_its_numbers_range():
    from wolfvla.policy.vla.origin_shift import OriginShifts

    families = ["walk_forward", "walk_forward", "walk_around", "turn", "walk_around"]
    shifts = OriginShifts.for_rows(families, WALKS, 0.5)
    np.testing.assert_allclose(shifts.bounds[:3], [[0.0, 0.5], [-0.5, 0.0], [-0.5, 0.0]])  # the ranges' ends
    np.testing.assert_allclose(shifts.direction[[0, 1, 2, 4]], [[1, 0], [1, 0], [0, 1], [0.866, -0.5]], atol=1e-3)
    assert list(shifts.field) == [0, 0, 0, -1, 0] and list(shifts.free) == [False, False, False, True, False]
    torch.manual_seed(0)
    rows = np.array([0, 1, 2, 3, 4] * 40)
    plane, numbers = shifts.draw(rows)
    s, along = numbers[:, 0] * 5.0, torch.from_numpy(rows != 3)  # the distance's plain value is metres over 5
    assert torch.allclose(plane[along].norm(dim=1), s[along].abs(), atol=1e-6)  # position and number move alike
    assert (s[rows == 0] >= 0).all() and (s[rows == 1] <= 0).all() and s.abs().max() <= 0.5 and s.abs().max() > 0.3
    assert (numbers[rows == 3] == 0).all() and plane[rows == 3].abs().max() > 0.1  # the turn: anywhere, no number


def test_a_shifted_sample_keeps_the_goals_offset_and_its_action():
    from wolfvla.dataset import schema
    from wolfvla.policy.vla.modeling_wolfvla import NUMERIC_TAGS, numeric_tag_tokens
    from wolfvla.policy.vla.origin_shift import OriginShifts
    from wolfvla.policy.vla.samples import CachedSamples

    samples = CachedSamples.__new__(CachedSamples)  # two walk-forward episodes of 2 frames
    samples.config = small_config(vl_path="none", origin_shift_m=0.5, state_encoding="raw")
    samples.frame, samples.end = np.array([0, 1, 0, 1]), np.array([2, 2, 4, 4])
    samples.state, samples.action = torch.randn(4, 63), torch.randn(4, 25)
    samples.state_scale = torch.full((63,), 0.8)
    samples.clone = samples.task_estimate = samples.height_drop_m = None
    samples.choices, samples.choice_count = torch.tensor([[0], [1]]), torch.tensor([1, 1])
    samples.local_episode = torch.tensor([0, 0, 1, 1])
    samples.numeric = numeric_tag_tokens(WALKS[:2], 0)
    samples.shifts = OriginShifts.for_rows(["walk_forward"] * 2, WALKS[:2], 0.5)
    index = torch.tensor([0, 1, 2, 3])
    batch = samples.batch(index)
    moved_x = (batch[schema.STATE_KEY][:, 0] - samples.state[index, 0]) * 0.8
    moved_number = (batch[NUMERIC_TAGS][:, 0, 1] - samples.numeric[[0, 0, 1, 1], 0, 1]) * 5.0
    assert moved_x.abs().max() > 0.01 and torch.allclose(moved_x, moved_number, atol=1e-5)
    assert torch.equal(batch[schema.STATE_KEY][:, 2:], samples.state[index, 2:])
    assert torch.equal(batch[schema.ACTION_KEY][:, 0], samples.action[index])
    with pytest.raises(ValueError, match="origin_shift_m"):
        small_config(origin_shift_m=0.5, state_encoding="clone", numeric_tags=False)


def test_probe_rungs_differ_only_in_the_settings_they_name():
    spec = importlib.util.spec_from_file_location("vla_probe", ROOT / "benchmarks" / "vla_probe.py")
    probe = importlib.util.module_from_spec(spec)
    sys.modules["vla_probe"] = probe  # dataclasses look their module up
    spec.loader.exec_module(probe)
    for name, rung in probe.RUNGS.items():
        config, image = probe.resolved(name)
        small_config(**config)  # every rung is a valid WOLF-VLA configuration
        if rung.parent is None:
            continue
        parent, parent_image = probe.resolved(rung.parent)
        changed = {k for k in set(config) | set(parent) if config.get(k) != parent.get(k)}
        assert changed == set(rung.config), name  # exactly what it names, and each really changes
        assert (image != parent_image) == (rung.image is not None and rung.image != parent_image), name
    # the default rung is the package's defaults, camera on
    assert probe.resolved("wolfvla") == ({}, True)


def test_augmented_views_differ_and_are_reproducible():
    from wolfvla.policy.vla.augment import augment_frame

    rng = np.random.default_rng(0)
    frame = np.zeros((224, 224, 3), dtype=np.uint8)
    frame[80:150, 90:140] = (200, 40, 40)  # a red target on a dark floor
    frame += rng.integers(0, 30, frame.shape, dtype=np.uint8)
    views = [augment_frame(frame, np.random.default_rng([7, v])) for v in range(3)]
    assert all(v.shape == frame.shape and v.dtype == np.uint8 for v in views)
    assert all(np.abs(v.astype(int) - frame).mean() > 2 for v in views)  # each one perturbed
    assert np.abs(views[0].astype(int) - views[1]).mean() > 2  # and different from each other
    assert np.array_equal(views[0], augment_frame(frame, np.random.default_rng([7, 0])))  # seeded
    red = [(v[..., 0].astype(int) - v[..., 1] > 80).mean() for v in views]
    assert min(red) > 0.02  # the target stays in view


def test_samples_draw_a_view_of_each_frame():
    from wolfvla.policy.vla.samples import CachedSamples

    samples = CachedSamples.__new__(CachedSamples)
    samples.pooled = torch.arange(2 * 3 * 1280, dtype=torch.float32).view(2, 3, 1280)  # 2 rows, clean + 2 views
    rows = torch.tensor([[0, 1]] * 300)
    torch.manual_seed(0)
    drawn = samples.pooled_rows(rows)
    assert drawn.shape == (300, 2, 1280)
    assert {int(x) // 1280 for x in drawn[:, 0, 0]} == {0, 1, 2} and {int(x) // 1280 for x in drawn[:, 1, 0]} == {3, 4, 5}


def test_tag_numbers_reach_the_head_standardised():
    """Scaled only to [-1, 1] a distance varies by ~0.05 over the training plans; the head
    reads it standardised like the state (statistics saved with the weights)."""
    from wolfvla.policy.vla.language import numeric_tag_features

    policy = WolfVLAPolicy(small_config(vl_path="none", state_encoding="raw"))
    texts = [f"Walk forward <DIST>{d:.2f} m</DIST> to the red cube" for d in np.linspace(1.25, 2.1, 20)]
    numeric = numeric_tag_features(texts, policy.config.numeric_tag_frequencies).flatten(1).numpy()
    stats = training_statistics(numeric, np.zeros((20, 25)))["observation.state"]
    policy.set_numeric_statistics(stats["mean"], stats["std"])
    condition = policy._condition({"observation.state": torch.zeros(20, 63), "task": texts})
    distance = condition[:, 63 + 1]  # the first field's plain value, after its presence flag
    assert numeric[:, 1].std() < 0.1 and distance.std().item() == pytest.approx(1.0, abs=0.05)
    assert distance.mean().item() == pytest.approx(0.0, abs=1e-5)
    assert torch.equal(condition[:, 63], torch.zeros(20))  # a constant presence flag stays put, not blown up


def test_without_dist_numbers_the_head_reads_only_the_height_and_the_estimator_still_reads_all():
    """head_dist_numbers=False: the DIST values are gone from the head's conditioning (their
    presence flags and the HEIGHT value stay), and the task estimator reads them as before."""
    from wolfvla.policy.vla.language import numeric_tag_features

    texts = [f"Squat in front of the red cube <DIST>{d:.2f} m</DIST> ahead, lowering your hips to "
             f"<HEIGHT>{h:.2f} m</HEIGHT>, then stand up." for d, h in zip(np.linspace(1.2, 2.1, 20),
                                                                        np.linspace(0.86, 0.98, 20))]
    numeric = numeric_tag_features(texts, 0).flatten(1).numpy()
    stats = training_statistics(numeric, np.zeros((20, 25)))["observation.state"]
    conditions, estimates = {}, {}
    for reads in (True, False):
        torch.manual_seed(0)
        policy = WolfVLAPolicy(small_config(vl_path="task", head_dist_numbers=reads, state_encoding="raw")).eval()
        policy.set_numeric_statistics(stats["mean"], stats["std"])
        batch = synthetic_batch(policy.config, b=20)
        batch = {**batch, "vision_features": batch["vision_features"].mean(dim=(-2, -1)), "task": texts,
                 "numeric_tags": torch.from_numpy(numeric).reshape(20, 4, 2)}
        conditions[reads] = policy._condition(batch)[:, 63:]
        with torch.no_grad():
            estimates[reads] = policy.vision_language(batch)[0]  # no estimate in the batch: the estimator's
    distance, height = 1, 3 * 2 + 1  # the plain values after each field's presence flag
    assert conditions[True][:, distance].std() > 0.5 and torch.equal(conditions[False][:, distance], torch.zeros(20))
    torch.testing.assert_close(conditions[False][:, height], conditions[True][:, height])
    assert conditions[False][:, height].std() > 0.5
    torch.testing.assert_close(estimates[False], estimates[True])  # the estimator: the same inputs, the same output
    with pytest.raises(ValueError, match="head_dist_numbers"):
        small_config(vl_path="none", head_dist_numbers=False)


def test_a_config_that_no_longer_describes_its_weights_is_refused(tmp_path):
    """LeRobot loads non-strictly by default (what does not match stays at random init);
    the benchmark's loader is strict, so an edited or stale config.json cannot be examined
    as another network."""
    from wolfvla.benchmark.lerobot_policy import LeRobotCheckpointPolicy
    from wolfvla.policy.vla.processor_wolfvla import make_wolfvla_pre_post_processors

    config = small_config(image_size=224, film="time+condition", vl_path="none")
    policy = WolfVLAPolicy(config)
    rng = np.random.default_rng(0)
    pre, post = make_wolfvla_pre_post_processors(config, training_statistics(rng.normal(size=(50, 63)),
                                                                             rng.normal(size=(50, 25))))
    folder = tmp_path / "pretrained_model"
    for part in (policy, pre, post):
        part.save_pretrained(folder)
    observation = {"state": np.zeros(63), "image": np.zeros((224, 224, 3), np.uint8),
                   "instruction": "Walk forward <DIST>1.2 m</DIST> to the red cube"}
    LeRobotCheckpointPolicy(folder).reset(observation)  # as saved: loads
    stored = json.loads((folder / "config.json").read_text())
    (folder / "config.json").write_text(json.dumps({**stored, "film": "none"}))
    with pytest.raises(RuntimeError, match="film"):
        LeRobotCheckpointPolicy(folder).reset(observation)


def test_body_family_encoding_is_the_clone_features_without_the_goal_offset():
    """``state_encoding="body_family"``: the clone's inputs but the goal's offset (the head
    gets that from the task estimate): the family one-hot and the height stay, and two
    instructions that differ only in their distance encode the same."""
    from wolfvla.policy.clone.processor_clone import BODY_DIM, FAMILIES, body_state

    rng = np.random.default_rng(2)
    states = rng.normal(size=(5, 63))
    states[:, 3:7] = [0.0, 0.0, 0.0, 1.0]
    near = "Go to the blue box; it is <DIST>1.50 m away, 30 degrees left</DIST>."
    far = "Go to the blue box; it is <DIST>3.10 m away, 30 degrees left</DIST>."
    encoded = encoded_state(states, [near] * 5, "body_family")
    assert encoded.shape == (5, encoded_state_dim("body_family")) == (5, BODY_DIM + 1 + len(FAMILIES))
    np.testing.assert_allclose(encoded[:, :BODY_DIM], body_state(states))
    assert encoded[:, BODY_DIM + 1 + FAMILIES.index("walk_around")].tolist() == [1.0] * 5
    np.testing.assert_array_equal(encoded, encoded_state(states, [far] * 5, "body_family"))
    assert not np.allclose(encoded_state(states, [near] * 5, "clone"), encoded_state(states, [far] * 5, "clone"))
