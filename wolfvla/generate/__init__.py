"""The dataset machine: sample tasks, solve, execute and render, instruct, write.

Work is split into *slots* (one accepted plan each: its nominal expert rollout and
``perturbed_per_plan`` DART rollouts) and slots into fixed-size *chunks* per family
(``slots``), run by worker processes or Ray tasks (``backends``). Everything a slot
produces is staged under ``<out>.staging/`` (``staging``); a killed run resumed with
``--resume`` skips finished slots and redoes the others from their seeds, bit for bit.
The staged episodes are written, in chunk order and while the workers go on, into a
LeRobot dataset under ``<out>.assembling`` that becomes ``<out>`` when complete (a
killed run rebuilds it from the staging area), each plan's staged trajectory copied in
as its OC reference (``wolfvla.dataset.references``) and each episode's row
(``episode_rows``) into its episodes table. Rejected plans and fallen perturbed
rollouts are counted, never written. What a dataset holds: ``config.DatasetConfig``.
"""

from __future__ import annotations

import shutil
import time
from dataclasses import asdict
from pathlib import Path

from tqdm import tqdm

from wolfvla.generate.backends import check_backend, in_order, run_jobs
from wolfvla.generate.config import DEFAULT_NOISE, DatasetConfig, with_overrides
from wolfvla.generate.slots import Chunk, chunks, family_tasks, ordered_chunks, run_chunk, run_slot
from wolfvla.generate.staging import (STAGING_SUFFIX, OutputExists, Staging, check_output, check_writable, prepare,
                                      run_identity, staging_for)
from wolfvla.ocp.synthesize import ocp_fingerprint

__all__ = [
    "DEFAULT_NOISE", "STAGING_SUFFIX", "Chunk", "DatasetConfig", "OutputExists", "Staging", "check_backend",
    "check_output", "check_writable", "chunks", "family_tasks", "generate", "in_order", "ordered_chunks", "prepare",
    "run_chunk", "run_identity", "run_slot", "staging_for", "with_overrides",
]


def generate(config: DatasetConfig, out: Path, workers: int = 1, backend: str = "process",
             address: str | None = None, resume: bool = False, keep_staging: bool = False,
             progress: bool = True) -> dict:
    """Generate the dataset at ``out``; returns the run summary.

    Episodes are written into the LeRobot dataset while the workers go on, in chunk
    order (deterministic), as soon as every earlier chunk is done.
    """
    from wolfvla.dataset.writer import DatasetAssembler

    out = Path(out)
    staging = prepare(out, config, resume)
    # a resumed run killed after its dataset was renamed into place rebuilds it (its
    # staging area proves it wrote it); any other existing output is never replaced
    replace_finished = resume and out.is_dir() and any(out.iterdir())
    jobs = ordered_chunks(config)
    total_slots = sum(len(c.slots) for c in jobs)
    start = time.perf_counter()
    assembler = DatasetAssembler(out, config.repo_id)
    records: list[dict] = []
    write_s = 0.0
    bar = tqdm(total=total_slots, desc="generating plans", unit="plan", disable=not progress)
    finished = run_jobs(config, staging.root, jobs, workers, backend, address)
    for _, chunk_records in in_order(finished, lambda _, chunk: bar.update(len(chunk))):
        for record in chunk_records:  # written once every earlier chunk is
            begin = time.perf_counter()
            reference = staging.trajectory_path(record["family"], record["slot"])
            for key in record["episodes"]:
                assembler.add(*staging.read_episode(key), reference=reference)
            write_s += time.perf_counter() - begin
            records.append(record)
        bar.set_postfix(episodes=len(assembler.rows),
                        rejected=sum(r["rejected_ocp"] + r["rejected_execution"] for r in records))
    bar.close()
    summary = _summary(records, [k for r in records for k in r["episodes"]])
    begin = time.perf_counter()
    if out.is_dir() and not any(out.iterdir()):
        out.rmdir()  # an empty folder given as --out (check_output allows it)
    table = assembler.finish({"config": asdict(config), "ocp_fingerprint": ocp_fingerprint(),
                              "control_period_s": 0.03, "fps_label": 33, **summary}, overwrite=replace_finished)
    write_s += time.perf_counter() - begin
    wall = time.perf_counter() - start
    summary["timing"]["write_s"] = round(write_s, 2)
    summary["timing"]["wall_s"] = round(wall, 2)
    summary["dataset_s"] = round(float(table["length_s"].sum()), 2) if len(table) else 0.0
    summary["dataset_s_per_wall_s"] = round(summary["dataset_s"] / max(wall, 1e-9), 3)
    if not keep_staging:
        shutil.rmtree(staging.root)
    return summary


def _summary(records: list[dict], keys: list[str]) -> dict:
    timing = {k: round(sum(r["timing"][k] for r in records), 2) for k in ("solve_s", "execute_s", "render_s", "stage_s")}
    return {
        "episodes": len(keys),
        "plans": sum(1 for r in records if r["episodes"]),
        "slots": len(records),
        "slots_given_up": sum(1 for r in records if not r["episodes"]),
        "rejected_ocp": sum(r["rejected_ocp"] for r in records),
        "rejected_execution": sum(r["rejected_execution"] for r in records),
        "discarded_perturbed": sum(r["discarded_perturbed"] for r in records),
        "resumed_slots": sum(1 for r in records if r.get("resumed")),
        "timing": timing,
    }
