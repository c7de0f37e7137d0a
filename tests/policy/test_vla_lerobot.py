"""LeRobot's own trainer takes policy type ``wolfvla`` through the installed plugin:
raw images and task strings go through the frozen encoders on the fly."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path


def test_lerobot_train_takes_policy_type_wolfvla(tiny_vla, tmp_path):
    lerobot_train = Path(sys.executable).with_name("lerobot-train")
    out = tmp_path / "lerobot_run"
    result = subprocess.run(
        [str(lerobot_train), "--dataset.repo_id=local/tiny", f"--dataset.root={tiny_vla['dataset']}",
         "--policy.type=wolfvla", "--policy.push_to_hub=false", "--policy.device=cpu", "--steps=2",
         "--batch_size=2", "--num_workers=0", "--save_freq=2", "--log_freq=1", f"--output_dir={out}",
         "--wandb.enable=false"], capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr[-3000:]
    model = out / "checkpoints" / "last" / "pretrained_model"
    config = json.loads((model / "config.json").read_text())
    assert config["type"] == "wolfvla" and (model / "model.safetensors").stat().st_size > 0
    assert "loss:" in result.stderr + result.stdout

    from wolfvla.benchmark.lerobot_policy import LeRobotCheckpointPolicy

    policy = LeRobotCheckpointPolicy(out)  # a lerobot-train run's folder reads like ours
    assert policy.name == "wolfvla" and policy.needs_images


def test_lerobot_eval_runs_the_tiny_vla_in_the_wolfvla_env(tiny_vla, tmp_path):
    """lerobot-eval with both plugins: policy type wolfvla in --env.type=wolfvla."""
    lerobot_eval = Path(sys.executable).with_name("lerobot-eval")
    model = tiny_vla["run"] / "checkpoints" / "last" / "pretrained_model"
    result = subprocess.run(
        [str(lerobot_eval), f"--policy.path={model}", "--policy.device=cpu", "--env.type=wolfvla",
         "--env.task=Squat-v0", "--env.horizon=S", "--eval.n_episodes=1", "--eval.batch_size=1",
         f"--output_dir={tmp_path / 'eval'}"], capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr[-3000:]
    assert "'n_episodes': 1" in result.stderr + result.stdout and "pc_success" in result.stderr + result.stdout
