"""The WOLF-VLA dataset: LeRobot v3.0 files, validation, determinism, resume, bad input."""

from __future__ import annotations

import json
import math
import os
import shutil
import signal
import subprocess
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from wolfvla.dataset import schema
from wolfvla.dataset.stats import ABBREVIATIONS
from wolfvla.dataset.validate import validate
from wolfvla.dataset.writer import EPISODES_TABLE, INFO, STATISTICS
from wolfvla.generate import DatasetConfig, generate
from wolfvla.instructions import find_tags, read_spatial, well_formed
from wolfvla.instructions.templates import HEIGHT_DEFAULTS
from wolfvla.ocp import SKILLS
from wolfvla.scene.objects import COLOURS, TARGET_TYPES
from wolfvla.scene.tasks import GRID
from wolfvla.sim.execute import ExecutionConfig

# a minimal run for the slow-to-repeat properties (determinism, resume, Ray): four slots in
# four chunks, each family split between two of them
MINI = DatasetConfig(families=("squat", "turn"), plans_per_family=2, perturbed_per_plan=1, horizon="S",
                     chunk_size=1, distractors=1, repo_id="wolfvla/mini")
# MINI's two squat slots alone: a slot's plan, rollouts and texts come from its seed, not from
# the other families, so these are MINI's squat episodes (resume and Ray need two slots only)
SQUATS = replace(MINI, families=("squat",))


def _frames(root: Path) -> pd.DataFrame:
    return pd.concat([pd.read_parquet(f) for f in sorted((root / "data").glob("chunk-*/*.parquet"))],
                     ignore_index=True)


def _arrays(root: Path, family: str | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(states, actions) of every frame in order; of one family's episodes when given."""
    frames = _frames(root)
    if family is not None:
        table = pd.read_parquet(root / EPISODES_TABLE)
        frames = frames[frames["episode_index"].isin(table.loc[table["family"] == family, "episode_index"])]
    return np.stack(frames[schema.STATE_KEY].to_numpy()), np.stack(frames[schema.ACTION_KEY].to_numpy())


def _lerobot_episodes(root: Path) -> pd.DataFrame:
    return pd.concat([pd.read_parquet(f) for f in sorted((root / "meta" / "episodes").glob("chunk-*/*.parquet"))],
                     ignore_index=True)


def check_valid_and_complete(root: Path, summary: dict) -> None:
    assert validate(root) == []
    table = pd.read_parquet(root / EPISODES_TABLE)
    info = json.loads((root / INFO).read_text())
    config = info["config"]
    assert summary["episodes"] == info["episodes"] == len(table) > 0
    assert list(table["episode_index"]) == list(range(len(table)))
    # complete: every family, each with all its plans, each plan with its nominal rollout
    # and at least one (at most perturbed_per_plan) perturbed rollout
    assert summary["slots_given_up"] == 0
    assert sorted(table["family"].unique()) == sorted(SKILLS) == sorted(config["families"])
    for family, part in table.groupby("family"):
        assert part["plan_id"].nunique() == config["plans_per_family"], family
        for plan, rollouts in part.groupby("plan_id"):
            kinds = rollouts["rollout"].value_counts().to_dict()
            assert kinds.get("nominal") == 1 and 1 <= kinds.get("perturbed", 0) <= config["perturbed_per_plan"], \
                (family, kinds)
            assert sorted(rollouts["rollout_index"]) == sorted(set(rollouts["rollout_index"]))
            for column in ("seed", "params", "target_x", "target_y", "frames"):  # one plan, one scene
                assert rollouts[column].nunique() == 1, (family, column)
    assert set(table["rollout"]) == {"nominal", "perturbed"}
    nominal = table["rollout"] == "nominal"
    assert (table.loc[nominal, "noise_std"] == 0).all() and (table.loc[nominal, "rollout_index"] == 0).all()
    perturbed = table[~nominal]
    assert (perturbed["rollout_index"] > 0).all()
    assert list(perturbed["noise_std"]) == [config["noise"][f] for f in perturbed["family"]]  # all > 0
    assert (perturbed["noise_std"] > 0).all()
    # the table's columns hold values of their kind
    assert set(table["horizon"]) == {config["horizon"]}
    assert set(table["target_type"]) <= set(TARGET_TYPES) and set(table["target_colour"]) <= set(COLOURS)
    assert table["grid_i"].between(0, GRID - 1).all() and table["grid_j"].between(0, GRID - 1).all()
    stairs = table["family"].isin(["stairs_up", "stairs_up_down"])
    assert table.loc[stairs, "stair_rise"].between(0.05, 0.20).all() and table.loc[~stairs, "stair_rise"].isna().all()
    squat = table["family"] == "squat"
    assert table.loc[squat, "squat_height"].between(0.8, 1.05).all() and table.loc[~squat, "squat_height"].isna().all()
    for _, row in table.iterrows():
        params = json.loads(row["params"])
        if row["family"] in ("stairs_up", "stairs_up_down"):
            assert row["stair_rise"] == params["rise"] and row["stair_tread"] == params["tread"]
        if row["family"] == "squat":
            assert row["squat_height"] == params["height"]
        assert len(json.loads(row["distractors"])) == row["n_distractors"]
    assert (table["ocp_iterations"] > 0).all() and (table["ocp_solve_s"] > 0).all()
    # the expert was accepted: it tracked its plan within the acceptance bound
    assert table["expert_max_base_error_m"].between(0, ExecutionConfig().max_base_error_m).all()
    assert len(set(table["seed"])) == table["plan_id"].nunique()
    assert all(isinstance(t, str) and t for t in table["instruction"])
    # the frame counts are LeRobot's, the lengths those of the 30 ms control period
    lengths = _lerobot_episodes(root).set_index("episode_index")["length"]
    assert list(table["frames"]) == list(lengths.loc[table["episode_index"]])
    np.testing.assert_allclose(table["length_s"], table["frames"] * schema.CONTROL_PERIOD_S, rtol=1e-9)
    # the statistics table counts these episodes
    rows = {}
    for line in (root / STATISTICS).read_text().splitlines():
        cells = [c.strip().strip("*") for c in line.strip().strip("|").split("|")]
        if line.startswith("| ") and cells[0] not in ("Task",):
            rows[cells[0]] = (int(cells[1]), float(cells[2]))
    expected = {ABBREVIATIONS[f]: (len(p), round(p["length_s"].mean(), 1)) for f, p in table.groupby("family")}
    expected["Total"] = (len(table), round(table["length_s"].mean(), 1))
    assert rows == expected
    assert not Path(str(root) + ".staging").exists() and not Path(str(root) + ".assembling").exists()


def test_tiny_dataset_is_valid_and_complete(tiny_dataset):
    check_valid_and_complete(*tiny_dataset)


def expected_spatial(row) -> dict:
    """What an episode's DIST tag must say, from the table's scene columns."""
    family, x, y = row["family"], row["target_x"], row["target_y"]
    distance, angle = math.hypot(x, y), math.atan2(y, x)
    if family in ("stairs_up", "stairs_up_down"):  # to the first riser
        return {"distance": json.loads(row["params"])["distance"]}
    return {"walk_forward": {"distance": distance}, "squat": {"distance": distance},
            "side_walk": {"lateral": y}, "turn": {"angle": angle},
            "walk_around": {"distance": distance, "angle": angle}}[family]


def expected_height(row) -> float | None:
    """The HEIGHT an episode's instruction must carry (None: the default, not named)."""
    value = row["stair_rise"] if row["family"].startswith("stairs") else row["squat_height"]
    if row["family"] not in HEIGHT_DEFAULTS or abs(value - HEIGHT_DEFAULTS[row["family"]]) < 0.005:
        return None
    return float(value)


def check_task_strings(root: Path) -> None:
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    table = pd.read_parquet(root / EPISODES_TABLE)
    dataset = LeRobotDataset("wolfvla/tiny", root=root)
    # every frame's task is its episode's instruction
    tasks = pd.read_parquet(root / "meta" / "tasks.parquet")
    task_of_index = dict(zip(tasks["task_index"], tasks.index))
    frames = _frames(root)
    for _, row in table.iterrows():
        episode = frames[frames["episode_index"] == row["episode_index"]]
        assert {task_of_index[i] for i in episode["task_index"]} == {row["instruction"]}
        meta = dataset.meta.episodes[int(row["episode_index"])]
        assert list(meta["tasks"]) == [row["instruction"]]
        for index in (meta["dataset_from_index"], meta["dataset_to_index"] - 1):  # as a sample
            assert dataset[int(index)]["task"] == row["instruction"]
    # ... and carries the episode's numbers in well-formed tags
    distances = 0
    for _, row in table.iterrows():
        text, family = row["instruction"], row["family"]
        assert well_formed(text), text
        found = find_tags(text)
        assert set(found) <= {"DIST", "HEIGHT"}, text
        if family != "squat" or "DIST" in found:  # some squat templates name no distance
            (dist,) = found["DIST"]
            parsed, expected = read_spatial(family, dist), expected_spatial(row)
            assert parsed.keys() == expected.keys(), text
            for key, value in expected.items():
                tolerance = math.radians(0.5) + 1e-4 if key == "angle" else 0.005 + 1e-6
                assert parsed[key] == pytest.approx(value, abs=tolerance), (text, key, value)
            distances += 1
        height = expected_height(row)
        if height is None:
            assert "HEIGHT" not in found, text
        else:
            (content,) = found["HEIGHT"]
            assert content == f"{height:.2f} m", text
    assert distances >= len(table) - (table["family"] == "squat").sum()


def test_every_episode_task_is_its_tagged_instruction(tiny_dataset):
    check_task_strings(tiny_dataset[0])


def check_lerobot_reads_it_and_act_trains_a_step(root: Path) -> None:
    import torch
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    horizon = 16
    dataset = LeRobotDataset("wolfvla/tiny", root=root,
                             delta_timestamps={"action": [i / schema.FPS for i in range(horizon)]})
    frames = _frames(root)
    first = frames[frames["episode_index"] == 0]
    state, action = np.stack(first[schema.STATE_KEY].to_numpy()), np.stack(first[schema.ACTION_KEY].to_numpy())
    sample = dataset[0]
    assert sample["action"].shape == (horizon, 25) and not sample["action_is_pad"].any()
    np.testing.assert_array_equal(sample["action"].numpy(), action[:horizon])  # the next 16 frames' actions
    np.testing.assert_array_equal(sample[schema.STATE_KEY].numpy(), state[0])
    image = sample[schema.IMAGE_KEY]
    assert image.shape == (3, 224, 224) and image.dtype == torch.float32
    assert 0.0 <= image.min() < image.max() <= 1.0 and image.std() > 0.02  # a picture, not a blank
    assert sample["task"] == pd.read_parquet(root / EPISODES_TABLE)["instruction"][0]
    last = dataset[len(first) - 1]  # the episode's last frame: its own action, then padding
    assert int(last["episode_index"]) == 0 and int(last["frame_index"]) == len(first) - 1
    assert last["action_is_pad"].tolist() == [False] + [True] * (horizon - 1)
    np.testing.assert_array_equal(last["action"][0].numpy(), action[-1])
    loader = torch.utils.data.DataLoader(dataset, batch_size=4, shuffle=True, num_workers=0,
                                         generator=torch.Generator().manual_seed(0))
    batch = next(iter(loader))
    assert batch["action"].shape == (4, horizon, 25) and batch[schema.IMAGE_KEY].shape == (4, 3, 224, 224)

    from lerobot.configs.types import FeatureType, PolicyFeature
    from lerobot.policies.act.configuration_act import ACTConfig
    from lerobot.policies.act.modeling_act import ACTPolicy

    torch.manual_seed(0)
    config = ACTConfig(
        input_features={schema.STATE_KEY: PolicyFeature(FeatureType.STATE, (63,)),
                        schema.IMAGE_KEY: PolicyFeature(FeatureType.VISUAL, (3, 224, 224))},
        output_features={"action": PolicyFeature(FeatureType.ACTION, (25,))},
        chunk_size=horizon, n_action_steps=horizon, pretrained_backbone_weights=None,
        dim_model=64, n_heads=2, dim_feedforward=128, n_encoder_layers=1, n_decoder_layers=1,
        use_vae=False, dropout=0.0, device="cpu",
    )
    policy = ACTPolicy(config)
    optimiser = torch.optim.Adam(policy.parameters(), lr=1e-3)
    losses = []
    for _ in range(5):  # training steps on this batch lower its loss
        loss, _ = policy.forward(batch)
        optimiser.zero_grad()
        loss.backward()
        grads = [p.grad for p in policy.parameters() if p.grad is not None]
        assert grads and all(torch.isfinite(g).all() for g in grads)
        assert any(g.abs().sum() > 0 for g in grads)
        optimiser.step()
        losses.append(loss.item())
    assert np.isfinite(losses).all() and losses[-1] < losses[0], losses


def test_lerobot_reads_it_and_act_trains_a_step(tiny_dataset):
    check_lerobot_reads_it_and_act_trains_a_step(tiny_dataset[0])


@pytest.fixture(scope="module")
def mini(tmp_path_factory):
    """MINI generated once with two workers: the reference the determinism, resume and Ray
    runs must reproduce bit for bit."""
    root = tmp_path_factory.mktemp("mini") / "dataset"
    summary = generate(MINI, root, workers=2, progress=False)
    return root, summary


def test_same_seed_same_episodes(mini, tmp_path):
    reference, summary = mini
    again = generate(MINI, tmp_path / "one_worker", workers=1, progress=False)  # worker count does not matter
    assert summary["episodes"] == again["episodes"] > 0
    for x, y in zip(_arrays(reference), _arrays(tmp_path / "one_worker")):
        np.testing.assert_array_equal(x, y)
    ta = pd.read_parquet(reference / EPISODES_TABLE)
    tb = pd.read_parquet(tmp_path / "one_worker" / EPISODES_TABLE)
    assert list(ta["instruction"]) == list(tb["instruction"])


def _cli(*args, **kwargs):
    return subprocess.run([sys.executable, "-m", "wolfvla.cli", *args], capture_output=True, text=True, **kwargs)


def _same_frames(root: Path, reference: Path, family: str) -> None:
    """``root`` holds exactly the reference's episodes of ``family``, frame for frame."""
    for x, y in zip(_arrays(reference, family), _arrays(root)):
        assert len(x) > 0
        np.testing.assert_array_equal(x, y)  # nothing lost, nothing duplicated, bit for bit


def test_resume_after_a_kill(mini, tmp_path):
    reference, _ = mini
    out = tmp_path / "killed"
    staging = Path(str(out) + ".staging")
    config_path = tmp_path / "squats.json"
    code = ("import json, sys; from wolfvla.generate import DatasetConfig, generate; "
            f"fields = json.load(open({str(config_path)!r})); "
            "cfg = DatasetConfig(**{**fields, 'families': tuple(fields['families'])}); "
            "generate(cfg, sys.argv[1], workers=1, progress=False)")
    from dataclasses import asdict

    config_path.write_text(json.dumps(asdict(SQUATS)))
    process = subprocess.Popen([sys.executable, "-c", code, str(out)], start_new_session=True)
    deadline = time.time() + 300
    while time.time() < deadline and not list((staging / "slots").glob("*.json")):
        time.sleep(0.2)
    time.sleep(float(np.random.default_rng().uniform(0.0, 3.0)))  # somewhere inside the next slot
    os.killpg(process.pid, signal.SIGKILL)
    process.wait()
    assert staging.exists()
    assert generate(SQUATS, out, resume=True, progress=False)["resumed_slots"] >= 1
    assert validate(out) == []
    _same_frames(out, reference, "squat")


def test_ray_backend_gives_the_same_episodes(mini, tmp_path):
    pytest.importorskip("ray")
    reference, _ = mini
    generate(SQUATS, tmp_path / "ray", workers=2, backend="ray", progress=False)
    _same_frames(tmp_path / "ray", reference, "squat")


@pytest.mark.parametrize("args,match", [
    (["--families", "walk_fwd"], "unknown task famil"),
    (["--episodes", "0"], "at least 1"),
    (["--workers", "0"], "workers"),
])
def test_generate_bad_input_exits_2_and_writes_nothing(tmp_path, args, match):
    out = tmp_path / "out"
    result = _cli("generate", "--preset", "tiny", *args, "--out", str(out))
    assert result.returncode == 2 and match in result.stderr
    assert not out.exists() and not Path(str(out) + ".staging").exists()


def test_generate_refuses_a_non_empty_output(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "something").write_text("x")
    result = _cli("generate", "--preset", "tiny", "--out", str(out))
    assert result.returncode == 2 and "--resume" in result.stderr
    assert sorted(p.name for p in out.iterdir()) == ["something"]


def check_validate_reports_problems(root: Path, broken: Path) -> None:
    clean = _cli("validate", str(root))
    assert clean.returncode == 0, clean.stdout
    assert json.loads(clean.stdout) == {"dataset": str(root), "valid": True, "problems": []}
    shutil.copytree(root, broken)
    files = sorted((broken / "data").glob("chunk-*/*.parquet"))
    frames = pd.read_parquet(files[0])
    state = np.stack(frames[schema.STATE_KEY].to_numpy())
    state[3, 10] = np.nan
    frames[schema.STATE_KEY] = list(state)
    frames.to_parquet(files[0])
    result = _cli("validate", str(broken))
    assert result.returncode == 1
    report = json.loads(result.stdout)
    assert report["valid"] is False
    (problem,) = report["problems"]  # that one value, and nothing else
    assert problem.startswith(f"{schema.STATE_KEY}: 1 NaN") and "1 frames (first frame 3)" in problem, problem
    assert validate(broken) == report["problems"]


def test_validate_reports_problems(tiny_dataset, tmp_path):
    check_validate_reports_problems(tiny_dataset[0], tmp_path / "broken")


def test_resume_refuses_a_staging_area_of_another_ocp(tmp_path, monkeypatch):
    from wolfvla.generate import staging

    out = tmp_path / "ds"
    staging.prepare(out, MINI, resume=False)
    staging.check_output(out, MINI, resume=True)  # same OCP: resumable
    monkeypatch.setattr(staging, "ocp_fingerprint", lambda: "another-ocp")
    with pytest.raises(ValueError, match="OCP version"):
        staging.check_output(out, MINI, resume=True)
