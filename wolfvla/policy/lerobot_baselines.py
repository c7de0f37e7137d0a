"""Baselines trained by LeRobot's own trainer: ACT and Diffusion Policy from scratch, and
the pretrained VLAs (pi0.5, SmolVLA, GR00T) where a user supplies their weights.

Nothing is re-implemented: ``train_baseline`` runs ``lerobot-train`` (LeRobot's Python
entry point, in a subprocess so that its logging and seeding stay its own) on the local
dataset, offline (``HF_HUB_OFFLINE``), ``push_to_hub`` off. The observation is what
WOLF-VLA reads, the state and the ego image (ACT and Diffusion have no language input);
the action is the same 25 delta joint targets.

- **Backbones start from random weights.** ResNet-18's ImageNet weights come from the
  torchvision download server, which cannot be reached here, so
  ``pretrained_backbone_weights`` is null. (EfficientNet-Lite0's weights cannot stand in:
  both policies build a torchvision ResNet by name and read its ``layer4``.)
- **Chunks are each policy's usual defaults scaled to 33.33 Hz**: ACT's 100 steps at
  50 Hz (2 s) are 67 steps; Diffusion Policy's horizon 16 / 8 executed at 10 Hz (1.6 s /
  0.8 s) are 56 (the U-Net halves it three times, so a multiple of 8) and 27, with its
  2 observation steps.
- **The same wall-clock budget**: ``steps_for_budget`` times a short calibration run of
  the same command and gives the steps that fill the budget.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

from wolfvla.files import write_text_atomically

SCRATCH = ("act", "diffusion")
PRETRAINED = ("pi05", "smolvla", "groot")

# each policy's usual chunking, scaled from its home rate to the dataset's 33.33 Hz
CHUNKS_33HZ: dict[str, dict] = {
    "act": {"chunk_size": 67, "n_action_steps": 67},
    "diffusion": {"horizon": 56, "n_action_steps": 27, "n_obs_steps": 2, "drop_n_last_frames": 28},
}
# what --pretrained DIR must hold (a LeRobot checkpoint of that type), and the hub
# folders its processor or backbone load by name, which must be in the local HF cache
PRETRAINED_FILES = {"pi05": ("config.json", "model.safetensors"),
                    "smolvla": ("config.json", "model.safetensors"),
                    "groot": ("config.json",)}
PRETRAINED_HUB = {"pi05": ("google/paligemma-3b-pt-224", "tokenizer.json"),
                  "smolvla": ("HuggingFaceTB/SmolVLM2-500M-Video-Instruct", "config.json")}
TRAIN_LOG = "lerobot_train.log"
RUN_FILE = "baseline_train.json"


@dataclass(frozen=True)
class BaselineSettings:
    """One LeRobot training run. ``overrides``: ``--policy.<key>=<value>`` beyond the
    chunking (network size for the tiny preset, say)."""

    steps: int = 1000
    batch_size: int = 8
    seed: int = 0
    save_every: int = 500
    log_every: int = 50
    num_workers: int = 0
    overrides: dict = field(default_factory=dict)

    def __post_init__(self):
        if self.steps < 1 or self.batch_size < 1 or self.save_every < 1 or self.log_every < 1:
            raise ValueError("steps, batch size, save and log intervals must be at least 1")


def _value(value) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, (list, tuple)):
        return "[" + ",".join(str(v) for v in value) + "]"
    return str(value)


def check_known(policy: str) -> None:
    """ValueError naming the baselines when ``policy`` is none of them."""
    if policy not in SCRATCH + PRETRAINED:
        raise ValueError(f"unknown baseline {policy!r}; from scratch: {', '.join(SCRATCH)}; "
                         f"from local weights: {', '.join(PRETRAINED)}")


def lerobot_train(*arguments: str) -> list[str]:
    """A ``lerobot-train`` command line (its Python entry point, this interpreter)."""
    return [sys.executable, "-m", "lerobot.scripts.lerobot_train", *arguments]


def policy_arguments(policy: str, overrides: dict | None = None, pretrained: Path | None = None) -> list[str]:
    """The ``--policy.*`` arguments of one baseline."""
    check_known(policy)
    if policy in SCRATCH:
        settings = {"pretrained_backbone_weights": None, **CHUNKS_33HZ[policy], **(overrides or {})}
        head = [f"--policy.type={policy}"]
    else:
        if pretrained is None:
            raise ValueError(f"--policy {policy} needs --pretrained DIR (its weights; nothing is downloaded)")
        settings = dict(overrides or {})
        head = ([f"--policy.type=groot", f"--policy.base_model_path={pretrained}"] if policy == "groot"
                else [f"--policy.path={pretrained}"])
    return head + ["--policy.push_to_hub=false"] + [f"--policy.{k}={_value(v)}" for k, v in settings.items()]


def check_pretrained(policy: str, pretrained: Path | str | None) -> Path:
    """The folder of a pretrained VLA's weights; ValueError naming everything missing."""
    if pretrained is None:
        raise ValueError(f"--policy {policy} needs --pretrained DIR: a LeRobot {policy} checkpoint "
                         f"({', '.join(PRETRAINED_FILES[policy])}); nothing can be downloaded here")
    pretrained = Path(pretrained)
    missing = [name for name in PRETRAINED_FILES[policy] if not (pretrained / name).is_file()]
    if policy == "groot" and not any(pretrained.glob("*.safetensors")):
        missing.append("*.safetensors")
    if policy in PRETRAINED_HUB:
        from huggingface_hub import try_to_load_from_cache

        repo, filename = PRETRAINED_HUB[policy]
        if not isinstance(try_to_load_from_cache(repo, filename), str):
            missing.append(f"{repo} in the local Hugging Face cache (its {filename}; LeRobot loads it by name)")
    if missing:
        raise ValueError(f"--pretrained {pretrained} for {policy}: missing {', '.join(missing)}")
    return pretrained


def lerobot_train_command(policy: str, dataset: Path, out: Path, settings: BaselineSettings,
                          pretrained: Path | None = None, device: str | None = None) -> list[str]:
    """The ``lerobot-train`` command line of a fresh run."""
    dataset = Path(dataset).resolve()
    device = device or _device()
    return lerobot_train(f"--dataset.repo_id=local/{dataset.name}", f"--dataset.root={dataset}",
                         *policy_arguments(policy, settings.overrides, pretrained), f"--policy.device={device}",
                         f"--steps={settings.steps}", f"--batch_size={settings.batch_size}", f"--seed={settings.seed}",
                         f"--save_freq={settings.save_every}", f"--log_freq={settings.log_every}",
                         f"--num_workers={settings.num_workers}", f"--output_dir={Path(out).resolve()}",
                         "--wandb.enable=false")


def _device() -> str:
    import torch

    return "cuda" if torch.cuda.is_available() else "cpu"


def _environment() -> dict:
    return {**os.environ, "HF_HUB_OFFLINE": "1", "TRANSFORMERS_OFFLINE": "1", "HF_DATASETS_OFFLINE": "1"}


def _run(command: list[str], log: Path, echo: bool) -> None:
    """Runs LeRobot, its output shown (``echo``) and kept in ``log``; RuntimeError with the
    output's tail when it fails."""
    with open(log, "a") as sink:
        process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                                   env=_environment(), bufsize=1)
        tail: list[str] = []
        for line in process.stdout:
            sink.write(line)
            tail = (tail + [line])[-40:]
            if echo:
                sys.stderr.write(line)
        if process.wait() != 0:
            raise RuntimeError(f"lerobot-train failed (exit {process.returncode}):\n{''.join(tail)}")


STEP_TIMES = re.compile(r"updt_s:([0-9.]+) data_s:([0-9.]+)")


def steps_for_budget(policy: str, dataset: Path, budget_s: float, settings: BaselineSettings,
                     pretrained: Path | None = None, calibration_steps: int = 12) -> dict:
    """Steps that fill ``budget_s`` of training: a calibration run of the same command is
    timed per step (LeRobot's own ``updt_s + data_s``, the first steps dropped)."""
    calibration = BaselineSettings(**{**asdict(settings), "steps": calibration_steps,
                                      "save_every": calibration_steps, "log_every": 1})
    with tempfile.TemporaryDirectory(prefix="wolfvla-calibrate-") as tmp:
        log = Path(tmp) / TRAIN_LOG
        _run(lerobot_train_command(policy, dataset, Path(tmp) / "run", calibration, pretrained), log, echo=False)
        times = [float(u) + float(d) for u, d in STEP_TIMES.findall(log.read_text())]
    steady = times[len(times) // 3:]
    if not steady:
        raise RuntimeError("the calibration run logged no step times")
    per_step = sum(steady) / len(steady)
    return {"budget_s": budget_s, "calibration_steps": calibration_steps, "s_per_step": round(per_step, 4),
            "steps": max(1, int(budget_s / per_step))}


def train_baseline(policy: str, dataset: Path | str, out: Path | str, settings: BaselineSettings,
                   resume: bool = False, pretrained: Path | str | None = None, budget_s: float | None = None,
                   echo: bool = True) -> Path:
    """Trains one baseline with lerobot-train into ``out`` (LeRobot's layout:
    ``checkpoints/<step>/pretrained_model``, ``last``); returns the last checkpoint.
    ``budget_s`` sets the steps by ``steps_for_budget``; ``resume`` continues a killed run
    with LeRobot's own resume."""
    dataset, out = Path(dataset), Path(out)
    if not (dataset / "meta" / "info.json").is_file():
        raise ValueError(f"{dataset} is not a LeRobot dataset (no meta/info.json)")
    check_known(policy)
    if policy in PRETRAINED:
        pretrained = check_pretrained(policy, pretrained)
    last = out / "checkpoints" / "last" / "pretrained_model"
    started = time.perf_counter()
    if resume:
        if not (last / "train_config.json").is_file():
            raise ValueError(f"--resume: {out} has no checkpoint to resume from")
        record = (json.loads((out / RUN_FILE).read_text()) if (out / RUN_FILE).is_file()
                  else {"policy": policy, "dataset": str(dataset)})
        command = lerobot_train(f"--config_path={(last / 'train_config.json').resolve()}", "--resume=true")
    else:
        if out.exists():
            raise FileExistsError(f"{out} exists; choose a new --out or pass --resume")
        record = {"policy": policy, "dataset": str(dataset), "pretrained": str(pretrained) if pretrained else None}
        if budget_s is not None:
            record["calibration"] = steps_for_budget(policy, dataset, budget_s, settings, pretrained)
            settings = BaselineSettings(**{**asdict(settings), "steps": record["calibration"]["steps"],
                                           "save_every": max(1, record["calibration"]["steps"] // 4)})
        record["settings"] = asdict(settings)
        command = lerobot_train_command(policy, dataset, out, settings, pretrained)
    record["command"] = " ".join(command[2:])
    with tempfile.TemporaryDirectory(prefix="wolfvla-train-") as tmp:
        log = Path(tmp) / TRAIN_LOG
        if resume and (out / TRAIN_LOG).is_file():
            shutil.copy(out / TRAIN_LOG, log)
        try:
            _run(command, log, echo)
        finally:
            if out.is_dir():  # the log is kept with the run, even when LeRobot failed
                shutil.copy(log, out / TRAIN_LOG)
    record["wall_s"] = round(record.get("wall_s", 0.0) + time.perf_counter() - started, 1)
    write_text_atomically(out / RUN_FILE, json.dumps(record, indent=2))
    return last
