"""WOLF-VLA: the flow head learns, chunks come out in the right shape and scale, the two
rates hold, checkpoints round-trip through LeRobot's own loading, training resumes
exactly, and the feature cache follows its dataset."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest
import torch

from lerobot.configs.types import FeatureType, PolicyFeature

from wolfvla.policy.vla import flow
from wolfvla.policy.vla.configuration_wolfvla import WolfVLAConfig
from wolfvla.policy.vla.modeling_wolfvla import (LANGUAGE_MASK, LANGUAGE_STATES, NUMERIC_TAGS, VISION_FEATURES,
                                                 WolfVLAPolicy, vision_cells)
from wolfvla.policy.vla.processor_wolfvla import make_wolfvla_pre_post_processors, training_statistics

# chunks of GR00T's 16 (the default is 1), so that the chunk machinery (padding, queues,
# ensembles) is exercised
# the flow head's mechanics (K Euler steps, the chunk); the default regression head is named where tested
SMALL = dict(hidden_dim=32, num_heads=2, adapter_layers=1, expert_layers=2, feedforward_mult=2, image_size=64,
             mlp_width=64, chunk_size=16, head="flow", task_steps=20, task_width=32)
EXPERTS = ["mlp", "dit"]


def small_config(**overrides) -> WolfVLAConfig:
    settings = {**SMALL, **overrides}
    inputs = {"observation.state": PolicyFeature(FeatureType.STATE, (63,)),
              "observation.images.ego": PolicyFeature(FeatureType.VISUAL, (3, settings["image_size"],
                                                                           settings["image_size"]))}
    return WolfVLAConfig(input_features=inputs, output_features={"action": PolicyFeature(FeatureType.ACTION, (25,))},
                         device="cpu", push_to_hub=False, **settings)


def synthetic_batch(config: WolfVLAConfig, b: int = 8, seed: int = 0) -> dict:
    g = torch.Generator().manual_seed(seed)
    side = int(vision_cells(config.image_size) ** 0.5)
    return {"observation.state": torch.randn(b, 63, generator=g),
            "action": torch.randn(b, config.chunk_size, 25, generator=g),
            "action_is_pad": torch.zeros(b, config.chunk_size, dtype=torch.bool),
            VISION_FEATURES: torch.randn(b, len(config.frame_offsets), 1280, side, side, generator=g),
            LANGUAGE_STATES: torch.randn(b, 5, 384, generator=g), LANGUAGE_MASK: torch.ones(b, 5, dtype=torch.bool),
            NUMERIC_TAGS: torch.randn(b, 4, 2 * config.numeric_tag_frequencies + 2, generator=g)}


def test_beta_time_schedule_weights_the_noisy_end():
    torch.manual_seed(0)
    tau = flow.sample_time(20_000, "beta")
    assert 0.0 <= tau.min() and tau.max() < 0.999
    # tau = 0.999 (1 - u), u ~ Beta(1.5, 1): E[u] = 0.6, so E[tau] = 0.3996, and more mass near 0
    assert abs(tau.mean().item() - 0.3996) < 0.01
    assert (tau < 0.5).float().mean() > 0.6
    uniform = flow.sample_time(20_000, "uniform")
    assert abs(uniform.mean().item() - 0.5) < 0.01


def test_euler_integrates_a_constant_velocity_exactly():
    start = torch.zeros(2, 16, 25)
    target = torch.randn(2, 16, 25)
    out = flow.euler_sample(lambda a, tau: target - start, start, steps=4)
    assert torch.allclose(out, target, atol=1e-6)
    a_tau, velocity = flow.interpolate(target, start, torch.tensor([0.25, 1.0]))
    assert torch.allclose(a_tau[1], target[1]) and torch.allclose(velocity, target - start)


@pytest.mark.parametrize("expert", EXPERTS)
@pytest.mark.parametrize("head", ["flow", "regression"])
def test_overfits_one_batch(head, expert):
    torch.manual_seed(0)
    # the MLP carries the noisy chunk (16 x 25 = 400 values) through its width: it needs more than 400
    config = small_config(head=head, noise_start=False, num_inference_steps=8, expert=expert, vl_path="narrow",
                          vl_dropout=0.0, mlp_width=512)
    policy = WolfVLAPolicy(config)
    batch = synthetic_batch(config)
    optimiser = torch.optim.Adam(policy.parameters(), lr=3e-3 if expert == "dit" else 1e-3)
    losses = []
    for _ in range(500 if head == "flow" else 200):
        loss, _ = policy(batch)
        losses.append(loss.item())
        optimiser.zero_grad()
        loss.backward()
        optimiser.step()
    # the flow loss is noisy (random tau and noise each step) and keeps a floor (near
    # tau = 1 the noise cannot be read back from a_tau): compare the last 50 steps' mean.
    # The MLP's floor is higher: near tau = 0 its target a - eps needs the 400 noise values
    # carried through its layers, which the DiT's per-token path does more easily
    floor = {"regression": 0.02, "flow": 0.2 if expert == "dit" else 0.6}[head]
    assert np.mean(losses[-50:]) < floor * losses[0]
    policy.eval()
    chunk = policy.predict_action_chunk(batch)
    assert chunk.shape == (8, 16, 25)
    # the sampled chunk lands near its target: targets are N(0, 1), a blind guess errs by 0.8
    assert (chunk - batch["action"]).abs().mean() < (0.25 if head == "flow" else 0.1)


def test_state_conditioning_reaches_every_block_only_when_asked():
    """``token+adaln`` adds the state to the flow-time modulation; ``token`` (GR00T) keeps
    the state a sequence token only. With the expert's self-attention blocks cut out
    (every block cross-attends), only the AdaLN route can carry the state."""
    with pytest.raises(ValueError, match="state_conditioning"):
        small_config(state_conditioning="film")
    outputs = {}
    for mode in ("token", "token+adaln"):
        torch.manual_seed(0)
        policy = WolfVLAPolicy(small_config(state_conditioning=mode, expert="dit", numeric_tags=False))
        for block in policy.expert.blocks:
            block.cross = True
        for block in [*policy.expert.blocks, policy.expert.norm_out]:  # AdaLN starts at zero: open it
            norm = block.norm1 if hasattr(block, "norm1") else block
            torch.nn.init.normal_(norm.modulation[1].weight, std=0.5)
        batch = synthetic_batch(policy.config, b=2)
        other = {**batch, "observation.state": batch["observation.state"] + 1.0}
        tau = torch.full((2,), 0.5)
        run = [policy.expert(batch["action"], tau, policy.expert.state_token(b["observation.state"]),
                             *policy.vision_language(b)) for b in (batch, other)]
        outputs[mode] = (run[0] - run[1]).abs().max().item()
    assert outputs["token"] < 1e-6 < 1e-3 < outputs["token+adaln"]


@pytest.mark.parametrize("expert", EXPERTS)
def test_padded_chunk_steps_do_not_count(expert):
    torch.manual_seed(0)
    config = small_config(head="regression", expert=expert)
    policy = WolfVLAPolicy(config)
    batch = synthetic_batch(config, b=4)
    batch["action_is_pad"][:, 8:] = True
    torch.manual_seed(1)  # the same draws (the variational summary samples in training) for both losses
    loss, _ = policy(batch)
    batch["action"][:, 8:] += 100.0  # changing padded targets changes nothing
    torch.manual_seed(1)
    assert torch.isclose(policy(batch)[0], loss)


def test_postprocessor_scales_chunks_back_to_radians():
    config = small_config()
    rng = np.random.default_rng(0)
    states, actions = rng.normal(size=(500, 63)), rng.normal(0.1, 0.02, size=(500, 25))
    states[:, 5] = 0.3  # a constant feature keeps unit scale instead of dividing by ~0
    stats = training_statistics(states, actions)
    assert stats["observation.state"]["std"][5] == 1.0
    pre, post = make_wolfvla_pre_post_processors(config, stats)
    normalised = torch.zeros(1, 25)
    assert torch.allclose(post(normalised), stats["action"]["mean"][None], atol=1e-6)
    assert torch.allclose(post(torch.ones(1, 25)), (stats["action"]["mean"] + stats["action"]["std"])[None],
                          atol=1e-6)
    out = pre({"observation.state": torch.as_tensor(states[0], dtype=torch.float32),
               "observation.images.ego": torch.zeros(3, 64, 64), "task": "walk"})
    assert out["observation.state"].shape == (1, 63)
    expected = (states[0] - states.mean(0)) / np.where(states.std(0) < 1e-3, 1.0, states.std(0))
    assert np.allclose(out["observation.state"][0].numpy(), expected, atol=1e-4)


class CountingExpert(torch.nn.Module):
    def __init__(self, inner):
        super().__init__()
        self.inner, self.calls = inner, 0

    def state_token(self, state):
        return self.inner.state_token(state)

    def gate_values(self):
        return self.inner.gate_values()

    def forward(self, *args):
        self.calls += 1
        return self.inner(*args)


def count_expert_calls(policy) -> CountingExpert:
    """Wrap the policy's action network (``head`` for the MLP, ``expert`` for the DiT)."""
    name = "head" if policy.config.expert == "mlp" else "expert"
    setattr(policy, name, CountingExpert(getattr(policy, name)))
    return getattr(policy, name)


def closed_loop_observation(config):
    return {"observation.state": torch.zeros(1, 63), "observation.images.ego": torch.rand(1, 3, 64, 64),
            "task": ["Walk forward <DIST>1.2 m</DIST> to the red cube"]}


@pytest.mark.parametrize("expert", EXPERTS)
def test_two_rates_refresh_vision_language_every_m_steps(monkeypatch, expert):
    config = small_config(vl_refresh_every=3, num_inference_steps=4, expert=expert)
    policy = WolfVLAPolicy(config).eval()
    refreshes = []
    original = policy.vision_language
    monkeypatch.setattr(policy, "vision_language", lambda batch, history=None: refreshes.append(1) or
                        original(batch, history))
    counter = count_expert_calls(policy)
    obs = closed_loop_observation(config)
    actions = [policy.select_action(obs) for _ in range(7)]
    assert len(refreshes) == 3  # steps 0, 3, 6
    assert counter.calls == 7 * 4  # the action expert every step, K Euler steps each
    assert actions[0].shape == (1, 25)
    policy.reset()
    policy.select_action(obs)
    assert len(refreshes) == 4  # a new episode refreshes at once


def test_longer_action_steps_query_once_per_chunk_part():
    config = small_config(n_action_steps=4, num_inference_steps=2)
    policy = WolfVLAPolicy(config).eval()
    counter = count_expert_calls(policy)
    obs = closed_loop_observation(config)
    for _ in range(8):
        policy.select_action(obs)
    assert counter.calls == 2 * 2


def test_temporal_ensemble_averages_overlapping_chunks():
    config = small_config(temporal_ensemble_coeff=0.0, num_inference_steps=1, head="regression")
    policy = WolfVLAPolicy(config).eval()
    chunks = [torch.full((1, 16, 25), float(k)) for k in range(3)]
    for chunk in chunks:
        out = policy._ensembled(chunk)
    # with coefficient 0 every overlapping chunk weighs the same: mean of 0, 1, 2
    assert torch.allclose(out, torch.full((1, 25), 1.0))


@pytest.mark.parametrize("expert", EXPERTS)
def test_checkpoint_round_trip_gives_identical_actions(tmp_path, expert):
    from wolfvla.benchmark.lerobot_policy import LeRobotCheckpointPolicy

    torch.manual_seed(0)
    config = small_config(image_size=224, expert=expert, **({"vl_path": "gated"} if expert == "mlp" else {}))
    policy = WolfVLAPolicy(config)
    if expert == "mlp":  # open the gated VL path, so that its weights must round-trip too
        with torch.no_grad():
            policy.head.gates.fill_(0.5)
    rng = np.random.default_rng(1)
    stats = training_statistics(rng.normal(size=(100, 63)), rng.normal(size=(100, 25)) * 0.05)
    pre, post = make_wolfvla_pre_post_processors(config, stats)
    folder = tmp_path / "pretrained_model"
    policy.save_pretrained(folder)
    pre.save_pretrained(folder)
    post.save_pretrained(folder)
    assert {"config.json", "model.safetensors", "policy_preprocessor.json"} <= {p.name for p in folder.iterdir()}
    loaded = LeRobotCheckpointPolicy(folder)
    assert loaded.name == "wolfvla" and loaded.needs_images and not loaded.sees_reference
    assert not hasattr(loaded, "give_reference")
    observation = {"state": rng.normal(size=63), "image": rng.integers(0, 255, (224, 224, 3), dtype=np.uint8),
                   "instruction": "Walk forward <DIST>1.2 m</DIST> to the red cube"}
    loaded.reset(observation)
    torch.manual_seed(5)
    first = loaded.act(observation)
    loaded.reset(observation)
    torch.manual_seed(5)
    again = loaded.act(observation)
    # the same weights by hand: LeRobot's own class loading, same seed, same action
    from lerobot.policies.factory import get_policy_class
    direct = get_policy_class("wolfvla").from_pretrained(folder).eval()
    batch = pre({"observation.state": torch.as_tensor(observation["state"], dtype=torch.float32),
                 "observation.images.ego": torch.from_numpy(observation["image"]).permute(2, 0, 1).float() / 255,
                 "task": observation["instruction"]})
    torch.manual_seed(5)
    by_hand = post(direct.select_action(batch)).reshape(-1).numpy()
    assert first.shape == (25,) and np.array_equal(first, again)
    assert np.allclose(first, by_hand, atol=1e-6)
    with pytest.raises(ValueError, match="63-value state"):
        loaded.reset({**observation, "state": np.zeros(59)})


def test_training_resumes_exactly(tiny_vla, tmp_path):
    from safetensors.torch import load_file

    from wolfvla.policy.vla.train import TrainSettings, train_vla

    dataset, cache = tiny_vla["dataset"], tiny_vla["cache"]
    small = {k: v for k, v in SMALL.items() if k != "image_size"}
    straight = train_vla(dataset, tmp_path / "straight", TrainSettings(steps=6, save_every=3, log_every=1),
                         small, progress=False, cache_dir=cache)
    settings = TrainSettings(steps=6, save_every=3, log_every=1)
    killed = tmp_path / "killed"
    train_vla(dataset, killed, settings, small, progress=False, cache_dir=cache)
    shutil.rmtree(killed / "checkpoints" / "000006")
    (killed / "checkpoints" / "last").unlink()
    (killed / "checkpoints" / "last").symlink_to("000003")
    with pytest.raises(FileExistsError):
        train_vla(dataset, killed, settings, small, progress=False, cache_dir=cache)
    resumed = train_vla(dataset, killed, settings, small, resume=True, progress=False, cache_dir=cache)
    a, b = load_file(straight / "model.safetensors"), load_file(resumed / "model.safetensors")
    assert a.keys() == b.keys() and all(torch.equal(a[k], b[k]) for k in a)
    log = (killed / "train_log.csv").read_text().splitlines()
    assert [line.split(",")[0] for line in log[1:]] == ["1", "2", "3", "4", "5", "6"]
    assert (killed / "loss.png").stat().st_size > 0


def test_feature_cache_follows_its_dataset(tiny_vla, tmp_path):
    import pandas as pd

    from wolfvla.policy.vla.cache import build_feature_cache, vision_key

    dataset, cache_dir = tiny_vla["dataset"], tiny_vla["cache"]
    copy = tmp_path / "dataset"
    shutil.copytree(dataset, copy)
    cache = build_feature_cache(copy, 3, cache_dir, workers=1, progress=False)
    # the main job's cache serves the copy: same videos, same instructions, nothing re-encoded
    assert cache.path == build_feature_cache(dataset, 3, cache_dir, workers=1, progress=False).path
    # rows: one per refresh frame (every third) of every episode; features are not blank
    episodes = pd.read_parquet(copy / "meta" / "wolfvla_episodes.parquet")
    assert len(cache.vision) == sum(-(-n // 3) for n in episodes["frames"])
    assert cache.vision.shape[1:] == (1280, 7, 7) and np.abs(cache.vision[:5]).max() > 0
    assert cache.vision_row(0, 5) == cache.episode_start[0] + 1 and cache.vision_row(0, -9) == cache.episode_start[0]
    # a changed instruction rebuilds the language part only
    episodes.loc[0, "instruction"] = episodes.loc[0, "instruction"] + " Now."
    episodes.to_parquet(copy / "meta" / "wolfvla_episodes.parquet")
    changed = build_feature_cache(copy, 3, cache_dir, workers=1, progress=False)
    assert changed.path == cache.path and episodes.loc[0, "instruction"] in changed.texts
    assert episodes.loc[0, "instruction"] not in cache.texts
    # a changed video, another refresh period, give another vision key (a new cache)
    key = vision_key(copy, 3)
    assert vision_key(copy, 2) != key
    video = next((copy / "videos").rglob("*.mp4"))
    with open(video, "ab") as f:
        f.write(b"\0")
    assert vision_key(copy, 3) != key


@pytest.mark.parametrize("mode", ["stripped", "empty"])
def test_language_ablations_train_on_the_altered_texts(tiny_vla, tmp_path, mode, monkeypatch):
    """w/o spatial info trains on tag-free texts, w/o language on empty ones: the texts a
    run has encoded (and its samples read) are the benchmark's for that mode."""
    import json

    from wolfvla.dataset.writer import read_episodes_table
    from wolfvla.instructions import strip_tags
    from wolfvla.policy.vla import cache as feature_cache
    from wolfvla.policy.vla.train import TrainSettings, train_vla

    opened = []
    build = feature_cache.build_feature_cache

    def spied(*args, **kwargs):
        opened.append(build(*args, **kwargs))
        return opened[-1]

    monkeypatch.setattr(feature_cache, "build_feature_cache", spied)
    dataset, cache = tiny_vla["dataset"], tiny_vla["cache"]
    small = {k: v for k, v in SMALL.items() if k != "image_size"}
    train_vla(dataset, tmp_path / mode, TrainSettings(steps=1, log_every=1, instruction=mode), small,
              progress=False, cache_dir=cache)
    originals = set(read_episodes_table(dataset)["instruction"])
    assert any("<" in t for t in originals)  # the dataset's texts carry tags
    (encoded,) = opened
    if mode == "empty":
        assert encoded.texts == [""]
    else:  # every episode's own text, stripped, and no text with a tag
        assert {strip_tags(t) for t in originals} <= set(encoded.texts) and not any("<" in t for t in encoded.texts)
    recorded = json.loads((tmp_path / mode / "wolfvla_train.json").read_text())
    assert recorded["settings"]["instruction"] == mode and recorded["texts"] == len(encoded.texts)
    with pytest.raises(ValueError, match="instruction mode"):
        TrainSettings(instruction="paraphrased")


@pytest.fixture(scope="module")
def two_scenes(tmp_path_factory):
    """A squat and a turn plan, their nominal rollouts only: frames of two scenes, a twentieth
    of the tiny dataset's (every refresh frame is encoded, clean and perturbed)."""
    from wolfvla.generate import DatasetConfig, generate

    root = tmp_path_factory.mktemp("two_scenes") / "ds"
    config = DatasetConfig(families=("squat", "turn"), plans_per_family=1, perturbed_per_plan=0, horizon="S",
                           repo_id="wolfvla/two_scenes")
    assert generate(config, root, workers=2, progress=False)["episodes"] == 2
    return root


def test_augmented_views_are_cached_once_and_trained_on(two_scenes, tmp_path):
    """vision_augmentation=1: one perturbed view per refresh frame, beside the vision cache,
    the same rows; a second run reuses it; training reads it."""
    import json

    from wolfvla.policy.vla.augment import augmented_key, build_augmented_features
    from wolfvla.policy.vla.cache import build_feature_cache
    from wolfvla.policy.vla.train import TrainSettings, train_vla

    dataset, cache_dir = two_scenes, tmp_path / "cache"
    small = {k: v for k, v in SMALL.items() if k != "image_size"}
    train_vla(dataset, tmp_path / "run", TrainSettings(steps=2, log_every=1), {**small, "vision_augmentation": 1},
              progress=False, cache_dir=cache_dir)
    cache = build_feature_cache(dataset, 3, cache_dir, workers=1, progress=False)
    folder = cache.path.with_name(augmented_key(cache.path.name, 1))
    views = np.load(folder / "features.npy")
    clean = cache.vision[:].astype(np.float32).mean(axis=(-2, -1))
    assert views.shape == (len(cache.vision), 1, 1280) and np.abs(views).max() > 0
    # a perturbed view is near its own frame, not a copy of it
    gap = np.abs(views[:, 0].astype(np.float32) - clean).mean(axis=1)
    assert 0 < gap.mean() < np.abs(clean - clean[::-1]).mean()
    stamp = (folder / "features.npy").stat().st_mtime_ns
    build_augmented_features(dataset, cache.path, 1, 3, workers=1, progress=False)
    assert (folder / "features.npy").stat().st_mtime_ns == stamp
    assert json.loads((tmp_path / "run" / "wolfvla_train.json").read_text())["overrides"]["vision_augmentation"] == 1


def test_a_dataset_sharing_episodes_encodes_only_its_new_ones(two_scenes, tmp_path):
    """A DAgger round's dataset holds the old episodes: their cached rows are copied (the
    same features), and only an episode whose rollout differs is encoded again; a cache
    written before the digests donates through the dataset its manifest names."""
    import json

    import pandas as pd

    from wolfvla.dataset import schema
    from wolfvla.policy.vla.cache import INDEX_FILE, MANIFEST, build_feature_cache, episode_digests

    cache_dir = tmp_path / "cache"
    first = build_feature_cache(two_scenes, 3, cache_dir, workers=1, progress=False)
    assert json.loads((first.path / MANIFEST).read_text())["episodes_encoded"] == 2

    grown = tmp_path / "grown"  # another dataset (another vision key) with the same two episodes
    shutil.copytree(two_scenes, grown)
    info = json.loads((grown / "meta" / "info.json").read_text())
    (grown / "meta" / "info.json").write_text(json.dumps({**info, "note": "a copy"}, indent=4))
    assert episode_digests(grown) == episode_digests(two_scenes)
    second = build_feature_cache(grown, 3, cache_dir, workers=1, progress=False)
    manifest = json.loads((second.path / MANIFEST).read_text())
    assert second.path != first.path and (manifest["episodes_reused"], manifest["episodes_encoded"]) == (2, 0)
    assert np.array_equal(second.vision[:], first.vision[:])

    changed = tmp_path / "changed"  # one episode's rollout differs: it alone is encoded
    shutil.copytree(grown, changed)
    (changed / "meta" / "info.json").write_text(json.dumps({**info, "note": "changed"}, indent=4))
    data = next((changed / "data").rglob("*.parquet"))
    table = pd.read_parquet(data)
    rows = table["episode_index"] == 1
    table.loc[rows, schema.ACTION_KEY] = table.loc[rows, schema.ACTION_KEY].map(lambda a: np.asarray(a) + 1e-3)
    table.to_parquet(data)
    assert episode_digests(changed)[0] == episode_digests(grown)[0] != episode_digests(changed)[1]
    for folder in (first.path, second.path):  # caches from before the digests: only the manifest's dataset
        index = dict(np.load(folder / INDEX_FILE))
        index.pop("digests")
        np.savez(folder / INDEX_FILE, **index)
    shutil.rmtree(grown)  # its cache can no longer say what it holds; the first one's dataset still can
    third = build_feature_cache(changed, 3, cache_dir, workers=1, progress=False)
    manifest = json.loads((third.path / MANIFEST).read_text())
    assert (manifest["episodes_reused"], manifest["episodes_encoded"]) == (1, 1)
    assert np.allclose(third.vision[:].astype(np.float32), first.vision[:].astype(np.float32), atol=1e-2)


def test_origin_shifts_train_on_the_tiny_dataset_and_only_with_the_full_state(tiny_vla, tmp_path):
    """origin_shift_m: the samples read each episode's family and texts and train; the
    proprioceptive state (no world pose to move) is refused before anything is written."""
    from wolfvla.policy.vla.train import TrainSettings, train_vla

    dataset, cache = tiny_vla["dataset"], tiny_vla["cache"]
    small = {**{k: v for k, v in SMALL.items() if k != "image_size"}, "chunk_size": 1, "origin_shift_m": 0.5,
             "state_encoding": "raw"}
    train_vla(dataset, tmp_path / "shifted", TrainSettings(steps=2, log_every=1), small, progress=False,
              cache_dir=cache)
    recorded = json.loads((tmp_path / "shifted" / "wolfvla_train.json").read_text())
    # the run names every setting as resolved, not only what it changed from the day's defaults
    assert recorded["config"]["origin_shift_m"] == 0.5 and recorded["config"]["state_encoding"] == "raw"
    assert recorded["config"]["head_dist_numbers"] is False and "input_features" not in recorded["config"]
    with pytest.raises(ValueError, match="full state"):
        train_vla(dataset, tmp_path / "proprio", TrainSettings(steps=1, log_every=1, state="proprio"), small,
                  progress=False, cache_dir=cache)
    assert not (tmp_path / "proprio" / "wolfvla_train.json").exists()
