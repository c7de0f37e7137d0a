"""DAgger with the OC expert: a round's dataset, its labels, its resumption, and beta = 1.

The base dataset is the session's one squat plan (``one_squat``, shared with the
reference tests); the learner a clone trained for a few steps on it (about a second)."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from wolfvla.dagger import DaggerConfig, FallCut
from wolfvla.dataset.writer import EPISODES_TABLE

ROUND = DaggerConfig(beta=0.3, extra_steps=0)


@pytest.fixture(scope="module")
def learner(one_squat, tmp_path_factory):
    from wolfvla.policy.clone.configuration_clone import CloneConfig
    from wolfvla.policy.clone.modeling_clone import train_clone

    path = tmp_path_factory.mktemp("learner") / "clone.pt"
    train_clone(one_squat[0], CloneConfig(width=32, depth=2, steps=30, epochs=0, batch=64), out=path)
    return str(path)


@pytest.fixture(scope="module")
def one_round(one_squat, learner, tmp_path_factory):
    """One round on the squat plan, its staging area kept: (dataset, staging, summary)."""
    from wolfvla.dagger.collect import collect
    from wolfvla.dagger.slots import DaggerJob
    from wolfvla.generate import staging_for

    out = tmp_path_factory.mktemp("dagger") / "round"
    summary = collect(DaggerJob(ROUND, learner, str(one_squat[0])), out, keep_staging=True, progress=False)
    return out, staging_for(out), summary


def _frames(root: Path) -> pd.DataFrame:
    return pd.concat([pd.read_parquet(f) for f in sorted((root / "data").glob("chunk-*/*.parquet"))],
                     ignore_index=True)


def _files(root: Path) -> dict[str, bytes]:
    return {str(p.relative_to(root)): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}


def test_a_round_writes_a_dataset_lerobot_opens_and_validate_accepts(one_squat, one_round):
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    from wolfvla.dataset.validate import validate

    base, (out, _, summary) = one_squat[0], one_round
    assert validate(out) == []
    table = pd.read_parquet(out / EPISODES_TABLE)
    assert list(table["rollout"]) == ["nominal", "dagger"] and list(table["dagger_round"]) == [0, 1]
    assert table["rollout_index"].iloc[1] == 1000 and 0 < table["learner_share"].iloc[1] < 1
    info = json.loads((out / "meta" / "wolfvla_info.json").read_text())
    assert [r["round"] for r in info["dagger"]] == [1] and info["dagger"][0]["episodes"] == 1 == summary["episodes"]
    assert set(summary["far_cut"]) == {"squat"} and set(summary["far_cut"]["squat"]) == {"episodes", "frames"}
    dataset = LeRobotDataset("wolfvla/one-squat", root=out)
    assert dataset.num_episodes == 2 and len(dataset) == int(table["frames"].sum())
    assert dataset[len(dataset) - 1]["observation.images.ego"].shape == (3, 224, 224)
    # the old episode is carried over as it was: its frames and its video file's bytes
    old, new = _frames(base), _frames(out)
    np.testing.assert_array_equal(np.stack(new[new["episode_index"] == 0]["action"]), np.stack(old["action"]))
    video = "videos/observation.images.ego/chunk-000/file-000.mp4"
    assert (out / video).read_bytes() == (base / video).read_bytes()


def test_the_labels_are_the_experts_actions_at_the_recorded_states(one_squat, one_round):
    from wolfvla.dataset.references import load_reference
    from wolfvla.generate.staging import Staging
    from wolfvla.scene.mjcf import build_robot
    from wolfvla.sim.expert import FeedbackExpert
    from wolfvla.dagger.plans import read_plans

    out, staging, _ = one_round
    plan = read_plans(one_squat[0])[0]
    traj = load_reference(out, plan.row)
    expert = FeedbackExpert(build_robot(plan.task().scene), traj)
    (key,) = json.loads(Staging(staging).slot_marker("squat", 0).read_text())["episodes"]
    arrays, _ = Staging(staging).read_episode(key)
    state, label = arrays["state"], arrays["action"]
    recomputed = np.array([expert.joint_targets(k, s[:32], s[32:]) - s[7:32] for k, s in enumerate(state)])
    np.testing.assert_allclose(label, recomputed, rtol=0, atol=1e-12)
    # the learner drove: the states left the plan, so these labels are not the plan's own
    assert np.abs(state[len(state) // 2, 7:32] - traj.q[len(state) // 2, 7:]).max() > 1e-3
    written = _frames(out)
    np.testing.assert_array_equal(np.stack(written[written["episode_index"] == 1]["action"]),
                                  label.astype(np.float32))


def test_a_round_killed_part_way_resumes_with_nothing_lost_or_duplicated(one_squat, one_round, learner,
                                                                        tmp_path, monkeypatch):
    """Killed in the merge, after its slot was staged and a half-built dataset left: the
    resumed round skips the slot and writes the same bytes as the uninterrupted round."""
    from wolfvla.dagger.collect import collect
    from wolfvla.dagger.slots import DaggerJob

    job = DaggerJob(ROUND, learner, str(one_squat[0]))
    out = tmp_path / "round"

    def killed(*args, **kwargs):
        kwargs["aggr_root"].mkdir(parents=True)
        (kwargs["aggr_root"] / "half-written").write_text("")
        raise KeyboardInterrupt

    monkeypatch.setattr("lerobot.datasets.aggregate.aggregate_datasets", killed)
    with pytest.raises(KeyboardInterrupt):
        collect(job, out, progress=False)
    monkeypatch.undo()
    with pytest.raises(ValueError, match="--resume"):
        collect(job, out, progress=False)
    summary = collect(job, out, resume=True, progress=False)
    assert summary["resumed_slots"] == 1
    assert _files(out) == _files(one_round[0])  # same seed, same bytes; nothing lost, nothing twice


def test_with_beta_one_an_episode_is_the_experts_own_rollout(one_squat):
    from wolfvla.benchmark.policies import ZeroPolicy
    from wolfvla.dagger.plans import read_plans
    from wolfvla.dagger.rollout import dagger_episode
    from wolfvla.dataset.references import load_reference
    from wolfvla.scene.mjcf import build_robot
    from wolfvla.sim.execute import ExecutionConfig, execute
    from wolfvla.task.start import perturbed_start

    plan = read_plans(one_squat[0])[0]
    traj = load_reference(one_squat[0], plan.row)
    robot = build_robot(plan.task().scene)
    config = replace(ROUND, beta=1.0)
    ours = dagger_episode(ZeroPolicy(), traj, robot, "squat", config, seed=11)
    q0, _ = perturbed_start(robot, traj.q[0], np.random.default_rng([11, 7]), config.start)
    assert np.abs(q0 - traj.q[0]).max() > 1e-3  # a perturbed start, the same one
    theirs = execute(traj, robot, ExecutionConfig(render=True), start=(q0, np.zeros(31)))
    assert not ours.fell and ours.kept == theirs.frames == traj.knots and all(ours.expert_steps)
    for name in ("state", "action", "images"):
        np.testing.assert_array_equal(ours.arrays[name], getattr(theirs, name))


def test_the_steps_after_the_plans_end_run_but_are_recorded_only_when_asked(one_squat):
    """After the plan's end the time-index label holds the last knot wherever the learner
    is; by default those frames are not recorded (``label_after_end``), yet they run: the
    episode is the same up to the plan's end either way."""
    from wolfvla.benchmark.policies import ZeroPolicy
    from wolfvla.dagger.plans import read_plans
    from wolfvla.dagger.rollout import dagger_episode
    from wolfvla.dataset.references import load_reference
    from wolfvla.scene.mjcf import build_robot

    plan = read_plans(one_squat[0])[0]
    traj = load_reference(one_squat[0], plan.row)
    robot = build_robot(plan.task().scene)
    config = replace(ROUND, beta=1.0, extra_steps=4)
    plain = dagger_episode(ZeroPolicy(), traj, robot, "squat", config, seed=11)
    after = dagger_episode(ZeroPolicy(), traj, robot, "squat", replace(config, label_after_end=True), seed=11)
    assert plain.episode.frames == after.episode.frames == traj.knots + 4
    assert plain.kept == traj.knots and after.kept == traj.knots + 4
    assert len(plain.arrays["action"]) == traj.knots
    np.testing.assert_array_equal(plain.arrays["state"], after.arrays["state"][:traj.knots])


def test_a_time_limit_factor_runs_the_episode_as_long_as_an_exam(one_squat):
    """time_limit_factor 1.5 with extra_steps 33 lasts as the exam's episodes do
    (``WolfVLAEnv.time_limit``); the frames past the plan's end still need label_after_end."""
    from wolfvla.benchmark.policies import ZeroPolicy
    from wolfvla.dagger.plans import read_plans
    from wolfvla.dagger.rollout import dagger_episode
    from wolfvla.dataset.references import load_reference
    from wolfvla.scene.mjcf import build_robot

    plan = read_plans(one_squat[0])[0]
    traj = load_reference(one_squat[0], plan.row)
    config = replace(ROUND, beta=1.0, extra_steps=33, time_limit_factor=1.5)
    episode = dagger_episode(ZeroPolicy(), traj, build_robot(plan.task().scene), "squat", config, seed=11)
    assert episode.episode.frames == int(1.5 * traj.knots) + 33 and episode.kept == traj.knots
    with pytest.raises(ValueError, match="time_limit_factor"):
        replace(ROUND, time_limit_factor=0.9)


def test_with_phase_labels_the_plan_ends_where_the_clock_reaches_its_last_knot():
    from wolfvla.dagger.rollout import plan_end_frame

    assert plan_end_frame(None, 5) == 5  # time-index labels: the plan's own steps
    assert plan_end_frame([0, 1, 2, 3, 4, 4, 4], 5) == 5  # on time
    assert plan_end_frame([0, 0, 1, 1, 2, 3, 4, 4], 5) == 7  # lagging: its labels until it got there
    assert plan_end_frame([0, 0, 1, 1, 2, 2], 5) == 6  # never got there: every frame


def test_beta_per_step_and_per_episode_draw_as_documented():
    from wolfvla.dagger.learner import MixedActor

    class Learner:
        name, needs_images, sees_reference = "one", False, False

        def reset(self, observation):
            pass

        def act(self, observation):
            return np.ones(25)

    q, v, expert = np.zeros(32), np.zeros(31), np.full(25, -1.0)
    per_step = MixedActor(Learner(), "walk", 0.5, "step", seed=3)
    chosen = [per_step(k, q, v, None, expert)[0] for k in range(400)]
    assert set(chosen) == {1.0, -1.0} and 0.4 < np.mean(per_step.expert_steps) < 0.6
    assert [c == -1.0 for c in chosen] == per_step.expert_steps
    for seed in range(6):
        per_episode = MixedActor(Learner(), "walk", 0.5, "episode", seed=seed)
        assert len({tuple(per_episode(k, q, v, None, expert)) for k in range(20)}) == 1


def test_a_fall_is_cut_where_it_started():
    from wolfvla.dagger.rollout import fall_start

    class Plan:  # a standing plan at 0.9 m (all fall_start reads of a trajectory)
        knots = 20
        q = np.tile(np.r_[0, 0, 0.9, 0, 0, 0, 1, np.zeros(25)], (21, 1))

    state = np.zeros((20, 63))
    state[:, :32] = Plan.q[:20]
    tilt = np.radians(np.r_[np.zeros(12), 5, 16, 25, 35, 45, 50, 55, 60]) / 2  # starts at frame 13
    state[:, 3], state[:, 6] = np.sin(tilt), np.cos(tilt)
    assert fall_start(state, Plan, 19, FallCut(), lambda x, y: 0.0) == 13
    state[10:13, 2] = 0.8  # sinking 10 cm before it tilts: the fall started there
    assert fall_start(state, Plan, 19, FallCut(), lambda x, y: 0.0) == 10


def test_an_episode_is_cut_where_it_leaves_the_plan_by_more_than_the_limit(one_squat):
    """``first_far_frame``: the first frame farther than the limit from the plan at its
    label's knot; a round with a limit below the expert's own tracking error keeps none of
    a rollout's frames beyond its first, and ``inf`` keeps them all."""
    from wolfvla.benchmark.policies import ZeroPolicy
    from wolfvla.dagger.plans import read_plans
    from wolfvla.dagger.rollout import dagger_episode, first_far_frame
    from wolfvla.dataset.references import load_reference
    from wolfvla.scene.mjcf import build_robot

    class Plan:  # a standing plan at 0.9 m
        knots = 20
        q = np.tile(np.r_[0, 0, 0.9, 0, 0, 0, 1, np.zeros(25)], (21, 1))

    state = np.zeros((20, 63))
    state[:, :32] = Plan.q[:20]
    state[:, 0] = np.linspace(0.0, 0.19, 20)  # drifting 1 cm a frame
    assert first_far_frame(state, Plan, np.arange(20), 0.1) == 11
    assert first_far_frame(state, Plan, np.arange(20), 1.0) == 20
    plan = read_plans(one_squat[0])[0]
    traj = load_reference(one_squat[0], plan.row)
    robot = build_robot(plan.task().scene)
    config = replace(ROUND, beta=1.0)
    kept = dagger_episode(ZeroPolicy(), traj, robot, "squat", replace(config, max_phase_distance_m=1e-4), seed=11)
    every = dagger_episode(ZeroPolicy(), traj, robot, "squat", replace(config, max_phase_distance_m=float("inf")),
                           seed=11)
    assert kept.kept < 5 and every.kept == traj.knots
    assert kept.far_cut_frames == traj.knots - kept.kept and every.far_cut_frames == 0  # counted for the round
    with pytest.raises(ValueError, match="max_phase_distance_m"):
        replace(config, max_phase_distance_m=0.0)


# -- label quality on the round (``wolfvla.dagger.label_quality``) ---------------------------------
def test_dagger_labels_measures_the_rounds_visited_states(one_round, tmp_path, capsys):
    """``wolfvla dagger-labels`` on the round: per-family counts that add up, the report's
    files, the sampled states the round's dagger frames."""
    from wolfvla.cli import main

    out = tmp_path / "labels"
    assert main(["dagger-labels", "--dataset", str(one_round[0]), "--out", str(out), "--samples-per-family", "3"]) == 0
    printed = json.loads(capsys.readouterr().out)["families"]
    summary = json.loads((out / "label_quality.json").read_text())["families"]
    samples = [json.loads(line) for line in (out / "samples.jsonl").read_text().splitlines()]
    assert printed == summary and set(summary) == {"squat", "all"} and summary["squat"]["n"] == 3 == len(samples)
    s = summary["squat"]
    assert s["recovered_time"] - s["time_only"] == s["recovered_nearest"] - s["nearest_only"] >= 0
    assert s["mean_abs_shift"] == pytest.approx(np.mean([abs(r["shift"]) for r in samples]), abs=0.01)
    frames = _frames(one_round[0])
    dagger = frames[frames["episode_index"] == 1]
    assert {r["episode_index"] for r in samples} == {1} and all(r["frame_index"] < len(dagger) for r in samples)
    assert "% [" in (out / "label_quality.md").read_text()  # rates with their Wilson intervals


def test_nearest_phase_labels_are_the_experts_at_the_clocks_knot(one_squat, learner):
    from wolfvla.dagger.label_quality import PhaseClock
    from wolfvla.dagger.plans import read_plans
    from wolfvla.dagger.rollout import dagger_episode
    from wolfvla.dagger.slots import load_learner
    from wolfvla.dataset.references import load_reference
    from wolfvla.scene.mjcf import build_robot
    from wolfvla.sim.expert import FeedbackExpert

    plan = read_plans(one_squat[0])[0]
    traj = load_reference(one_squat[0], plan.row)
    robot = build_robot(plan.task().scene)
    config = replace(ROUND, label_knot="nearest")
    ours = dagger_episode(load_learner(learner), traj, robot, "squat", config, seed=11)
    knots, state = np.array(ours.label_knots[:ours.kept]), ours.arrays["state"]
    assert (knots != np.arange(len(knots))).any() and ours.label_shift > 0  # the clock moved off the time index
    expert = FeedbackExpert(robot, traj)
    recomputed = np.array([expert.joint_targets(p, s[:32], s[32:]) - s[7:32] for p, s in zip(knots, state)])
    np.testing.assert_allclose(ours.arrays["action"], recomputed, rtol=0, atol=1e-12)
    clock = PhaseClock(traj, config.label_window)
    assert [clock(k, s[:32], s[32:]) for k, s in enumerate(state)] == list(knots)  # the clock's own knots


def test_dagger_coverage_places_the_nominal_rollout_on_its_plan(one_round, tmp_path, capsys):
    """``wolfvla dagger-coverage``: one group per round and rollout kind, covering every
    frame; the expert's nominal rollout lies within its tracking error of the plan (3 cm,
    ``tests/sim/test_execution.py``), no frame is nearer its own knot than the plan's
    nearest, and the feedback measure is the label's target minus the planned joints."""
    from wolfvla.cli import main
    from wolfvla.dagger.coverage import dataset_coverage
    from wolfvla.dataset.references import load_reference

    root = one_round[0]
    out = tmp_path / "coverage"
    assert main(["dagger-coverage", "--dataset", str(root), "--out", str(out)]) == 0
    groups = json.loads(capsys.readouterr().out)["groups"]
    assert groups == json.loads((out / "coverage.json").read_text())["groups"]
    assert [(g["round"], g["rollout"], g["after_end"]) for g in groups] == [(0, "nominal", False),
                                                                            (1, "dagger", False)]
    frames = _frames(root)
    assert sum(g["frames"] for g in groups) == len(frames)
    nominal = groups[0]
    assert nominal["phase_m_p90"] < 0.03 and nominal["nearest_m_p50"] <= nominal["phase_m_p50"]
    every = dataset_coverage(root)
    assert (every["nearest_m"] <= every["phase_m"] + 1e-12).all()
    table = pd.read_parquet(root / EPISODES_TABLE)
    traj = load_reference(root, table.iloc[1].to_dict())
    dagger = frames[frames["episode_index"] == 1].sort_values("frame_index")
    state, action = np.stack(dagger["observation.state"]), np.stack(dagger["action"])
    k = min(10, traj.knots - 1)
    expected = np.sqrt(np.mean((action[10] + state[10, 7:32] - traj.q[k, 7:]) ** 2))
    assert every[every["episode_index"] == 1]["feedback_rms"].iloc[10] == pytest.approx(expected, rel=1e-5)
    assert "p50 / p90" in (out / "coverage.md").read_text()
    from wolfvla.dagger.coverage import episode_coverage

    held = episode_coverage(traj, state[[10, 10]], action[[10, 10]], np.array([traj.knots - 1, traj.knots + 3]))
    assert list(held["after_end"]) == [False, True]  # past the end the last knot is the one held
    assert held["phase_m"][0] == held["phase_m"][1] and held["feedback_rms"][0] == held["feedback_rms"][1]


def test_a_clone_learner_is_retrained_as_asked(one_squat, learner, tmp_path):
    """As it was trained by default; exactly --train-steps; or --train-epochs passes over the
    aggregate with its own steps as the floor (an early learner collects, a full one learns)."""
    import math

    from wolfvla.policy.clone.modeling_clone import ClonePolicy
    from wolfvla.studies.dagger import RoundsConfig, retrain

    dataset = one_squat[0]
    runs = {"same": RoundsConfig(), "steps": RoundsConfig(train_steps=7), "epochs": RoundsConfig(train_epochs=3.0)}
    trained = {name: ClonePolicy.load(retrain(learner, dataset, tmp_path / name, config, resume=False))
               for name, config in runs.items()}
    frames = trained["same"].meta["frames"]
    assert (trained["same"].config.epochs, trained["same"].meta["steps"]) == (0, 30)
    assert (trained["steps"].config.epochs, trained["steps"].meta["steps"]) == (0, 7)
    assert trained["epochs"].config.epochs == 3.0
    assert trained["epochs"].meta["steps"] == max(30, math.ceil(3 * frames / 64))
    with pytest.raises(ValueError, match="--train-epochs"):
        RoundsConfig(train_epochs=3.0, train_steps=7)
    with pytest.raises(ValueError, match="--train-epochs"):
        RoundsConfig(train_epochs=0.0)


def test_rounds_from_an_aggregate_are_numbered_on_from_its_last(one_round, learner, tmp_path):
    """A run that starts from a round-1 aggregate runs round 2 (its folder, its episodes'
    round and rollout indices, beta decayed once), not a second round 1 whose seeds and
    indices the aggregate already holds."""
    from wolfvla.dagger.collect import rounds_held
    from wolfvla.studies.dagger import RoundsConfig, run_rounds

    aggregate = one_round[0]
    assert rounds_held(aggregate) == 1
    records = run_rounds(learner, aggregate, tmp_path / "on", ROUND, RoundsConfig(retrain="none", beta_decay=0.5),
                         progress=False)
    assert [(r["round"], r["beta"]) for r in records] == [(2, 0.15)]
    dataset = tmp_path / "on" / "round-2" / "dataset"
    assert Path(records[0]["dataset"]) == dataset and rounds_held(dataset) == 2
    table = pd.read_parquet(dataset / EPISODES_TABLE)
    new = table[table["dagger_round"] == 2]
    old = table[table["dagger_round"] == 1]
    assert len(new) and len(new) == len(old)  # one more round of the same plans, the old one kept
    assert (new["rollout_index"] >= 2000).all() and (old["rollout_index"] < 2000).all()
    assert not table.duplicated(["plan_id", "rollout_index"]).any()


def test_a_wolfvla_learner_drives_a_round_from_its_own_observation(one_squat, tiny_vla, tmp_path):
    """The main job's tiny WOLF-VLA as the learner (a LeRobot checkpoint: image, instruction
    and state): it acts on part of the steps, the episode is recorded with its ego frames,
    and every label is still the expert's feedback at the recorded state."""
    from wolfvla.dagger.collect import collect
    from wolfvla.dagger.plans import read_plans
    from wolfvla.dagger.slots import DaggerJob
    from wolfvla.dataset.references import load_reference
    from wolfvla.generate import staging_for
    from wolfvla.generate.staging import Staging
    from wolfvla.scene.mjcf import build_robot
    from wolfvla.sim.expert import FeedbackExpert

    out = tmp_path / "round"
    # the expert acts on 90% of the steps, so that the barely trained learner's share stays upright
    collect(DaggerJob(replace(ROUND, beta=0.9), str(tiny_vla["run"]), str(one_squat[0])), out, keep_staging=True,
            progress=False)
    table = pd.read_parquet(out / EPISODES_TABLE)
    assert list(table["rollout"]) == ["nominal", "dagger"] and table["learner"].iloc[1] == "wolfvla"
    assert 0 < table["learner_share"].iloc[1] < 0.5
    (key,) = json.loads(Staging(staging_for(out)).slot_marker("squat", 0).read_text())["episodes"]
    arrays, _ = Staging(staging_for(out)).read_episode(key)
    assert arrays["images"].shape[1:] == (224, 224, 3) and len(arrays["images"]) == len(arrays["state"])
    plan = read_plans(one_squat[0])[0]
    expert = FeedbackExpert(build_robot(plan.task().scene), load_reference(out, plan.row))
    state = arrays["state"]
    recomputed = np.array([expert.joint_targets(k, s[:32], s[32:]) - s[7:32] for k, s in enumerate(state)])
    np.testing.assert_allclose(arrays["action"], recomputed, rtol=0, atol=1e-12)


def test_a_wolfvla_round_retrains_from_the_learners_feature_cache(tmp_path):
    """The aggregate's training reads the cache folder the learner's run read (its
    ``observation.json``), where the learner's episodes are already encoded; without a
    record, or with the folder gone, the default folder."""
    from wolfvla.policy.observation import Observation
    from wolfvla.studies.dagger import learner_cache

    checkpoint, cache = tmp_path / "pretrained_model", tmp_path / "study" / "cache"
    checkpoint.mkdir()
    assert learner_cache(checkpoint) is None
    Observation(cache={"folder": str(cache), "vision": "v", "refresh_every": 3, "texts": 1}).save(checkpoint)
    assert learner_cache(checkpoint) is None  # recorded, but not on this machine
    cache.mkdir(parents=True)
    assert learner_cache(checkpoint) == cache


def test_a_round_killed_in_its_training_resumes_from_its_collected_dataset(one_squat, one_round, learner,
                                                                           tmp_path, monkeypatch):
    """``wolfvla dagger --resume`` after a kill between the collection and the round's end:
    the finished dataset is kept (not collected again, not refused) and the round trains."""
    import shutil

    import wolfvla.dagger.collect as collect_module
    import wolfvla.studies.dagger as rounds
    from wolfvla.cli import main

    out = tmp_path / "rounds"
    shutil.copytree(one_round[0], out / "round-1" / "dataset")  # collected, then killed in training
    trained = []
    monkeypatch.setattr(collect_module, "collect", lambda *a, **k: pytest.fail("collected again"))
    monkeypatch.setattr(rounds, "retrain", lambda policy, dataset, folder, *a: trained.append(dataset) or policy)
    monkeypatch.setattr(rounds, "validate_learner", lambda *a, **k: {"success": 0.0})
    argv = ["dagger", "--policy", learner, "--dataset", str(one_squat[0]), "--out", str(out), "--rounds", "1"]
    assert main(argv + ["--resume"]) == 0
    assert trained == [out / "round-1" / "dataset"] and (out / "round-1" / "round.json").exists()
