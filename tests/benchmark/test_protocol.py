"""The protocol: the expert succeeds, standing and collapsing fail, a robot that falls
right after its goal fails, no policy but a reference policy can reach the reference,
results resume and are written whole."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from wolfvla.benchmark.policies import ExpertPolicy, RandomPolicy, make_policy
from wolfvla.benchmark.protocol import EpisodeSpec, episode_specs, evaluate, get_benchmark, run_episode
from wolfvla.scene.parameter_split import TOLERANCE
from wolfvla.trajectory import Trajectory


@pytest.fixture(scope="module")
def reference_policies(main_job):
    """The main job ran the tiny protocol for the expert, stand and zero policies."""
    report, _, out = main_job
    return out / "eval", report["benchmark"]


def _episodes(path):
    return [json.loads(line) for line in (path / "episodes.jsonl").read_text().splitlines()]


def test_expert_succeeds_and_stand_and_zero_fail(reference_policies):
    out, results = reference_policies
    assert results["expert"]["episodes"] == results["stand"]["episodes"] == results["zero"]["episodes"] == 14
    failures = [(e["family"], e["distractors"]) for e in _episodes(out / "expert") if not e["success"]]
    assert results["expert"]["success"] >= 98.0, failures
    assert results["stand"]["success"] == 0.0 and results["stand"]["fell"] == 0.0  # upright, going nowhere
    assert results["zero"]["success"] == 0.0 and results["zero"]["fell"] == 100.0


def test_results_record_the_unseen_distance_and_the_settings(reference_policies):
    out, _ = reference_policies
    for record in _episodes(out / "expert"):
        assert record["nearest_train_distance"] >= TOLERANCE
        assert set(record["rom_steps"]) == {"hip", "knee", "ankle"} and record["rom_steps"]["knee"]
        assert abs(record["start"]["dyaw_deg"]) <= 2.0 and record["pushes"] == 0
    table = pd.read_csv(out / "expert" / "aggregate.csv")
    assert set(table.columns) >= {"family", "horizon", "distractors", "success", "soft_success", "delta_hip",
                                  "delta_knee", "delta_ankle", "delta_knee_all", "rom_knee_sigma"}
    assert (table["delta_knee"] < 25).all()  # the expert moves like its reference
    for name in ("table1", "table2", "table3"):
        assert "\\begin{tabular}" in (out / "expert" / f"{name}.tex").read_text()
    assert "**All**" in (out / "expert" / "table1.md").read_text()
    summary = json.loads((out / "expert" / "summary.json").read_text())
    assert summary["config"]["start"]["base_yaw_deg"] == 2.0 and summary["config"]["instruction"] == "tagged"
    assert set(summary["rom_normaliser"]["mu_reference"]) == set(summary["config"]["families"])
    assert summary["rom_normaliser"]["references"] == 7  # the tiny preset's reference set


def test_protocol_is_seeded_and_subsets_keep_their_episodes():
    config = get_benchmark("paper")
    specs = episode_specs(config)
    assert len(specs) == 7 * 3 * 2 * 20 and get_benchmark("small").episodes == 5
    assert len({(s.task_seed, s.scene_seed) for s in specs}) == len(specs)
    assert len({s.task_seed for s in specs}) == len(specs) // 2  # a motion with and without distractors
    subset = episode_specs(get_benchmark("paper", families=("squat",), horizons=("M",)))
    assert subset == [s for s in specs if s.family == "squat" and s.horizon == "M"]


class SpyPolicy:
    """A learned policy's view: records everything the evaluator hands it."""

    name, needs_images, sees_reference = "spy", True, False

    def __init__(self):
        self.seen = []

    def reset(self, *args, **kwargs):
        self.seen.append(("reset", args, kwargs))

    def act(self, *args, **kwargs):
        self.seen.append(("act", args, kwargs))
        return np.zeros(25)

    def give_reference(self, reference):  # must never be called
        self.seen.append(("reference", reference))


class LazyNoisePolicy:
    """A checkpoint's shape: it loads on its first reset (building a network draws from
    torch) and acts with torch's noise (a flow policy's starting noise)."""

    name, needs_images, sees_reference = "lazy-noise", False, False

    def __init__(self):
        self.loaded, self.actions = False, []

    def reset(self, observation):
        import torch

        if not self.loaded:
            torch.randn(1000)  # the network's initialisation
            self.loaded = True
        self.actions.append([])

    def act(self, observation):
        import torch

        action = 0.3 * torch.randn(25).numpy()
        self.actions[-1].append(action)
        return action


def test_an_episode_draws_the_same_noise_first_in_its_process_or_later(references):
    spec = episode_specs(get_benchmark("tiny", families=("squat",)))[0]
    config = get_benchmark("tiny")
    fresh, warm = LazyNoisePolicy(), LazyNoisePolicy()
    run_episode(fresh, spec, config, references)
    run_episode(warm, episode_specs(get_benchmark("tiny", families=("turn",)))[0], config, references)
    run_episode(warm, spec, config, references)  # loaded already: no draws at its reset
    first, later = fresh.actions[0], warm.actions[1]
    assert len(first) == len(later)
    np.testing.assert_array_equal(np.array(first), np.array(later))


def test_a_learned_policy_sees_only_its_observation(references):
    policy = SpyPolicy()
    spec = episode_specs(get_benchmark("tiny", families=("walk_forward",)))[0]
    record = run_episode(policy, spec, get_benchmark("tiny"), references)
    assert [kind for kind, *_ in policy.seen[:2]] == ["reset", "act"] and len(policy.seen) == record["steps"] + 1
    for kind, args, kwargs in policy.seen:
        assert kind in ("reset", "act") and not kwargs and len(args) == 1
        observation = args[0]
        assert set(observation) == {"state", "image", "instruction"}
        assert observation["state"].shape == (63,) and observation["image"].shape == (224, 224, 3)
        assert isinstance(observation["instruction"], str)
        text = observation["instruction"]
        for secret in (record["reference_id"], str(record["task_seed"]), str(record["scene_seed"]), "walk_forward"):
            assert secret not in text
        assert not any(isinstance(v, Trajectory) for v in observation.values())


class _Stop(Exception):
    pass


def test_the_camera_renders_at_the_policys_image_period(references, monkeypatch):
    """A policy that reads every third frame (``image_every = 3``) gets the ego camera at that
    period; one that needs no image gets no camera (and the period is not asked)."""
    import wolfvla.env.wolfvla_env as env_module

    made = []

    class Recorded(env_module.WolfVLAEnv):
        def __init__(self, **kwargs):
            made.append(kwargs)
            super().__init__(**kwargs)

    class ThirdFrames(SpyPolicy):
        image_every = 3

        def act(self, observation):
            if len(self.seen) == 5:
                raise _Stop
            return super().act(observation)

    monkeypatch.setattr(env_module, "WolfVLAEnv", Recorded)
    spec = episode_specs(get_benchmark("tiny", families=("turn",)))[0]
    policy = ThirdFrames()
    with pytest.raises(_Stop):
        run_episode(policy, spec, get_benchmark("tiny"), references)
    images = [args[0]["image"] for _, args, _ in policy.seen]
    assert made[-1]["camera_every"] == 3 and made[-1]["image"] == "on"
    full = run_episode(SpyPolicy(), spec, get_benchmark("tiny"), references)
    assert full["camera_every"] == 1  # the record says how often the camera ran
    np.testing.assert_array_equal(images[1], images[2])  # steps 0 and 1 (reset's frame is step 0 too)
    np.testing.assert_array_equal(images[2], images[3])
    blind = ThirdFrames()
    blind.needs_images = False
    with pytest.raises(_Stop):
        run_episode(blind, spec, get_benchmark("tiny"), references)
    assert made[-1]["camera_every"] == 1 and made[-1]["image"] == "off"


def test_image_period_of_a_checkpoint_config():
    from wolfvla.benchmark.lerobot_policy import image_period

    wolfvla = {"type": "wolfvla", "vl_refresh_every": 3, "n_action_steps": 1, "temporal_ensemble_coeff": None}
    assert image_period(wolfvla) == 3
    assert image_period({**wolfvla, "n_action_steps": 8}) == 8  # queried at 0, 8, 16: each refreshes
    assert image_period({**wolfvla, "n_action_steps": 2}) == 4  # queried at 0, 2, 4: refreshed at 0, 4, 8
    assert image_period({**wolfvla, "temporal_ensemble_coeff": 0.01}) == 3
    assert image_period({"type": "act", "n_action_steps": 100}) == 1


class NoisyPolicy:
    """Stands with torch noise on its targets, as a flow policy's sampling would."""

    name, needs_images, sees_reference = "noisy", False, False

    def reset(self, observation):
        pass

    def act(self, observation):
        import torch

        return 0.02 * torch.randn(25).numpy().astype(float)


def test_a_stochastic_policy_gives_the_same_episode_in_any_order(references):
    import torch

    spec = episode_specs(get_benchmark("tiny", families=("squat",)))[0]
    config = get_benchmark("tiny")
    first = run_episode(NoisyPolicy(), spec, config, references)
    torch.rand(1000)  # another episode's draws in between
    again = run_episode(NoisyPolicy(), spec, config, references)
    assert first["rom_steps"] == again["rom_steps"] and first["safety"] == again["safety"]
    other = run_episode(NoisyPolicy(), spec, get_benchmark("tiny", sampling_seed=1), references)
    assert other["safety"] != first["safety"]  # the same episode, other draws


class ExpertThenCollapse(ExpertPolicy):
    """Scripted to fall right after its goal counts: the expert, then limp servos from
    the step the examiner first sees the goal met (upright and still)."""

    name = "expert_then_collapse"

    def __init__(self, tracker_of):
        super().__init__()
        self.tracker_of = tracker_of

    def act(self, observation):
        tracker = self.tracker_of()
        if tracker.goal_counted_at is not None:
            return np.zeros(25)
        return super().act(observation)


@pytest.mark.parametrize("family", ["walk_forward", "squat"])
def test_falling_right_after_the_goal_fails(references, family):
    from wolfvla.env.wolfvla_env import WolfVLAEnv

    env = WolfVLAEnv(family=family, horizon="S", image="off", references=references)
    observation, _ = env.reset(seed=11)
    policy = ExpertThenCollapse(lambda: env.episode_record().tracker)
    policy.give_reference(env.episode_record().reference)
    policy.reset(observation)
    done, info = False, {}
    while not done:
        observation, _, terminated, truncated, info = env.step(policy.act(observation))
        done = terminated or truncated
    tracker = env.episode_record().tracker
    assert tracker.goal_counted_at is not None and not info["is_success"]


def test_only_reference_policies_see_the_reference():
    assert make_policy("expert").sees_reference and make_policy("replay").sees_reference
    for name in ("zero", "stand"):
        assert not make_policy(name).sees_reference
    assert not RandomPolicy(seed=1).sees_reference and RandomPolicy(seed=1).act({}).shape == (25,)
    with pytest.raises(ValueError, match="unknown policy"):
        make_policy("oracle")
    with pytest.raises(ValueError, match="needs --dataset"):
        make_policy("clone")


def test_evaluate_resumes_from_its_episodes_and_refuses_another_protocol(references, tmp_path):
    from wolfvla.benchmark.policies import ZeroPolicy

    config = get_benchmark("tiny", families=("squat", "turn"))
    out = tmp_path / "zero"
    first = evaluate(ZeroPolicy(), config, out, references_dir=references.root, progress=False)
    lines = (out / "episodes.jsonl").read_text().splitlines()
    (out / "episodes.jsonl").write_text("\n".join(lines[:2]) + "\n" + lines[2][:40])  # killed mid-line
    (out / "aggregate.csv").unlink()
    calls = []
    original = run_episode

    def counting(*args, **kwargs):
        calls.append(args[1].key)
        return original(*args, **kwargs)

    import wolfvla.benchmark.protocol as protocol

    protocol.run_episode = counting
    try:
        again = evaluate(ZeroPolicy(), config, out, references_dir=references.root, progress=False)
    finally:
        protocol.run_episode = original
    assert len(calls) == 2 and again["episodes"] == first["episodes"] == 4
    assert [json.loads(line)["key"] for line in (out / "episodes.jsonl").read_text().splitlines()] == \
        [s.key for s in episode_specs(config)]
    assert (out / "aggregate.csv").exists() and not list(out.glob("*.part"))
    with pytest.raises(ValueError, match="another protocol"):
        evaluate(ZeroPolicy(), get_benchmark("tiny", families=("squat",), instruction="empty"), out,
                 references_dir=references.root, progress=False)


def test_evaluate_cli_bad_input(tmp_path):
    result = subprocess.run([sys.executable, "-m", "wolfvla.cli", "evaluate", "--policy", "clone",
                             "--out", str(tmp_path / "x")], capture_output=True, text=True)
    assert result.returncode == 2 and "--dataset" in result.stderr
    result = subprocess.run([sys.executable, "-m", "wolfvla.cli", "evaluate", "--policy", "zero", "--families",
                             "fly", "--out", str(tmp_path / "y")], capture_output=True, text=True)
    assert result.returncode == 2 and "unknown task families" in result.stderr
    assert not (tmp_path / "x").exists() and not (tmp_path / "y").exists()


def test_reference_cache_keys_on_the_motion_and_the_ocp(monkeypatch):
    from wolfvla.scene.tasks import sample_task
    from wolfvla.task import references

    cache = references.ReferenceCache(None)
    bare = sample_task("squat", 7, "eval", distractors=0)
    busy = sample_task("squat", 7, "eval", distractors=3, scene_seed=99)
    assert bare.params == busy.params and bare.scene != busy.scene
    assert cache.key(bare) == cache.key(busy)  # one reference for the motion, whatever its scene
    key = cache.key(bare)
    monkeypatch.setattr(references, "ocp_fingerprint", lambda: "another-ocp")
    assert cache.key(bare) != key  # a changed OCP never serves an old reference


def test_episode_spec_keys_are_unique():
    specs = episode_specs(get_benchmark("small"))
    assert len({s.key for s in specs}) == len(specs) == 210
    assert isinstance(specs[0], EpisodeSpec)
