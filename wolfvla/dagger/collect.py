"""A DAgger round's dataset: roll the learner out on every plan of a dataset, label every
visited state with the expert, and write the dataset plus the round's episodes.

The round's slots are staged under ``<out>.staging/`` (``wolfvla.generate.staging``) by
worker processes or Ray tasks (``wolfvla.generate.backends``); a killed round resumed
with ``resume`` skips the finished slots. The staged episodes are then written, in chunk
order, into a LeRobot dataset of the round alone (inside the staging area), and that is
merged after the starting dataset into ``out`` (``wolfvla.dataset.merge``): its old
episodes keep their frames and videos byte for byte, the new ones are rollout kind
``dagger`` with their ``dagger_round``; ``wolfvla_info.json`` lists every round so far.
"""

from __future__ import annotations

import hashlib
import json
import shutil
import time
from dataclasses import asdict
from pathlib import Path

from tqdm import tqdm

from wolfvla.dagger.config import DaggerConfig
from wolfvla.dagger.plans import plan_chunks, read_plans
from wolfvla.dagger.slots import DaggerJob, run_dagger_chunk
from wolfvla.files import json_default

PART = "round-dataset"  # the round's own episodes, inside the staging area


def file_digest(*paths: Path) -> str:
    """sha1 of the files' bytes (a folder: the files directly in it), to tell a resumed
    round that its learner and dataset are those it started with."""
    digest = hashlib.sha1()
    for path in paths:
        files = sorted(p for p in Path(path).iterdir() if p.is_file()) if Path(path).is_dir() else [Path(path)]
        for file in files:
            digest.update(file.name.encode())
            digest.update(file.read_bytes())
    return digest.hexdigest()[:16]


def job_identity(job: DaggerJob) -> dict:
    """What a resumed round must share with the one it continues: its settings, the
    learner's bytes and the dataset's episodes (``generate.staging.run_identity``)."""
    from wolfvla.dataset.writer import EPISODES_TABLE
    from wolfvla.generate.staging import run_identity

    policy = Path(job.policy)
    if policy.exists():
        from wolfvla.benchmark.lerobot_policy import checkpoint_folder

        learner = file_digest(policy if policy.is_file() else checkpoint_folder(policy))
    else:
        learner = job.policy  # a built-in policy: its name is all it is
    return {**run_identity(job.config), "policy": job.policy, "policy_settings": job.policy_settings,
            "learner": learner, "dataset": file_digest(Path(job.dataset) / EPISODES_TABLE)}


def rounds_held(dataset: Path | str) -> int:
    """The last DAgger round a dataset holds (0 for generated data): a run that starts from
    an aggregate numbers its rounds on from there, so that its episodes' rollout indices
    (``slots.rollout_index``) and seeds are not those of a round the dataset already has."""
    from wolfvla.dataset.writer import INFO

    info = json.loads((Path(dataset) / INFO).read_text())
    return max((int(r["round"]) for r in info.get("dagger", [])), default=0)


def check_round(job: DaggerJob, out: Path, resume: bool) -> None:
    """ValueError (nothing written) when the round cannot start: its output, a learner
    that does not load or reads the reference, a dataset without plans."""
    from wolfvla.dagger.slots import load_learner
    from wolfvla.generate.staging import check_output

    if not (Path(job.dataset) / "meta" / "info.json").exists():
        raise ValueError(f"--dataset {job.dataset} is not a dataset (no meta/info.json)")
    if not read_plans(job.dataset):
        raise ValueError(f"--dataset {job.dataset} has no plans")
    check_output(out, job.config, resume, job_identity(job))
    load_learner(job.policy, json.dumps(job.policy_settings, sort_keys=True))


def collect(job: DaggerJob, out: Path | str, workers: int = 1, backend: str = "process",
            address: str | None = None, resume: bool = False, keep_staging: bool = False,
            progress: bool = True) -> dict:
    """Run one round into ``out``; returns its summary."""
    from wolfvla.dataset.merge import merge_datasets, merged_table
    from wolfvla.dataset.writer import INFO, DatasetAssembler, read_episodes_table
    from wolfvla.generate.backends import in_order, run_jobs
    from wolfvla.generate.staging import prepare

    out = Path(out)
    staging = prepare(out, job.config, resume, job_identity(job))
    replace_finished = resume and out.is_dir() and any(out.iterdir())
    plans = read_plans(job.dataset)
    jobs = plan_chunks(plans, job.config.chunk_size)
    start = time.perf_counter()
    base = read_episodes_table(job.dataset)
    repo_id = json.loads((Path(job.dataset) / "meta" / "info.json").read_text()).get("repo_id") or "wolfvla/dagger"
    part = DatasetAssembler(staging.root / PART, repo_id)
    records: list[dict] = []
    bar = tqdm(total=len(plans), desc=f"DAgger round {job.config.round}", unit="plan", disable=not progress)
    finished = run_jobs(job, staging.root, jobs, workers, backend, address, runner=run_dagger_chunk)
    for _, chunk_records in in_order(finished, lambda _, chunk: bar.update(len(chunk))):
        for record in chunk_records:
            for key in record["episodes"]:
                arrays, meta = staging.read_episode(key)
                part.add(arrays, meta, reference=record["reference"])
            records.append(record)
        bar.set_postfix(episodes=len(part.rows), fell=sum(r["fell"] for r in records))
    bar.close()
    summary = round_summary(job, records)
    if not part.rows:
        raise RuntimeError(f"DAgger round {job.config.round}: no episode of {summary['frames_min']} frames or more "
                           f"({summary['rollouts']} rollouts, {summary['fell']} fell early)")
    part_table = part.finish({"dagger_round": job.config.round}, overwrite=True)
    base_info = json.loads((Path(job.dataset) / INFO).read_text())
    kept = {k: v for k, v in summary.items() if k not in ("timing", "resumed_slots")}  # same seed, same bytes
    info = {**base_info, "dagger": [*base_info.get("dagger", []), kept]}
    old = base.assign(dagger_round=base["dagger_round"] if "dagger_round" in base else 0)
    table = merged_table(old, part_table)
    if out.is_dir() and not any(out.iterdir()):
        out.rmdir()  # an empty folder given as --out
    merge_datasets(job.dataset, staging.root / PART, out, repo_id, info, table=table, overwrite=replace_finished)
    summary["timing"]["wall_s"] = round(time.perf_counter() - start, 2)
    if not keep_staging:
        shutil.rmtree(staging.root)
    return summary


def far_cut_by_family(records: list[dict]) -> dict[str, dict[str, int]]:
    """family -> episodes the far-from-the-plan cut shortened and the frames it removed:
    where the learner leaves the plan for states no label can explain (slots staged before
    this count was kept give 0)."""
    counts: dict[str, dict[str, int]] = {}
    for r in records:
        family = counts.setdefault(r["family"], {"episodes": 0, "frames": 0})
        family["episodes"] += r.get("far_cut_episodes", 0)
        family["frames"] += r.get("far_cut_frames", 0)
    return counts


def round_summary(job: DaggerJob, records: list[dict]) -> dict:
    """What the round did (kept in ``wolfvla_info.json``'s ``dagger`` list)."""
    config = job.config
    steps = sum(r["steps"] for r in records)
    return {
        "round": config.round, "config": json.loads(json.dumps(asdict(config), default=json_default)),
        "policy": job.policy, "plans": len(records), "rollouts": len(records) * config.rollouts_per_plan,
        "episodes": sum(len(r["episodes"]) for r in records), "fell": sum(r["fell"] for r in records),
        "dropped_short": sum(r["dropped_short"] for r in records), "frames_min": config.min_frames,
        "frames": steps, "learner_share": round(sum(r["learner_steps"] for r in records) / max(steps, 1), 4),
        "far_cut": far_cut_by_family(records),
        "resumed_slots": sum(1 for r in records if r.get("resumed")),
        "timing": {"rollout_s": round(sum(r["timing"]["rollout_s"] for r in records), 2)},
    }
