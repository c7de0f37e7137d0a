"""The unit of work: a *slot* is one accepted plan and its rollouts, a *chunk* the slots
of one family that one worker solves in order, each warm-started from the previous
slot's solution when their knots match (measured: 3-7 Box-FDDP iterations instead of
6-27 cold, benchmarks/results/ocp_speed.md). Chunks do not depend on the number of workers, so
the same seed gives the same episodes whatever ``--workers`` is; a slot's tasks, noise
and phrasings all come from ``wolfvla.scene.seeds``.
"""

from __future__ import annotations

import json
import time
from dataclasses import asdict, dataclass, replace
from functools import lru_cache
from pathlib import Path

from wolfvla.files import json_default
from wolfvla.generate.config import DatasetConfig
from wolfvla.generate.episode_rows import episode_row
from wolfvla.generate.staging import Staging
from wolfvla.scene.seeds import derive_seed, training_task_seed

# relative solve cost of the families: the dearest chunks start first
COST_RANK = ("stairs_up_down", "stairs_up", "walk_around", "side_walk", "turn", "walk_forward", "squat")


@dataclass(frozen=True)
class Chunk:
    family: str
    slots: tuple[int, ...]


def chunks(config: DatasetConfig) -> list[Chunk]:
    out = []
    for family in config.families:
        slots = list(range(config.plans_per_family))
        for start in range(0, len(slots), config.chunk_size):
            out.append(Chunk(family, tuple(slots[start:start + config.chunk_size])))
    return out


def ordered_chunks(config: DatasetConfig) -> list[Chunk]:
    """Chunks in the order they are run and their episodes written (dearest first)."""
    rank = {f: i for i, f in enumerate(COST_RANK)}
    return sorted(chunks(config), key=lambda c: (rank.get(c.family, len(rank)), c.slots[0]))


def family_tasks(config: DatasetConfig, family: str) -> list[tuple[int, object]]:
    """The first-attempt (seed, task) of every slot of the family, ordered so that
    neighbouring slots have similar footsteps (their warm starts then apply)."""
    return _family_tasks(json.dumps(asdict(config), default=json_default, sort_keys=True), family)


@lru_cache(maxsize=16)
def _family_tasks(config_json: str, family: str) -> list[tuple[int, object]]:
    from wolfvla.ocp.synthesize import footstep_signature
    from wolfvla.scene.tasks import sample_task

    config = DatasetConfig(**{**json.loads(config_json), "families": tuple(json.loads(config_json)["families"])})
    tasks = []
    for slot in range(config.plans_per_family):
        seed = training_task_seed(config.seed, family, slot, 0)
        task = sample_task(family, seed, "train", distractors=config.distractors, horizon=config.horizon)
        phases, _ = task.skill().plan()
        key = (str(footstep_signature(phases)), json.dumps(task.params, sort_keys=True))
        tasks.append((key, seed, task))
    tasks.sort(key=lambda item: item[0])
    return [(seed, task) for _, seed, task in tasks]


def run_slot(config: DatasetConfig, staging: Staging, family: str, slot: int, previous=None) -> tuple[dict, object]:
    """Produce one accepted plan and its episodes; returns the slot record and the
    trajectory (the next slot's warm start)."""
    from wolfvla.instructions import instruct
    from wolfvla.ocp import synthesize
    from wolfvla.scene.mjcf import build_robot
    from wolfvla.scene.tasks import sample_task
    from wolfvla.sim.execute import ExecutionConfig, execute, recovered

    record = {"family": family, "slot": slot, "episodes": [], "rejected_ocp": 0, "rejected_execution": 0,
              "discarded_perturbed": 0, "rejections": [], "timing": {"solve_s": 0.0, "execute_s": 0.0,
                                                                      "render_s": 0.0, "stage_s": 0.0}}
    timing = record["timing"]
    for attempt in range(config.max_attempts):
        if attempt == 0:
            seed, task = family_tasks(config, family)[slot]
        else:
            seed = training_task_seed(config.seed, family, slot, attempt)
            task = sample_task(family, seed, "train", distractors=config.distractors, horizon=config.horizon)
        start = time.perf_counter()
        traj = synthesize(task.skill(), seed=seed, warm_start=previous)
        timing["solve_s"] += time.perf_counter() - start
        if not traj.accepted:
            record["rejected_ocp"] += 1
            record["rejections"].append({"seed": seed, "stage": "ocp", "why": traj.report["failures"]})
            continue
        robot = build_robot(task.scene)
        rollouts = []
        # the nominal rollout, then perturbed ones until enough stayed up (at most 3x tries)
        for r in range(1 + 3 * config.perturbed_per_plan):
            if r > 0 and len(rollouts) == config.episodes_per_plan:
                break
            noise = 0.0 if r == 0 else float(config.noise[family])
            execution = ExecutionConfig(render=True, target_noise=noise, noise_seed=derive_seed(seed, "noise", r))
            if r > 0:
                # physics alone first (a twentieth of a rendered rollout; rendering does not
                # change it): the frames of a rollout the expert does not recover from are
                # never drawn, and about a third of the perturbed ones are discarded
                start = time.perf_counter()
                trial = execute(traj, robot, replace(execution, render=False))
                timing["execute_s"] += time.perf_counter() - start
                if not recovered(trial.report):
                    record["discarded_perturbed"] += 1
                    continue
            start = time.perf_counter()
            episode = execute(traj, robot, execution)
            elapsed = time.perf_counter() - start
            render = episode.frames / episode.report["render_fps"] if episode.report["render_fps"] else 0.0
            timing["render_s"] += render
            timing["execute_s"] += elapsed - render
            if r == 0 and not episode.report["accepted"]:
                break
            if r > 0 and not recovered(episode.report):
                record["discarded_perturbed"] += 1
                continue
            rollouts.append((r, noise, episode))
        if not rollouts:
            record["rejected_execution"] += 1
            record["rejections"].append({"seed": seed, "stage": "execution", "why": "expert not accepted"})
            continue
        start = time.perf_counter()
        traj.save(staging.trajectory_path(family, slot))
        nominal = rollouts[0][2].report
        for r, noise, episode in rollouts:
            key = f"{family}-{slot:06d}-{r:02d}"
            text = instruct(task, derive_seed(seed, "instruction", r), config.paraphrase_rate)
            meta = episode_row(task, traj, seed, slot, r, noise, episode, nominal, text)
            staging.write_episode(key, {"state": episode.state, "action": episode.action,
                                        "images": episode.images}, meta)
            record["episodes"].append(key)
        timing["stage_s"] += time.perf_counter() - start
        record["seed"] = seed
        record["knots"] = traj.knots
        break
    staging.write_json(staging.slot_marker(family, slot), record)
    return record, (traj if record["episodes"] else None)


def run_chunk(config: DatasetConfig, staging_root: str, chunk: Chunk) -> list[dict]:
    """A worker's job: the chunk's slots in order, each warm-started from the last."""
    import wolfvla  # noqa: F401  (EGL and thread settings in a fresh process)
    from wolfvla.trajectory import Trajectory

    staging = Staging(Path(staging_root))
    previous, records = None, []
    for slot in chunk.slots:
        done = staging.done(chunk.family, slot)
        if done is not None:
            path = staging.trajectory_path(chunk.family, slot)
            previous = Trajectory.load(path) if done["episodes"] and path.exists() else None
            records.append({**done, "resumed": True})
            continue
        record, previous = run_slot(config, staging, chunk.family, slot, previous)
        records.append(record)
    return records
