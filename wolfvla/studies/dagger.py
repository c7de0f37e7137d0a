"""DAgger's rounds: roll out, aggregate, retrain, validate, next round.

    wolfvla dagger --policy RUN_OR_CLONE.pt --dataset DS --out OUT --rounds 3

Round r rolls the current learner out on every plan of the current dataset
(``wolfvla.dagger.collect``: the expert labels, beta = ``beta * beta_decay**(r-1)``),
writes ``OUT/round-<r>/dataset`` (the previous dataset plus the round's episodes),
retrains the learner on it through the training entry points (``train_clone``,
``train_vla``, ``train_baseline``: from scratch, or continuing from the learner's weights)
into ``OUT/round-<r>/train``, and examines the new checkpoint on the protocol's
``validation`` split (unseen plans of the training region, never an evaluation task)
into ``OUT/round-<r>/validation``. ``OUT/round-<r>/round.json`` (checkpoint, the
dataset's statistics, validation success overall and per family) marks the round done;
``OUT/rounds.json`` lists them all. A killed run given the same ``--out`` and
``resume`` picks up where it stopped: a finished round is read, an unfinished dataset,
training or evaluation resumes as each of those does. Rounds are numbered on from the
starting dataset's last (``collect.rounds_held``): given a round-1 aggregate and a learner
trained on it, ``--rounds 2`` runs rounds 2 and 3 (beta decayed by their numbers), as one
three-round run would have, with another learner if wanted (e.g. one trained with the clock).
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, replace
from pathlib import Path

from wolfvla.files import write_text_atomically

RETRAIN = ("scratch", "continue", "none")


@dataclass(frozen=True)
class RoundsConfig:
    """rounds: how many; beta_decay: beta's factor from one round to the next (Ross et
    al.'s beta_i = p^(i-1) with p = beta_decay); retrain: scratch, continue (from the
    learner's weights) or none (one round of data only); preset: the training steps
    (``wolfvla.config``) and the validation protocol (``BENCHMARK_PRESETS``);
    train_steps: optimiser steps instead of the preset's; train_epochs: a clone learner's
    retraining in passes over the aggregate instead of the learner's own (its steps stay
    the floor, ``CloneConfig.steps_for``): an early, undertrained learner collects the
    round, a fully trained one learns from it; validation_episodes and
    validation_families: a part of the preset's validation protocol."""

    rounds: int = 1
    beta_decay: float = 1.0
    retrain: str = "scratch"
    preset: str = "tiny"
    train_steps: int | None = None
    train_epochs: float | None = None
    validation_episodes: int | None = None
    validation_families: tuple[str, ...] | None = None

    def __post_init__(self):
        if self.rounds < 1:
            raise ValueError("--rounds must be at least 1")
        if self.retrain not in RETRAIN:
            raise ValueError(f"unknown retrain mode {self.retrain!r}; choose one of {', '.join(RETRAIN)}")
        if self.retrain == "none" and self.rounds > 1:
            raise ValueError("--retrain none makes one round's data; more rounds need a retrained learner")
        if not 0.0 <= self.beta_decay <= 1.0:
            raise ValueError("--beta-decay must be within [0, 1]")
        if self.train_steps is not None and self.train_steps < 1:
            raise ValueError("--train-steps must be at least 1")
        if self.train_epochs is not None and (self.train_epochs <= 0 or self.train_steps is not None):
            raise ValueError("--train-epochs must be positive and not given with --train-steps (exact steps)")


def learner_kind(policy: str) -> str:
    """clone (a ``clone.pt``), a LeRobot checkpoint's type (wolfvla, act, ...) or the
    built-in policy's name."""
    path = Path(policy)
    if path.is_file() and path.suffix == ".pt":
        return "clone"
    if path.exists():
        from wolfvla.benchmark.lerobot_policy import checkpoint_type

        return checkpoint_type(path)
    return policy


def retrain(policy: str, dataset: Path, out: Path, config: RoundsConfig, resume: bool) -> str:
    """Train the next learner on ``dataset`` into ``out`` the way ``policy`` was trained;
    returns its checkpoint (a ``clone.pt`` or a ``pretrained_model`` folder)."""
    from wolfvla.config import get_preset

    kind, preset = learner_kind(policy), get_preset(config.preset)
    if kind == "clone":
        from wolfvla.policy.clone.modeling_clone import ClonePolicy, train_clone

        target = out / "clone.pt"
        if target.exists():
            return str(target)
        previous = ClonePolicy.load(policy)
        clone = replace(previous.config, **({"steps": config.train_steps, "epochs": 0.0} if config.train_steps else {}),
                        **({"epochs": config.train_epochs} if config.train_epochs else {}))
        train_clone(dataset, clone, out=target, init=previous if config.retrain == "continue" else None)
        return str(target)
    if kind == "wolfvla":
        from wolfvla.benchmark.lerobot_policy import checkpoint_folder
        from wolfvla.policy.vla.train import SETTINGS, TrainSettings, train_vla

        folder = checkpoint_folder(policy)
        recorded = next((p / SETTINGS for p in folder.parents if (p / SETTINGS).is_file()), None)
        if recorded is not None:  # trained the same way as the learner
            run = json.loads(recorded.read_text())
            settings, overrides = TrainSettings(**run["settings"]), run["overrides"]
            if config.train_steps:
                settings = replace(settings, steps=config.train_steps,
                                   save_every=min(settings.save_every, config.train_steps))
        else:
            settings, overrides = preset.vla.training(steps=config.train_steps)
        return str(train_vla(dataset, out, settings, overrides, resume=resume and out.exists(),
                             init=folder if config.retrain == "continue" else None, cache_dir=learner_cache(folder)))
    if kind in ("act", "diffusion"):
        from wolfvla.policy.lerobot_baselines import BaselineSettings, train_baseline

        if config.retrain == "continue":
            raise ValueError(f"--retrain continue: {kind} is trained by lerobot-train, which starts over; "
                             "use --retrain scratch")
        chosen = preset.baselines
        settings = BaselineSettings(steps=config.train_steps or chosen.steps, batch_size=chosen.batch_size,
                                    save_every=chosen.save_every, log_every=chosen.log_every,
                                    overrides=chosen.policy_overrides(kind))
        return str(train_baseline(kind, dataset, out, settings, resume=resume and out.exists()))
    raise ValueError(f"--policy {policy}: {kind} is not a learned policy that can be retrained "
                     "(a clone.pt, or a wolfvla, act or diffusion checkpoint)")


def learner_cache(checkpoint: Path) -> Path | None:
    """The feature cache folder the learner was trained from (its ``observation.json``), so that
    a round's aggregate encodes only its new episodes, the learner's copied from there; None
    (the default folder) when the checkpoint does not say or the folder is gone."""
    from wolfvla.policy.observation import Observation

    observation = Observation.load(checkpoint)
    folder = Path(observation.cache["folder"]) if observation is not None and observation.cache else None
    return folder if folder is not None and folder.is_dir() else None


def validate_learner(checkpoint: str, out: Path, config: RoundsConfig, workers: int,
                     references_dir: Path | str | None = None) -> dict:
    """The checkpoint on the preset's validation split (as ``wolfvla evaluate --split
    validation`` runs it): success overall and per family, falls."""
    from wolfvla.benchmark.protocol import evaluate, get_benchmark
    from wolfvla.files import read_json_lines
    from wolfvla.reports.evaluation_tables import write_evaluation_tables
    from wolfvla.studies.robustness import load_policy
    from wolfvla.task.references import DEFAULT_DIR

    kind = learner_kind(checkpoint)
    policy = load_policy(kind, Path(checkpoint), threads=1 if workers > 1 else None)
    overrides = {"split": "validation", "episodes": config.validation_episodes,
                 "families": config.validation_families}
    observation = getattr(policy, "observation", None)
    if observation is not None:
        from wolfvla.benchmark.lerobot_policy import observation_protocol

        overrides.update(observation_protocol(observation))
    summary = evaluate(policy, get_benchmark(config.preset, **overrides), out, workers=workers, training={},
                       progress=False, references_dir=references_dir or DEFAULT_DIR)
    write_evaluation_tables(out)
    records = read_json_lines(out / "episodes.jsonl")
    families = sorted({r["family"] for r in records})
    per_family = {f: round(100.0 * sum(r["success"] for r in records if r["family"] == f)
                           / sum(1 for r in records if r["family"] == f), 1) for f in families}
    return {"success": summary["success"], "fell": summary["fell"], "episodes": summary["episodes"],
            "per_family": per_family}


def first_round(dagger, dataset: Path | str) -> int:
    """The number of a run's first round: ``dagger.round`` (1) after the rounds the
    starting dataset already holds."""
    from wolfvla.dagger.collect import rounds_held

    return dagger.round + rounds_held(dataset)


def collected(target: Path) -> bool:
    """Whether a round's dataset was written whole (killed after it, in its training or
    validation, the round resumes from there): its info.json, and no staging area left."""
    from wolfvla.generate.staging import staging_for

    return (Path(target) / "meta" / "info.json").exists() and not staging_for(target).exists()


def numbered(dagger, config: RoundsConfig, r: int):
    """Round ``r``'s settings: its number, and beta decayed by it (``beta * beta_decay**(r-1)``)."""
    return replace(dagger, round=r, beta=dagger.beta * config.beta_decay ** (r - 1))


def run_rounds(policy: str, dataset: Path | str, out: Path | str, dagger, config: RoundsConfig,
               workers: int = 1, backend: str = "process", address: str | None = None,
               resume: bool = False, progress: bool = True, references_dir: Path | str | None = None) -> list[dict]:
    """Run ``config.rounds`` rounds into ``out`` (see the module); returns every round's record."""
    from wolfvla.dagger.collect import collect
    from wolfvla.dagger.slots import DaggerJob
    from wolfvla.dataset.writer import STATISTICS

    out = Path(out)
    records = []
    first = first_round(dagger, dataset)
    for r in range(first, first + config.rounds):
        folder = out / f"round-{r}"
        marker = folder / "round.json"
        if marker.exists():
            record = json.loads(marker.read_text())
            records.append(record)
            policy, dataset = record["checkpoint"] or policy, record["dataset"]
            continue
        round_config = numbered(dagger, config, r)
        job = DaggerJob(round_config, str(policy), str(dataset))
        target = folder / "dataset"
        if not collected(target):
            summary = collect(job, target, workers, backend, address, resume=resume, progress=progress)
        else:  # written before a kill in the training or validation that follows
            summary = json.loads((target / "meta" / "wolfvla_info.json").read_text())["dagger"][-1]
        record = {"round": round_config.round, "beta": round_config.beta, "learner": str(policy),
                  "dataset": str(target), "collected": summary, "statistics": (target / STATISTICS).read_text(),
                  "checkpoint": None, "validation": None}
        if config.retrain != "none":
            record["checkpoint"] = retrain(str(policy), target, folder / "train", config, resume)
            record["validation"] = validate_learner(record["checkpoint"], folder / "validation", config, workers,
                                                  references_dir)
        write_text_atomically(marker, json.dumps(record, indent=1))
        records.append(record)
        write_text_atomically(out / "rounds.json", json.dumps({"config": asdict(config), "rounds": records},
                                                              indent=1, default=str))
        policy, dataset = record["checkpoint"] or policy, target
    return records
