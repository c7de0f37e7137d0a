"""The baselines are LeRobot's own policies trained by lerobot-train: offline (no backbone
download), chunked at 33 Hz, re-queried every step on request, scored by the same
protocol and runnable in lerobot-eval; pretrained VLAs name what a user must supply."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from wolfvla.cli import main
from wolfvla.config import get_preset
from wolfvla.policy.lerobot_baselines import (BaselineSettings, check_pretrained, lerobot_train_command,
                                              policy_arguments)


def test_act_and_diffusion_start_offline_with_chunks_scaled_to_33_hz():
    act = policy_arguments("act")
    assert "--policy.type=act" in act and "--policy.pretrained_backbone_weights=null" in act
    assert "--policy.chunk_size=67" in act and "--policy.n_action_steps=67" in act  # 2 s, as 100 at 50 Hz
    diffusion = policy_arguments("diffusion")
    assert "--policy.horizon=56" in diffusion and "--policy.n_action_steps=27" in diffusion
    assert "--policy.push_to_hub=false" in diffusion
    # a setting of the preset or --set wins over the scaled default
    assert "--policy.chunk_size=8" in policy_arguments("act", {"chunk_size": 8})
    command = lerobot_train_command("act", Path("data/x"), Path("out"), BaselineSettings(steps=5), device="cpu")
    assert command[1:3] == ["-m", "lerobot.scripts.lerobot_train"] and "--steps=5" in command
    assert "--wandb.enable=false" in command


def test_unknown_baselines_and_bad_settings_are_refused():
    with pytest.raises(ValueError, match="unknown baseline 'bc'.*act, diffusion"):
        policy_arguments("bc")
    with pytest.raises(ValueError, match="at least 1"):
        BaselineSettings(steps=0)


@pytest.mark.parametrize("policy", ["pi05", "smolvla", "groot"])
def test_pretrained_vlas_name_what_is_missing(policy, tmp_path, capsys):
    with pytest.raises(ValueError, match="needs --pretrained DIR"):
        check_pretrained(policy, None)
    (tmp_path / "config.json").write_text("{}")
    with pytest.raises(ValueError) as error:
        check_pretrained(policy, tmp_path)
    wanted = {"pi05": ["model.safetensors", "google/paligemma-3b-pt-224"],
              "smolvla": ["model.safetensors", "SmolVLM2-500M"], "groot": ["*.safetensors"]}[policy]
    assert all(name in str(error.value) for name in wanted)
    out = tmp_path / "run"
    code = main(["train", "--policy", policy, "--pretrained", str(tmp_path), "--dataset", str(tmp_path),
                 "--out", str(out)])
    assert code == 2 and not out.exists()  # not a dataset: refused before anything


def test_evaluate_refuses_settings_a_checkpoint_does_not_have(tmp_path, capsys):
    from lerobot.policies.act.configuration_act import ACTConfig

    from wolfvla.benchmark.lerobot_policy import apply_overrides

    config = ACTConfig()
    with pytest.raises(ValueError, match="no setting 'bogus'"):
        apply_overrides(config, {"bogus": 1})
    with pytest.raises(ValueError, match="n_action_steps"):
        apply_overrides(ACTConfig(), {"temporal_ensemble_coeff": 0.01})  # ensembling needs n = 1
    apply_overrides(config, {"n_action_steps": 1, "temporal_ensemble_coeff": 0.01})
    assert config.n_action_steps == 1
    code = main(["evaluate", "--policy", "stand", "--policy-set", "n_action_steps=1", "--out", str(tmp_path / "e")])
    assert code == 2 and "LeRobot checkpoints" in capsys.readouterr().err


@pytest.fixture(scope="module")
def tiny_act(tiny_dataset, tmp_path_factory):
    """ACT trained for the tiny preset's 2 steps by lerobot-train, through ``wolfvla train``."""
    dataset, _ = tiny_dataset
    out = tmp_path_factory.mktemp("baselines") / "act"
    assert main(["train", "--policy", "act", "--preset", "tiny", "--dataset", str(dataset), "--out", str(out)]) == 0
    return out


def test_wolfvla_train_runs_lerobot_act_into_lerobots_layout(tiny_act, tiny_dataset):
    from wolfvla.policy.lerobot_baselines import train_baseline

    model = tiny_act / "checkpoints" / "last" / "pretrained_model"
    config = json.loads((model / "config.json").read_text())
    assert config["type"] == "act" and config["pretrained_backbone_weights"] is None
    assert config["chunk_size"] == get_preset("tiny").baselines.policy_overrides("act")["chunk_size"]
    assert (model / "model.safetensors").stat().st_size > 0
    record = json.loads((tiny_act / "baseline_train.json").read_text())
    assert record["settings"]["steps"] == 2 and record["wall_s"] > 0
    assert "step:2" in (tiny_act / "lerobot_train.log").read_text()
    with pytest.raises(FileExistsError):  # a finished run is not overwritten
        train_baseline("act", tiny_dataset[0], tiny_act, BaselineSettings(steps=1))


def test_act_is_scored_by_the_protocol_requeried_every_step(tiny_act, tiny_dataset, references, tmp_path):
    from wolfvla.benchmark.lerobot_policy import LeRobotCheckpointPolicy
    from wolfvla.benchmark.protocol import evaluate, get_benchmark

    policy = LeRobotCheckpointPolicy(tiny_act, overrides={"n_action_steps": 1, "temporal_ensemble_coeff": 0.01})
    assert policy.name == "act[n_action_steps=1,temporal_ensemble_coeff=0.01]" and policy.needs_images
    bench = get_benchmark("tiny", families=("squat",), distractors=(False,))
    summary = evaluate(policy, bench, tmp_path / "eval", references_dir=references.root, progress=False)
    assert summary["episodes"] == 1 and summary["policy"] == policy.name
    record = json.loads((tmp_path / "eval" / "episodes.jsonl").read_text().splitlines()[0])
    assert record["steps"] > 0 and {"success", "fell", "rom_steps"} <= set(record)


def test_lerobot_eval_runs_the_act_baseline_in_the_wolfvla_env(tiny_act, tmp_path):
    lerobot_eval = Path(sys.executable).with_name("lerobot-eval")
    result = subprocess.run(
        [str(lerobot_eval), f"--policy.path={tiny_act / 'checkpoints' / 'last' / 'pretrained_model'}",
         "--policy.device=cpu", "--env.type=wolfvla", "--env.task=Squat-v0", "--env.horizon=S",
         "--eval.n_episodes=1", "--eval.batch_size=1", f"--output_dir={tmp_path / 'eval'}"],
        capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr[-3000:]
    assert "pc_success" in result.stderr + result.stdout


@pytest.mark.parametrize("argv,names", [
    (["--policy", "act", "--nominal-only"], ["--nominal-only", "act"]),
    (["--policy", "diffusion", "--image", "off"], ["--image off"]),
    (["--policy", "act", "--pretrained", "somewhere"], ["--pretrained", "from scratch"]),
    (["--policy", "wolfvla", "--budget-minutes", "5"], ["--budget-minutes", "wolfvla"]),
])
def test_train_refuses_flags_that_do_not_apply(tiny_dataset_stub, argv, names, capsys):
    out = tiny_dataset_stub.parent / "run"
    assert main(["train", *argv, "--dataset", str(tiny_dataset_stub), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert all(name in err for name in names) and not out.exists()


@pytest.fixture
def tiny_dataset_stub(tmp_path):
    """Enough of a dataset folder to pass the path check (the flags fail before reading it)."""
    (tmp_path / "dataset" / "meta").mkdir(parents=True)
    (tmp_path / "dataset" / "meta" / "info.json").write_text("{}")
    return tmp_path / "dataset"


def test_a_setting_lerobot_does_not_know_fails_cleanly(tiny_dataset_stub, capsys):
    out = tiny_dataset_stub.parent / "run"
    code = main(["train", "--policy", "act", "--preset", "tiny", "--set", "bogus_key=1",
                 "--dataset", str(tiny_dataset_stub), "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 1 and "lerobot-train failed" in err and "bogus_key" in err and not out.exists()
