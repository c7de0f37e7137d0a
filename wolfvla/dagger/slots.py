"""A DAgger round's unit of work, as generation's (``wolfvla.generate.slots``): a *slot*
is one plan of the dataset and its ``rollouts_per_plan`` learner rollouts, a chunk the
slots of one family that one worker runs. A finished slot leaves its episodes and, last,
its marker in the staging area (``wolfvla.generate.staging``), so a killed round resumed
skips it; an unfinished one is redone from its seeds, bit for bit."""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

from wolfvla.dagger.config import DaggerConfig
from wolfvla.generate.slots import Chunk
from wolfvla.generate.staging import Staging


@dataclass(frozen=True)
class DaggerJob:
    """What every worker of a round needs: the round's settings, the learner (a clone
    checkpoint file, a LeRobot checkpoint folder or a built-in policy's name), the dataset
    whose plans it rolls out on, and ``policy_settings`` for ``make_policy``."""

    config: DaggerConfig
    policy: str
    dataset: str
    policy_settings: dict = field(default_factory=dict)


def rollout_index(config: DaggerConfig, r: int) -> int:
    """The episode's ``rollout_index``: unique within its plan across rounds (the
    dataset's nominal and DART rollouts use 0..99)."""
    return 1000 * config.round + r


@lru_cache(maxsize=2)
def load_learner(policy: str, settings_json: str = "{}"):
    """The learner, loaded once per process; a reference-reading policy is refused."""
    from wolfvla.benchmark.policies import make_policy

    settings = json.loads(settings_json)
    if policy.endswith(".pt") and Path(policy).is_file():
        learner = make_policy("clone", checkpoint=policy)
    else:
        learner = make_policy(policy, **settings)
    if getattr(learner, "sees_reference", False):
        raise ValueError(f"--policy {policy} reads the OC reference; a DAgger learner sees its observation only")
    return learner


def run_dagger_slot(job: DaggerJob, staging: Staging, plan) -> dict:
    """Roll the learner out on one plan; stage every kept episode; return the slot record."""
    from wolfvla.dagger.rollout import dagger_episode
    from wolfvla.dataset.references import load_reference, reference_path
    from wolfvla.generate.episode_rows import episode_row
    from wolfvla.instructions import instruct
    from wolfvla.scene.mjcf import build_robot
    from wolfvla.scene.seeds import derive_seed

    config = job.config
    learner = load_learner(job.policy, json.dumps(job.policy_settings, sort_keys=True))
    traj = load_reference(job.dataset, plan.row)
    task = plan.task()
    robot = build_robot(task.scene)
    nominal = {"max_base_error_m": plan.row["expert_max_base_error_m"],
               "final_target_error_m": plan.row["expert_final_error_m"]}
    record = {"family": plan.family, "slot": plan.slot, "plan_id": plan.plan_id, "episodes": [], "fell": 0,
              "reference": str(reference_path(job.dataset, plan.row)),
              "dropped_short": 0, "learner_steps": 0, "steps": 0, "far_cut_episodes": 0, "far_cut_frames": 0,
              "timing": {"rollout_s": 0.0, "stage_s": 0.0}}
    for r in range(config.rollouts_per_plan):
        index = rollout_index(config, r)
        seed = derive_seed(config.seed, "dagger", plan.plan_id, index)
        text = instruct(task, derive_seed(seed, "instruction"), config.paraphrase_rate)
        begin = time.perf_counter()
        result = dagger_episode(learner, traj, robot, text["instruction"], config, seed)
        record["timing"]["rollout_s"] += time.perf_counter() - begin
        record["fell"] += result.fell
        record["steps"] += result.kept
        record["learner_steps"] += round(result.learner_share * result.kept)
        record["far_cut_episodes"] += result.far_cut_frames > 0
        record["far_cut_frames"] += result.far_cut_frames
        if result.kept < config.min_frames:
            record["dropped_short"] += 1
            continue
        begin = time.perf_counter()
        arrays = result.arrays
        meta = episode_row(task, traj, int(plan.row["seed"]), plan.slot, index, config.target_noise,
                           result.episode, nominal, text)
        meta.update(dagger_fields(config, result, learner.name))
        meta.update(frames=result.kept, length_s=result.kept * traj.dt,
                    episode_max_base_error_m=float(result.episode.base_error[:result.kept].max()))
        key = f"{plan.family}-{plan.slot:06d}-{index:05d}"
        staging.write_episode(key, arrays, meta)
        record["episodes"].append(key)
        record["timing"]["stage_s"] += time.perf_counter() - begin
    staging.write_json(staging.slot_marker(plan.family, plan.slot), record)
    return record


def dagger_fields(config: DaggerConfig, result, learner: str) -> dict:
    """The episodes-table columns a DAgger episode adds to generation's row."""
    return {"rollout": "dagger", "dagger_round": config.round, "beta": config.beta, "beta_mode": config.beta_mode,
            "learner": learner, "learner_share": round(result.learner_share, 4), "fell": result.fell,
            "fall_step": -1 if result.fall_step is None else int(result.fall_step),
            "frames_rolled_out": int(result.episode.frames), "start": json.dumps(result.start),
            "label_knot": config.label_knot, "label_shift_mean": round(result.label_shift, 3)}


def run_dagger_chunk(job: DaggerJob, staging_root: str, chunk: Chunk) -> list[dict]:
    """A worker's job (``wolfvla.generate.backends.run_jobs``'s runner): the chunk's slots."""
    import wolfvla  # noqa: F401  (EGL and thread settings in a fresh process)
    from wolfvla.dagger.plans import read_plans

    staging = Staging(Path(staging_root))
    plans = {(p.family, p.slot): p for p in read_plans(job.dataset)}
    records = []
    for slot in chunk.slots:
        done = staging.done(chunk.family, slot)
        if done is not None:
            records.append({**done, "resumed": True})
            continue
        records.append(run_dagger_slot(job, staging, plans[(chunk.family, slot)]))
    return records
