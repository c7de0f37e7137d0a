"""Training WOLF-VLA from the feature cache, in LeRobot's checkpoint layout.

``out/checkpoints/<step>/pretrained_model/`` holds ``config.json`` (type ``wolfvla``),
``model.safetensors`` and the processors, loadable by LeRobot's
``get_policy_class("wolfvla").from_pretrained``; ``training_state/`` holds the optimiser,
scheduler, RNG and step (LeRobot's own helpers), so a killed run resumed with
``resume=True`` continues exactly as if it had not stopped (batches and flow noise come
from the restored torch RNG). ``train_log.csv`` and ``loss.png`` are diagnostics: a
policy is judged closed loop, never by its loss. Hugging Face accelerate places the run
on whatever devices there are (bf16 where the GPU has it, fp32 on a CPU).
"""

from __future__ import annotations

import csv
import json
import shutil
import time
from dataclasses import asdict, dataclass, fields
from pathlib import Path

import torch

from wolfvla.files import write_text_atomically
from wolfvla.policy.observation import INSTRUCTION_MODES, Observation

LOG, SETTINGS = "train_log.csv", "wolfvla_train.json"
LOG_FIELDS = ["step", "loss", "grad_norm", "lr", "samples_per_s", "elapsed_s", "vl_nats"]  # nats: variational VL


@dataclass(frozen=True)
class TrainSettings:
    """steps: optimiser steps; batch_size: per device (None: the paper's 32 for the DiT,
    256 for the fast MLP head, which needs millions of samples and sees them fast).
    nominal_only / plans_per_family: which episodes (DART ablation, data-scaling curve).
    image: train with the ego camera (False: the w/o-vision variant, no image feature).
    state: ``full`` (q, v with the free-flyer pose) or ``proprio`` (no world pose).
    instruction: ``tagged`` (as the dataset holds them: templates and training
    paraphrases), ``stripped`` (no spatial tags) or ``empty`` (no language): the paper's
    language ablations, applied to the training texts as the benchmark applies them."""

    steps: int = 30_000
    batch_size: int | None = None
    seed: int = 0
    save_every: int = 5_000
    log_every: int = 50
    nominal_only: bool = False
    plans_per_family: int | None = None
    image: bool = True
    state: str = "full"
    instruction: str = "tagged"
    cache_workers: int = 2

    def __post_init__(self):
        if self.steps < 1 or (self.batch_size is not None and self.batch_size < 1) or self.save_every < 1 \
                or self.log_every < 1:
            raise ValueError("steps, batch_size, save_every and log_every must be positive")
        if self.instruction not in TRAINING_INSTRUCTIONS:
            raise ValueError(f"unknown instruction mode {self.instruction!r}; choose one of "
                             f"{', '.join(TRAINING_INSTRUCTIONS)}")


TRAINING_INSTRUCTIONS = INSTRUCTION_MODES
BATCH_SIZES = {"dit": 32, "mlp": 256}


def training_phrasings(episodes, config, instruction: str = "tagged") -> dict[int, list[str]] | None:
    """The phrasings each episode's samples draw from (``instruction_resampling`` of a fast
    head that reads language), as the run's instruction mode alters them; None: its own."""
    from wolfvla.policy.vla.samples import plan_phrasings

    if not (config.expert == "mlp" and config.instruction_resampling and config.vl_path != "none"):
        return None
    return plan_phrasings(episodes, config.instruction_phrasings, lambda text: training_text(text, instruction))


def batch_size_for(settings: TrainSettings, config) -> int:
    return settings.batch_size or BATCH_SIZES[config.expert]


def training_text(text: str, mode: str) -> str:
    """An episode's instruction as a run of ``mode`` trains on it."""
    from wolfvla.instructions import altered

    return altered(text, mode)


def policy_features(dataset: Path | str, image: bool, state: str = "full") -> tuple[dict, dict]:
    """(input, output) PolicyFeatures from the dataset's info.json, as LeRobot derives them
    (the state's width follows the state mode the policy will observe)."""
    from lerobot.configs.types import FeatureType, PolicyFeature
    from lerobot.utils.feature_utils import dataset_to_policy_features

    from wolfvla.robot.state import state_dim

    info = json.loads((Path(dataset) / "meta" / "info.json").read_text())
    features = dataset_to_policy_features(info["features"])
    features["observation.state"] = PolicyFeature(FeatureType.STATE, (state_dim(state),))
    inputs = {k: f for k, f in features.items()
              if f.type is not FeatureType.ACTION and (image or f.type is not FeatureType.VISUAL)}
    outputs = {k: f for k, f in features.items() if f.type is FeatureType.ACTION}
    return inputs, outputs


def make_config(dataset: Path | str, image: bool = True, state: str = "full", **overrides):
    """A WolfVLAConfig for the dataset, with ``overrides`` (``--set key=value``) applied. A
    ``proprio`` policy (no world pose) estimates the task in the base frame and reads its
    state as observed unless ``task_frame`` or ``state_encoding`` is given: the default polar
    frame needs the pose to move its goal, the default ``body`` encoding the full state."""
    from wolfvla.policy.vla.configuration_wolfvla import WolfVLAConfig

    known = {f.name for f in fields(WolfVLAConfig)}
    unknown = sorted(set(overrides) - known)
    if unknown:
        raise ValueError(f"unknown WOLF-VLA setting(s) {unknown}")
    if state == "proprio":
        overrides = {"task_frame": "base", "state_encoding": "raw", **overrides}
    inputs, outputs = policy_features(dataset, image, state)
    return WolfVLAConfig(input_features=inputs, output_features=outputs, device="cpu", push_to_hub=False,
                         **overrides)


def resolved_settings(config) -> dict:
    """Every WOLF-VLA setting of ``config`` as it was resolved (LeRobot's own fields left out):
    a run's ``overrides`` are read against the defaults of their day, which move."""
    from lerobot.configs import PreTrainedConfig

    from wolfvla.policy.vla.configuration_wolfvla import WolfVLAConfig

    base = {f.name for f in fields(PreTrainedConfig)}
    return {f.name: json.loads(json.dumps(getattr(config, f.name), default=str))
            for f in fields(WolfVLAConfig) if f.name not in base}


def set_input_statistics(policy, samples, stats: dict) -> None:
    """The fast head's standardisation of what it reads beside the state (the tags' numbers,
    the clone's features), over the training frames as the state's (``stats``: the samples'
    ``training_statistics``); a task fit reads the numbers standardised the same way."""
    from wolfvla.policy.vla.processor_wolfvla import training_statistics

    if policy.config.expert == "mlp" and policy.config.numeric_tags:
        numeric = samples.numeric[samples.choices[samples.local_episode, 0]].flatten(1).numpy()
        numeric_stats = training_statistics(numeric, samples.raw_action)["observation.state"]
        policy.set_numeric_statistics(numeric_stats["mean"], numeric_stats["std"])
    if samples.clone is not None:
        feature_stats = training_statistics(samples.clone.numpy(), samples.raw_action)["observation.state"]
        policy.set_clone_statistics(stats["observation.state"], feature_stats["mean"], feature_stats["std"])


def _last_checkpoint(out: Path) -> Path | None:
    last = out / "checkpoints" / "last"
    return last.resolve() if last.exists() else None


def train_vla(dataset: Path | str, out: Path | str, settings: TrainSettings = TrainSettings(),
              overrides: dict | None = None, resume: bool = False, progress: bool = True,
              cache_dir: Path | str | None = None, init: Path | str | None = None) -> Path:
    """Train; returns the last checkpoint's ``pretrained_model`` folder. ``init``: a
    ``pretrained_model`` folder whose parameters the run starts from (a DAgger round that
    continues); the normalisation and the network's statistics buffers are this dataset's."""
    from accelerate import Accelerator
    from lerobot.common.train_utils import (get_step_checkpoint_dir, load_training_state, save_training_state,
                                            update_last_checkpoint)
    from tqdm import tqdm

    from wolfvla.dataset.writer import read_episodes_table
    from wolfvla.policy.vla.cache import DEFAULT_DIR, build_feature_cache
    from wolfvla.policy.vla.modeling_wolfvla import WolfVLAPolicy
    from wolfvla.policy.vla.processor_wolfvla import make_wolfvla_pre_post_processors, training_statistics
    from wolfvla.policy.vla.samples import CachedSamples, select_episodes

    dataset, out = Path(dataset), Path(out)
    overrides = dict(overrides or {})
    previous = _last_checkpoint(out)
    if previous is not None and not resume:
        raise FileExistsError(f"{out} holds a training run; pass resume to continue it or choose another --out")
    if resume and previous is not None:
        recorded = json.loads((out / SETTINGS).read_text())
        if recorded["settings"] != json.loads(json.dumps(asdict(settings))) or recorded["overrides"] != overrides:
            raise ValueError(f"{out} was trained with other settings: {recorded['settings']} {recorded['overrides']}")

    config = make_config(dataset, image=settings.image, state=settings.state, **overrides)
    accelerator = Accelerator(cpu=not torch.cuda.is_available(),
                              mixed_precision="bf16" if torch.cuda.is_available() and torch.cuda.is_bf16_supported()
                              else "no")
    config.device = accelerator.device.type
    episodes = select_episodes(read_episodes_table(dataset), settings.nominal_only, settings.plans_per_family,
                               settings.seed)
    phrasings = training_phrasings(episodes, config, settings.instruction)
    episodes = episodes.assign(instruction=[training_text(t, settings.instruction) for t in episodes["instruction"]])
    texts = set(episodes["instruction"]) | {t for group in (phrasings or {}).values() for t in group}
    cache = build_feature_cache(dataset, config.vl_refresh_every, cache_dir or DEFAULT_DIR,
                                workers=settings.cache_workers, progress=progress, texts=sorted(texts))
    observation = run_observation(settings, cache)
    augmented = None
    if config.expert == "mlp" and config.vision_augmentation and config.uses_images:
        from wolfvla.policy.vla.augment import build_augmented_features
        augmented = build_augmented_features(dataset, cache.path, config.vision_augmentation, config.vl_refresh_every,
                                             workers=settings.cache_workers, progress=progress)
    torch.manual_seed(settings.seed)
    samples = CachedSamples(dataset, cache, config, episodes=episodes, state_mode=settings.state,
                            phrasings=phrasings, augmented=augmented)
    stats = training_statistics(samples.raw_state, samples.raw_action)
    samples.normalise(stats)
    batch_size = batch_size_for(settings, config)

    policy = WolfVLAPolicy(config)
    set_input_statistics(policy, samples, stats)
    shut_until = int(config.vl_warmup_fraction * settings.steps) if config.expert == "mlp" and \
        config.vl_path == "gated" else 0
    preprocessor, postprocessor = make_wolfvla_pre_post_processors(config, stats)
    optimizer = build_optimizer(config, policy)
    scheduler = config.get_scheduler_preset().build(optimizer, settings.steps)
    step = 0
    if init is not None and not (resume and previous is not None):
        load_parameters(policy, Path(init))
    if resume and previous is not None:
        from safetensors.torch import load_model
        load_model(policy, str(previous / "pretrained_model" / "model.safetensors"))
        step, optimizer, scheduler = load_training_state(previous, optimizer, scheduler)
    else:
        shutil.rmtree(out, ignore_errors=True)
        out.mkdir(parents=True)
        write_text_atomically(out / SETTINGS, json.dumps({
            "settings": asdict(settings), "overrides": overrides, "config": resolved_settings(config),
            "dataset": str(dataset), "cache": cache.path.name,
            "episodes": samples.episodes, "frames": len(samples), "batch_size": batch_size,
            "texts": len(cache.texts),
            "parameters_trained": sum(p.numel() for p in policy.parameters())}, indent=1))
    if config.expert == "mlp" and config.vl_path == "task":  # the estimator first, apart from the head
        from wolfvla.policy.vla.task_path import fit_task_path, load_task_estimates

        if resume and previous is not None:
            load_task_estimates(samples, out)
        else:
            fit_task_path(policy, samples, settings.seed, out, progress)
    policy, optimizer, scheduler = accelerator.prepare(policy, optimizer, scheduler)
    log_rows = read_log(out, up_to=step)
    clip = config.optimizer_grad_clip_norm
    policy.train()
    bar = tqdm(total=settings.steps, initial=step, desc="training WOLF-VLA", unit="step", disable=not progress)
    started, window_start, window_loss, window_n, window_nats = time.time(), time.time(), 0.0, 0, 0.0
    elapsed_before = log_rows[-1]["elapsed_s"] if log_rows else 0.0
    while step < settings.steps:
        accelerator.unwrap_model(policy).vl_open = step >= shut_until  # state path first, then VL may add
        batch = samples.batch(torch.randint(len(samples), (batch_size,)))
        batch = {k: v.to(accelerator.device) for k, v in batch.items()}
        with accelerator.autocast():
            loss, info = policy(batch)
        accelerator.backward(loss)
        grad_norm = accelerator.clip_grad_norm_(policy.parameters(), clip)
        optimizer.step()
        scheduler.step()
        optimizer.zero_grad(set_to_none=True)
        step += 1
        window_loss, window_n = window_loss + loss.item(), window_n + 1
        window_nats += info.get("vl_nats", float("nan"))
        if step % settings.log_every == 0 or step == settings.steps:
            now = time.time()
            row = {"step": step, "loss": window_loss / window_n, "grad_norm": float(grad_norm),
                   "lr": scheduler.get_last_lr()[0],
                   "samples_per_s": window_n * batch_size / max(now - window_start, 1e-9),
                   "elapsed_s": elapsed_before + now - started, "vl_nats": window_nats / window_n}
            log_rows.append(row)
            bar.set_postfix(loss=f"{row['loss']:.4f}", samples_s=f"{row['samples_per_s']:.0f}")
            window_start, window_loss, window_n, window_nats = now, 0.0, 0, 0.0
        bar.update(1)
        if step % settings.save_every == 0 or step == settings.steps:
            _write_log(out, log_rows)
            directory = get_step_checkpoint_dir(out, settings.steps, step)
            model = accelerator.unwrap_model(policy)
            pretrained = directory / "pretrained_model"
            model.save_pretrained(pretrained)
            preprocessor.save_pretrained(pretrained)
            postprocessor.save_pretrained(pretrained)
            observation.save(pretrained)
            save_training_state(directory, step, optimizer, scheduler, batch_size=batch_size)
            update_last_checkpoint(directory)
    bar.close()
    _write_log(out, log_rows)
    plot_loss(out)
    return _last_checkpoint(out) / "pretrained_model"


def load_parameters(policy, folder: Path) -> None:
    """The parameters (not the buffers) of the checkpoint in ``folder``; ValueError when
    they are not this network's."""
    from safetensors.torch import load_file

    weights = load_file(str(folder / "model.safetensors"))
    shapes = {name: p.shape for name, p in policy.named_parameters()}
    wrong = [n for n, shape in shapes.items() if n not in weights or weights[n].shape != shape]
    if wrong:
        raise ValueError(f"{folder}: not this network's weights ({len(wrong)} parameters missing or of another "
                         f"shape, e.g. {wrong[0]})")
    policy.load_state_dict({n: weights[n] for n in shapes}, strict=False)


def run_observation(settings: TrainSettings, cache) -> Observation:
    """What the run's checkpoints observe (saved beside each): the examiner reads it."""
    return Observation(state=settings.state, image="on" if settings.image else "off", instruction=settings.instruction,
                       cache={"folder": str(cache.path.parent), "vision": cache.path.name,
                              "refresh_every": cache.refresh_every, "texts": len(cache.texts)})


def build_optimizer(config, policy) -> torch.optim.Optimizer:
    """The config's AdamW, fused into one kernel on the CPU as on a GPU: the per-parameter
    loop of the default implementation cost the fast head about a fifth of its step (profiled)."""
    preset = config.get_optimizer_preset()
    return torch.optim.AdamW(policy.get_optim_params(), lr=preset.lr, betas=preset.betas, eps=preset.eps,
                             weight_decay=preset.weight_decay, fused=True)


def read_log(out: Path | str, up_to: float = float("inf")) -> list[dict]:
    """The rows of a run's ``train_log.csv`` up to step ``up_to`` (all by default)."""
    path = Path(out) / LOG
    if not path.exists():
        return []
    with open(path) as f:
        return [{k: float(v) for k, v in row.items()} for row in csv.DictReader(f) if float(row["step"]) <= up_to]


def _write_log(out: Path, rows: list[dict]) -> None:
    lines = [",".join(LOG_FIELDS)] + [",".join(f"{r.get(k, float('nan')):.6g}" for k in LOG_FIELDS) for r in rows]
    write_text_atomically(out / LOG, "\n".join(lines) + "\n")


def plot_loss(out: Path | str) -> Path | None:
    """The loss curve (log scale) beside the learning rate: a diagnostic, not a result."""
    from matplotlib.figure import Figure  # no pyplot: a notebook's backend stays as it is

    out = Path(out)
    rows = read_log(out)
    if not rows:
        return None
    fig = Figure(figsize=(6, 3.2))
    ax = fig.subplots()
    ax.semilogy([r["step"] for r in rows], [r["loss"] for r in rows], label="training loss")
    ax.set_xlabel("step")
    ax.set_ylabel("loss (normalised actions)")
    twin = ax.twinx()
    twin.plot([r["step"] for r in rows], [r["lr"] for r in rows], color="0.6", lw=1, label="lr")
    twin.set_ylabel("learning rate", color="0.5")
    ax.set_title("WOLF-VLA training (diagnostic: success is measured closed loop)", fontsize=9)
    fig.tight_layout()
    path = out / "loss.png"
    fig.savefig(path, dpi=110)
    return path
