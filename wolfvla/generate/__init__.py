"""The dataset machine: sample tasks, solve, execute and render, instruct, write.

Work is split into *slots* (one accepted plan each: its nominal expert rollout and
``perturbed_per_plan`` DART rollouts) and slots into fixed-size *chunks* per family,
run by worker processes (or Ray tasks). A chunk solves its slots in order, each
warm-started from the previous slot's solution when their knots match (measured:
3-7 Box-FDDP iterations instead of 6-27 cold, benchmarks/ocp_speed.py). Chunks do
not depend on the number of workers, so the same seed gives the same episodes
whatever ``--workers`` is.

Everything a slot produces is staged under ``<out>.staging/`` with atomic renames,
the slot's marker last; a killed run resumed with ``--resume`` skips finished slots
and redoes the others from their seeds, bit for bit. The staged episodes are written,
in chunk order and while the workers go on, into a LeRobot dataset under
``<out>.assembling`` that becomes ``<out>`` when complete (a killed run rebuilds it
from the staging area), each plan's staged trajectory copied in as its OC reference
(``wolfvla.dataset.references``). Rejected plans and fallen perturbed rollouts are counted,
never written.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import asdict, dataclass, field, replace
from functools import lru_cache
from multiprocessing import get_context
from pathlib import Path

import numpy as np
from tqdm import tqdm

from wolfvla.files import write_text_atomically
from wolfvla.ocp.skills import SKILLS
from wolfvla.ocp.synthesize import ocp_fingerprint
from wolfvla.scene.seeds import derive_seed, training_task_seed

STAGING_SUFFIX = ".staging"


@dataclass(frozen=True)
class DatasetConfig:
    """What a dataset holds and how it is made.

    families: task families to generate.
    plans_per_family: accepted plans (OCP solutions) per family.
    perturbed_per_plan: DART rollouts per plan besides the nominal one (0: nominal only,
        the paper's recipe).
    noise: per-family std [rad] of the noise on executed joint targets of the perturbed
        rollouts (``wolfvla calibrate-noise``: the largest level the expert survives
        in 70% of rollouts).
    horizon: restrict tasks to one horizon class (S, M, L), None for all.
    distractors: distractor count per scene, None: 0-3 at random.
    max_attempts: samples tried per slot before it is given up (rejections counted).
    chunk_size: slots solved in sequence by one worker (warm-start chain).
    paraphrase_rate: share of training instructions paraphrased.
    seed: the seed every task, noise and instruction is derived from.
    """

    families: tuple[str, ...] = tuple(SKILLS)
    plans_per_family: int = 1
    perturbed_per_plan: int = 1
    noise: dict = field(default_factory=lambda: dict(DEFAULT_NOISE))
    horizon: str | None = None
    distractors: int | None = None
    max_attempts: int = 4
    chunk_size: int = 4
    paraphrase_rate: float = 0.5
    seed: int = 0
    repo_id: str = "wolfvla/dataset"

    def __post_init__(self):
        unknown = [f for f in self.families if f not in SKILLS]
        if unknown:
            raise ValueError(f"unknown task famil{'y' if len(unknown) == 1 else 'ies'} {unknown}; "
                             f"families are {list(SKILLS)}")
        if not self.families:
            raise ValueError("no task families given")
        if self.plans_per_family < 1:
            raise ValueError("need at least one plan per family (episodes must be > 0)")
        if self.perturbed_per_plan < 0 or self.max_attempts < 1 or self.chunk_size < 1:
            raise ValueError("perturbed_per_plan >= 0, max_attempts >= 1 and chunk_size >= 1")

    @property
    def episodes_per_plan(self) -> int:
        return 1 + self.perturbed_per_plan


# Calibrated on 2026-12-15 with wolfvla.generate.calibrate (2 plans x 8 rollouts per level,
# horizon S, servos kp 600 legs / 300 arms): the largest level at which the expert
# recovers (wolfvla.sim.execute.recovered) in >= 70% of rollouts. Recovery at
# 0.01/0.02/0.03/0.04/0.05/0.06/0.08 rad:
#   walk_forward 100/100/100/100/88/69/31 %   side_walk 100/100/100/100/88/69/31 %
#   stairs_up 100/100/100/94/94/88/38 %       stairs_up_down 100/94/88/50/38/12/0 %
#   turn 100/100/100/100/100/88/31 %          squat 100/100/100/100/100/100/75 %
#   walk_around 100/100/100/100/75/56/19 %
DEFAULT_NOISE = {
    "walk_forward": 0.05, "side_walk": 0.05, "stairs_up": 0.06, "stairs_up_down": 0.03,
    "turn": 0.06, "squat": 0.08, "walk_around": 0.05,
}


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


# -- staging ---------------------------------------------------------------------------------
class Staging:
    """The folder where slots leave their results (all writes atomic)."""

    def __init__(self, root: Path):
        self.root = Path(root)

    def slot_marker(self, family: str, slot: int) -> Path:
        return self.root / "slots" / f"{family}-{slot:06d}.json"

    def episode_path(self, key: str) -> Path:
        return self.root / "episodes" / f"{key}.npz"

    def trajectory_path(self, family: str, slot: int) -> Path:
        return self.root / "trajectories" / f"{family}-{slot:06d}.npz"

    def write_json(self, path: Path, data: dict) -> None:
        write_text_atomically(path, json.dumps(data, default=_plain))

    def write_episode(self, key: str, arrays: dict, meta: dict) -> None:
        path = self.episode_path(key)
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(path.stem + ".part.npz")
        np.savez(tmp, meta=np.array(json.dumps(meta, default=_plain)), **arrays)
        os.replace(tmp, path)

    def read_episode(self, key: str) -> tuple[dict, dict]:
        with np.load(self.episode_path(key)) as data:
            meta = json.loads(str(data["meta"]))
            return {k: data[k] for k in ("state", "action", "images")}, meta

    def done(self, family: str, slot: int) -> dict | None:
        path = self.slot_marker(family, slot)
        return json.loads(path.read_text()) if path.exists() else None


def _plain(value):
    if isinstance(value, (np.floating, np.integer, np.bool_)):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, tuple):
        return list(value)
    raise TypeError(type(value).__name__)


# -- one slot --------------------------------------------------------------------------------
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
            start = time.perf_counter()
            episode = execute(traj, robot, ExecutionConfig(render=True, target_noise=noise,
                                                           noise_seed=derive_seed(seed, "noise", r)))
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
            meta = _episode_meta(task, traj, seed, slot, r, noise, episode, nominal, text)
            staging.write_episode(key, {"state": episode.state, "action": episode.action,
                                        "images": episode.images}, meta)
            record["episodes"].append(key)
        timing["stage_s"] += time.perf_counter() - start
        record["seed"] = seed
        record["knots"] = traj.knots
        break
    staging.write_json(staging.slot_marker(family, slot), record)
    return record, (traj if record["episodes"] else None)


def _episode_meta(task, traj, seed, slot, rollout, noise, episode, nominal, text) -> dict:
    scene, p = task.scene, task.params
    return {
        "plan_id": traj.id, "family": task.family, "slot": slot, "seed": seed, "split": scene.split,
        "target_type": scene.target.type, "target_colour": scene.target.colour,
        "target_x": scene.target.x, "target_y": scene.target.y, "grid_i": scene.grid_cell[0],
        "grid_j": scene.grid_cell[1], "n_distractors": len(scene.distractors),
        "distractors": json.dumps([d.to_dict() for d in scene.distractors]),
        "horizon": task.horizon, "params": json.dumps(p, sort_keys=True),
        "stair_rise": p.get("rise", float("nan")), "stair_tread": p.get("tread", float("nan")),
        "squat_height": p.get("height", float("nan")),
        "ocp_iterations": traj.solver["iterations"], "ocp_solve_s": traj.report["solve_s"],
        "ocp_warm_started": traj.report["warm_started"], "ocp_cost": traj.solver["cost"],
        "expert_max_base_error_m": nominal["max_base_error_m"],
        "expert_final_error_m": nominal["final_target_error_m"],
        "rollout": "nominal" if rollout == 0 else "perturbed", "rollout_index": rollout, "noise_std": noise,
        "episode_max_base_error_m": episode.report["max_base_error_m"],
        "instruction": text["instruction"], "instruction_template": text["template"],
        "instruction_paraphrased": text["paraphrased"],
        "frames": episode.frames, "length_s": episode.frames * traj.dt,
        "scene": json.dumps(scene.to_dict(), default=_plain),
    }


def family_tasks(config: DatasetConfig, family: str) -> list[tuple[int, object]]:
    """The first-attempt (seed, task) of every slot of the family, ordered so that
    neighbouring slots have similar footsteps (their warm starts then apply)."""
    return _family_tasks(json.dumps(asdict(config), default=_plain, sort_keys=True), family)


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


# -- the whole run ---------------------------------------------------------------------------
class OutputExists(ValueError):
    pass


def staging_for(out: Path) -> Path:
    return out.with_name(out.name + STAGING_SUFFIX)


def run_identity(config: DatasetConfig) -> dict:
    """What a resumed run must share with the run it continues: the configuration and
    the OCP it solves with (``ocp_fingerprint``)."""
    return {**json.loads(json.dumps(asdict(config), default=_plain)), "ocp_fingerprint": ocp_fingerprint()}


def check_output(out: Path, config: DatasetConfig, resume: bool) -> None:
    """Raise ValueError when the run cannot start here; leaves nothing behind."""
    out = Path(out)
    staging = staging_for(out)
    if out.exists() and not out.is_dir():
        raise OutputExists(f"{out} exists and is not a folder")
    check_writable(out)
    if out.exists() and any(out.iterdir()):
        if not resume:
            raise OutputExists(f"{out} exists and is not empty; use --resume or another --out")
        if not staging.exists():
            raise OutputExists(f"{out} is a finished dataset (no {staging.name} to resume from)")
    config_file = staging / "config.json"
    wanted = run_identity(config)
    if staging.exists():
        if not resume:
            raise OutputExists(f"{staging} holds an unfinished run; use --resume to continue it")
        stored = json.loads(config_file.read_text()) if config_file.exists() else None
        if stored is not None and stored != wanted:
            raise ValueError(f"{staging} was started with another configuration or OCP version; "
                             "remove it to start over")


def check_writable(out: Path) -> None:
    """ValueError unless the folder that will hold ``out`` and its ``.staging`` and
    ``.assembling`` siblings can be created and written: a probe file is created and
    removed in the nearest existing ancestor (permissions alone say nothing for root)."""
    parent = Path(os.path.abspath(out)).parent
    while not parent.exists() and not parent.is_symlink():
        parent = parent.parent
    if not parent.is_dir():
        raise ValueError(f"cannot write {out}: {parent} is not a folder")
    try:
        fd, probe = tempfile.mkstemp(prefix=".wolfvla-probe-", dir=parent)
    except OSError as exc:
        raise ValueError(f"cannot write {out}: {parent} is not writable ({exc.strerror or exc})") from None
    os.close(fd)
    os.unlink(probe)


def check_backend(backend: str) -> None:
    """ValueError when the backend cannot run here (Ray not installed)."""
    if backend not in ("process", "ray"):
        raise ValueError(f"unknown backend {backend!r}; use process or ray")
    if backend == "ray":
        try:
            import ray  # noqa: F401
        except ImportError:
            raise ValueError("--backend ray needs Ray, which cannot be imported here "
                             "(pip install -e '.[ray]'); or use --backend process") from None


def prepare(out: Path, config: DatasetConfig, resume: bool) -> Staging:
    """Check the output, then create (or reopen) the staging area."""
    check_output(out, config, resume)
    staging = staging_for(Path(out))
    config_file = staging / "config.json"
    staging.mkdir(parents=True, exist_ok=True)
    if not config_file.exists():
        Staging(staging).write_json(config_file, run_identity(config))
    return Staging(staging)


# relative solve cost of the families: the dearest chunks start first
COST_RANK = ("stairs_up_down", "stairs_up", "walk_around", "side_walk", "turn", "walk_forward", "squat")


def ordered_chunks(config: DatasetConfig) -> list[Chunk]:
    """Chunks in the order they are run and their episodes written (dearest first)."""
    rank = {f: i for i, f in enumerate(COST_RANK)}
    return sorted(chunks(config), key=lambda c: (rank.get(c.family, len(rank)), c.slots[0]))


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
    finished: dict[int, list[dict]] = {}
    records: list[dict] = []
    next_chunk, write_s = 0, 0.0
    bar = tqdm(total=total_slots, desc="generating plans", unit="plan", disable=not progress)
    for index, chunk_records in _run_jobs(config, staging.root, jobs, workers, backend, address):
        finished[index] = chunk_records
        bar.update(len(chunk_records))
        while next_chunk in finished:  # write every chunk whose predecessors are written
            for record in finished.pop(next_chunk):
                begin = time.perf_counter()
                reference = staging.trajectory_path(record["family"], record["slot"])
                for key in record["episodes"]:
                    assembler.add(*staging.read_episode(key), reference=reference)
                write_s += time.perf_counter() - begin
                records.append(record)
            next_chunk += 1
        bar.set_postfix(episodes=len(assembler.rows),
                        rejected=sum(r["rejected_ocp"] + r["rejected_execution"] for r in records))
    bar.close()
    summary = _summary(config, records, [k for r in records for k in r["episodes"]])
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


def _summary(config: DatasetConfig, records: list[dict], keys: list[str]) -> dict:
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


def _run_jobs(config, staging_root: Path, jobs: list[Chunk], workers: int, backend: str, address: str | None):
    if backend == "ray":
        yield from _run_ray(config, staging_root, jobs, workers, address)
        return
    if backend != "process":
        raise ValueError(f"unknown backend {backend!r}; use process or ray")
    if workers <= 1:
        for index, job in enumerate(jobs):
            yield index, run_chunk(config, str(staging_root), job)
        return
    with ProcessPoolExecutor(max_workers=workers, mp_context=get_context("spawn")) as pool:
        futures = {pool.submit(run_chunk, config, str(staging_root), job): i for i, job in enumerate(jobs)}
        for future in as_completed(futures):
            yield futures[future], future.result()


def _run_ray(config, staging_root: Path, jobs: list[Chunk], workers: int, address: str | None):
    import ray

    started = not ray.is_initialized()
    if started:
        if address:
            ray.init(address=address)
        else:
            ray.init(num_cpus=max(1, workers), include_dashboard=False, log_to_driver=False)
    remote = ray.remote(num_cpus=1)(run_chunk)
    try:
        index = {remote.remote(config, str(staging_root), job): i for i, job in enumerate(jobs)}
        pending = list(index)
        while pending:
            ready, pending = ray.wait(pending, num_returns=1)
            yield index[ready[0]], ray.get(ready[0])
    finally:
        if started:
            ray.shutdown()


def with_overrides(config: DatasetConfig, families=None, episodes: int | None = None,
                   seed: int | None = None) -> DatasetConfig:
    """The preset's config with the CLI's --families / --episodes / --seed applied."""
    changes = {}
    if families:
        changes["families"] = tuple(families)
    if seed is not None:
        changes["seed"] = seed
    config = replace(config, **changes)
    if episodes is not None:
        if episodes < 1:
            raise ValueError("--episodes must be at least 1")
        per_family = -(-episodes // len(config.families))
        config = replace(config, plans_per_family=max(1, -(-per_family // config.episodes_per_plan)))
    return config
