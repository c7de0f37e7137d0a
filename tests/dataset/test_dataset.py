"""The WOLF-VLA dataset: LeRobot v3.0 files, validation, determinism, resume, bad input."""

from __future__ import annotations

import json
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
from wolfvla.dataset.validate import validate
from wolfvla.dataset.writer import EPISODES_TABLE, STATISTICS
from wolfvla.generate import DatasetConfig, generate
from wolfvla.ocp import SKILLS

# a minimal run for the slow-to-repeat properties (determinism, resume, Ray)
MINI = DatasetConfig(families=("squat", "turn"), plans_per_family=2, perturbed_per_plan=1, horizon="S",
                     chunk_size=1, distractors=1, repo_id="wolfvla/mini")


def _arrays(root: Path) -> tuple[np.ndarray, np.ndarray]:
    frames = pd.concat([pd.read_parquet(f) for f in sorted((root / "data").glob("chunk-*/*.parquet"))])
    return np.stack(frames[schema.STATE_KEY].to_numpy()), np.stack(frames[schema.ACTION_KEY].to_numpy())


def test_tiny_dataset_is_valid_and_complete(tiny_dataset):
    root, summary = tiny_dataset
    assert validate(root) == []
    table = pd.read_parquet(root / EPISODES_TABLE)
    counts = table.groupby("family").size()
    assert set(counts.index) == set(SKILLS) and (counts >= 2).all()
    assert summary["episodes"] == len(table)
    perturbed = table[table["rollout"] == "perturbed"]
    assert len(perturbed) and (perturbed["noise_std"] > 0).all()
    assert (table.loc[table["rollout"] == "nominal", "noise_std"] == 0).all()
    for column in ("family", "target_type", "target_colour", "target_x", "target_y", "grid_i", "grid_j",
                   "distractors", "horizon", "stair_rise", "squat_height", "seed", "ocp_iterations",
                   "ocp_solve_s", "expert_max_base_error_m", "rollout", "noise_std", "plan_id", "instruction"):
        assert column in table.columns, column
    statistics = (root / STATISTICS).read_text()
    assert "| WF |" in statistics and "**Total**" in statistics
    assert not Path(str(root) + ".staging").exists()


def test_lerobot_reads_it_and_act_trains_a_step(tiny_dataset):
    import torch
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    root, _ = tiny_dataset
    horizon = 16
    dataset = LeRobotDataset("wolfvla/tiny", root=root,
                             delta_timestamps={"action": [i / schema.FPS for i in range(horizon)]})
    sample = dataset[0]
    assert sample["action"].shape == (horizon, 25) and sample["action_is_pad"].shape == (horizon,)
    assert sample[schema.IMAGE_KEY].shape == (3, 224, 224)
    assert isinstance(sample["task"], str) and "<DIST>" in sample["task"] or "<HEIGHT>" in sample["task"] \
        or sample["task"]
    loader = torch.utils.data.DataLoader(dataset, batch_size=4, shuffle=True, num_workers=0)
    batch = next(iter(loader))
    assert batch["action"].shape == (4, horizon, 25)

    from lerobot.configs.types import FeatureType, PolicyFeature
    from lerobot.policies.act.configuration_act import ACTConfig
    from lerobot.policies.act.modeling_act import ACTPolicy

    config = ACTConfig(
        input_features={schema.STATE_KEY: PolicyFeature(FeatureType.STATE, (63,)),
                        schema.IMAGE_KEY: PolicyFeature(FeatureType.VISUAL, (3, 224, 224))},
        output_features={"action": PolicyFeature(FeatureType.ACTION, (25,))},
        chunk_size=horizon, n_action_steps=horizon, pretrained_backbone_weights=None,
        dim_model=64, n_heads=2, dim_feedforward=128, n_encoder_layers=1, n_decoder_layers=1,
        use_vae=False, device="cpu",
    )
    policy = ACTPolicy(config)
    loss, _ = policy.forward(batch)
    loss.backward()
    assert torch.isfinite(loss)


def test_same_seed_same_episodes(tmp_path):
    a = generate(MINI, tmp_path / "a", workers=1, progress=False)
    b = generate(MINI, tmp_path / "b", workers=2, progress=False)  # worker count does not matter
    assert a["episodes"] == b["episodes"] > 0
    for x, y in zip(_arrays(tmp_path / "a"), _arrays(tmp_path / "b")):
        np.testing.assert_array_equal(x, y)
    ta = pd.read_parquet(tmp_path / "a" / EPISODES_TABLE)
    tb = pd.read_parquet(tmp_path / "b" / EPISODES_TABLE)
    assert list(ta["instruction"]) == list(tb["instruction"])


def _cli(*args, **kwargs):
    return subprocess.run([sys.executable, "-m", "wolfvla.cli", *args], capture_output=True, text=True, **kwargs)


def test_resume_after_a_kill(tmp_path):
    reference = tmp_path / "reference"
    generate(MINI, reference, workers=1, progress=False)
    out = tmp_path / "killed"
    staging = Path(str(out) + ".staging")
    config_path = tmp_path / "mini.json"
    code = ("import json, sys; from wolfvla.generate import DatasetConfig, generate; "
            f"cfg = DatasetConfig(**{{**json.load(open({str(config_path)!r})), 'families': ('squat', 'turn')}}); "
            "generate(cfg, sys.argv[1], workers=1, progress=False)")
    from dataclasses import asdict

    config_path.write_text(json.dumps(asdict(MINI)))
    process = subprocess.Popen([sys.executable, "-c", code, str(out)], start_new_session=True)
    deadline = time.time() + 300
    while time.time() < deadline and not list((staging / "slots").glob("*.json")):
        time.sleep(0.2)
    time.sleep(float(np.random.default_rng().uniform(0.0, 3.0)))  # somewhere inside the next slot
    os.killpg(process.pid, signal.SIGKILL)
    process.wait()
    assert staging.exists()
    assert generate(MINI, out, resume=True, progress=False)["resumed_slots"] >= 1
    assert validate(out) == []
    for x, y in zip(_arrays(reference), _arrays(out)):
        np.testing.assert_array_equal(x, y)  # nothing lost, nothing duplicated, bit for bit


def test_ray_backend_gives_the_same_episodes(tmp_path):
    pytest.importorskip("ray")
    one = replace(MINI, families=("squat",), plans_per_family=1)
    generate(one, tmp_path / "process", workers=1, progress=False)
    generate(one, tmp_path / "ray", workers=2, backend="ray", progress=False)
    for x, y in zip(_arrays(tmp_path / "process"), _arrays(tmp_path / "ray")):
        np.testing.assert_array_equal(x, y)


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


def test_validate_reports_problems(tiny_dataset, tmp_path):
    root, _ = tiny_dataset
    broken = tmp_path / "broken"
    shutil.copytree(root, broken)
    files = sorted((broken / "data").glob("chunk-*/*.parquet"))
    frames = pd.read_parquet(files[0])
    state = np.stack(frames[schema.STATE_KEY].to_numpy())
    state[3, 10] = np.nan
    frames[schema.STATE_KEY] = list(state)
    frames.to_parquet(files[0])
    result = _cli("validate", str(broken))
    assert result.returncode == 1
    problems = json.loads(result.stdout)["problems"]
    assert any("NaN" in p for p in problems)
    assert _cli("validate", str(root)).returncode == 0


def test_resume_refuses_a_staging_area_of_another_ocp(tmp_path, monkeypatch):
    from wolfvla import generate as generate_module

    out = tmp_path / "ds"
    generate_module.prepare(out, MINI, resume=False)
    generate_module.check_output(out, MINI, resume=True)  # same OCP: resumable
    monkeypatch.setattr(generate_module, "ocp_fingerprint", lambda: "another-ocp")
    with pytest.raises(ValueError, match="OCP version"):
        generate_module.check_output(out, MINI, resume=True)
