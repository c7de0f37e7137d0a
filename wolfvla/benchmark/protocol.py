"""The evaluation protocol: tasks x horizons {S, M, L} x {no distractors, distractors} x N
rollouts, seeded and reproducible; per-episode records and aggregates (the paper's
tables of them: ``wolfvla.reports.evaluation_tables``).

    wolfvla evaluate --policy expert --preset small --workers 2 --out data/eval/expert

Each (family, horizon, index) names one unseen motion (its OC reference), posed once
without and once with distractors; every episode has its own scene, start perturbation
and pushes. The examiner keeps what the episode is (family, horizon, seeds, reference)
to itself: a policy gets observations, and only a reference policy (``sees_reference``)
gets the reference. delta-ROM is normalised by the largest mean reference step ROM over
the *preset's* whole reference set (every family), stored with the references, so
``--families`` or ``--episodes`` never change it. ``episodes.jsonl`` grows as episodes
finish; a killed run given the same ``--out`` resumes from it.
"""

from __future__ import annotations

import hashlib
import json
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import asdict, dataclass, field, replace
from multiprocessing import get_context
from pathlib import Path

import numpy as np
from tqdm import tqdm

from wolfvla.benchmark.metrics import ROM_METRICS, rom_normaliser, step_roms
from wolfvla.files import read_json_lines, write_text_atomically
from wolfvla.ocp.skills import SKILLS
from wolfvla.policy.seeding import seed_sampling
from wolfvla.scene.tasks import HORIZONS
from wolfvla.task.pushes import PushConfig
from wolfvla.task.references import DEFAULT_DIR, ReferenceCache, evaluation_task
from wolfvla.task.start import StartPerturbation
from wolfvla.task.success import SuccessCriteria

INSTRUCTIONS = ("tagged", "paraphrased", "stripped", "empty")
IMAGES = ("on", "off")
STATES = ("full", "proprio")
# validation: unseen plans of the *training* region of the motion split (and the training
# object-colour pairs), from seeds apart from the evaluation ones; checkpoints are chosen
# on it, so that no choice ever reads an evaluation task
SPLITS = {"eval": "eval", "validation": "train"}
VALIDATION_SEED_OFFSET = 7_000_000


@dataclass(frozen=True)
class BenchmarkConfig:
    """families x horizons x distractor settings x episodes rollouts, and the settings
    every episode runs under (all recorded with the results).

    normaliser_preset: the benchmark preset (``BENCHMARK_PRESETS``) whose whole reference
        set fixes the delta-ROM normaliser.
    dataset_preset: the dataset preset (``wolfvla.config.PRESETS``) whose training tasks
        each episode's unseen distance is measured against, when no dataset is given.
    instruction: tagged (default), paraphrased (held-out paraphrases), stripped (no
        spatial tags) or empty (no language): the paper's language ablations.
    image: on, or off (a black frame; the key stays so every policy keeps its inputs).
    state: full (q, v with the free-flyer pose, the paper's) or proprio (what an IMU
        would know: no world position or heading).
    push: seeded pushes on the torso (count 0: none), the robustness setting.
    start: the seeded perturbation of every episode's start pose.
    split: ``eval`` (the exam) or ``validation`` (unseen plans from the training region,
        for choosing checkpoints).
    sampling_seed: seeds a stochastic policy's draws (a flow head's starting noise) in
        every episode together with the episode's seed; another value gives the same
        episodes with other draws, to measure how much a success rate owes to them.
    """

    normaliser_preset: str = "paper"
    dataset_preset: str = "paper"
    families: tuple[str, ...] = tuple(SKILLS)
    horizons: tuple[str, ...] = HORIZONS
    distractors: tuple[bool, ...] = (False, True)
    episodes: int = 20
    seed: int = 0
    instruction: str = "tagged"
    image: str = "on"
    state: str = "full"
    push: PushConfig = field(default_factory=PushConfig)
    start: StartPerturbation = field(default_factory=StartPerturbation)
    criteria: SuccessCriteria = field(default_factory=SuccessCriteria)
    time_limit_factor: float = 1.5
    split: str = "eval"
    sampling_seed: int = 0

    @property
    def task_split(self) -> str:
        """The scene sampler's split for this protocol's tasks."""
        return SPLITS[self.split]

    def __post_init__(self):
        unknown = [f for f in self.families if f not in SKILLS]
        if unknown or not self.families:
            raise ValueError(f"unknown task families {unknown}; families are {list(SKILLS)}")
        bad = [h for h in self.horizons if h not in HORIZONS]
        if bad or not self.horizons:
            raise ValueError(f"horizons must be among S, M, L; got {self.horizons}")
        if self.episodes < 1:
            raise ValueError("--episodes must be at least 1")
        for name, value, allowed in (("split", self.split, tuple(SPLITS)),
                                     ("instruction", self.instruction, INSTRUCTIONS),
                                     ("image", self.image, IMAGES), ("state", self.state, STATES)):
            if value not in allowed:
                raise ValueError(f"unknown {name} setting {value!r}; choose one of {', '.join(allowed)}")

    def to_dict(self) -> dict:
        return json.loads(json.dumps(asdict(self), default=str))


BENCHMARK_PRESETS = {
    # 14, 210 and 840 episodes (the paper's protocol)
    "tiny": BenchmarkConfig(normaliser_preset="tiny", dataset_preset="tiny", horizons=("S",), episodes=1),
    "small": BenchmarkConfig(normaliser_preset="small", dataset_preset="small", episodes=5),
    "paper": BenchmarkConfig(normaliser_preset="paper", dataset_preset="paper"),
}


def get_benchmark(name: str, **overrides) -> BenchmarkConfig:
    if name not in BENCHMARK_PRESETS:
        raise ValueError(f"unknown benchmark preset {name!r}; choose one of {', '.join(BENCHMARK_PRESETS)}")
    return replace(BENCHMARK_PRESETS[name], **{k: v for k, v in overrides.items() if v is not None})


@dataclass(frozen=True)
class EpisodeSpec:
    family: str
    horizon: str
    distractors: bool
    index: int
    task_seed: int  # the motion (shared by the two distractor settings)
    scene_seed: int  # the scene, start perturbation and pushes
    split: str = "eval"  # the scene sampler's split

    @property
    def key(self) -> str:
        return f"{self.family}/{self.horizon}/{int(self.distractors)}/{self.index}"


def episode_specs(config: BenchmarkConfig) -> list[EpisodeSpec]:
    """Seeds from the family's and horizon's fixed positions, so a subset of families or
    horizons gives the same episodes as the whole protocol."""
    specs = []
    for family in config.families:
        f = list(SKILLS).index(family)
        for horizon in config.horizons:
            h = HORIZONS.index(horizon)
            for distractors in config.distractors:
                for i in range(config.episodes):
                    task_seed = config.seed + 1_000_000 * (f + 1) + 10_000 * h + i
                    if config.split == "validation":
                        task_seed += VALIDATION_SEED_OFFSET
                    scene_seed = task_seed + 1_000 * (2 + int(distractors))
                    specs.append(EpisodeSpec(family, horizon, distractors, i, task_seed, scene_seed,
                                             config.task_split))
    return specs


# -- the reference set -------------------------------------------------------------------------
def _reference_task(spec: EpisodeSpec, cache: ReferenceCache):
    return evaluation_task(spec.family, spec.task_seed, spec.horizon, spec.distractors, cache,
                           split=spec.split, scene_seed=spec.scene_seed)


def _solve(spec: EpisodeSpec, root: str) -> None:
    import wolfvla  # noqa: F401  (thread settings in a fresh process)

    _reference_task(spec, ReferenceCache(root))


def solve_references(specs: list[EpisodeSpec], cache: ReferenceCache, workers: int = 1,
                     progress: bool = True) -> None:
    """Solve (once, into the cache) the reference of every distinct motion of ``specs``
    whose first seed's reference is not on disk yet."""
    from wolfvla.scene.tasks import sample_task

    motions = list({(s.family, s.horizon, s.index): s for s in specs}.values())  # one per motion
    missing = [s for s in motions
               if not cache.has(sample_task(s.family, s.task_seed, s.split, distractors=0, horizon=s.horizon))]
    if not missing:
        return
    bar = tqdm(total=len(missing), desc="solving OC references", unit="motion", disable=not progress)
    if workers <= 1 or cache.root is None:
        for spec in missing:
            _reference_task(spec, cache)
            bar.update()
    else:
        with ProcessPoolExecutor(max_workers=workers, mp_context=get_context("spawn")) as pool:
            for future in as_completed([pool.submit(_solve, spec, str(cache.root)) for spec in missing]):
                future.result()
                bar.update()
    bar.close()


def reference_normaliser(config: BenchmarkConfig, cache: ReferenceCache, workers: int = 1,
                         progress: bool = True) -> dict:
    """max_t' mu_R(t', m) over the reference set of ``config.normaliser_preset`` (every family,
    horizon and index), computed once and stored with the references."""
    from wolfvla.robot import RobotModel
    from wolfvla.ocp.feasibility import terrain_from_dict
    from wolfvla.ocp.synthesize import ocp_fingerprint

    preset = get_benchmark(config.normaliser_preset)
    specs = episode_specs(replace(preset, distractors=(False,)))
    identity = {"preset": preset.normaliser_preset, "seed": preset.seed, "episodes": preset.episodes,
                "horizons": list(preset.horizons), "ocp": ocp_fingerprint()}
    name = hashlib.sha1(json.dumps(identity, sort_keys=True).encode()).hexdigest()[:12]
    path = cache.root / f"rom-normaliser-{name}.json" if cache.root is not None else None
    if path is not None and path.exists():
        return json.loads(path.read_text())
    solve_references(specs, cache, workers, progress)
    robot = RobotModel.load()
    steps: dict[str, dict[str, list[float]]] = {}
    for spec in specs:
        _, reference, _ = _reference_task(spec, cache)
        family_steps = steps.setdefault(spec.family, {m: [] for m in ROM_METRICS})
        for m, values in step_roms(reference.q, robot, terrain_from_dict(reference.terrain)).items():
            family_steps[m] += values
    normaliser = {"identity": identity, "normaliser": rom_normaliser(steps), "references": len(specs),
                  "mu_reference": {f: {m: float(np.mean(v[m])) for m in ROM_METRICS} for f, v in steps.items()}}
    if path is not None:
        write_text_atomically(path, json.dumps(normaliser, indent=1))
    return normaliser


# -- one episode ---------------------------------------------------------------------------------
def episode_env(policy, spec: EpisodeSpec, config: BenchmarkConfig, references: ReferenceCache | None = None):
    """The environment of one episode as the protocol sets it (not yet reset): the camera
    rendered only for a policy that reads it, at its own period."""
    from wolfvla.env.wolfvla_env import WolfVLAEnv

    return WolfVLAEnv(family=spec.family, split=spec.split, horizon=spec.horizon, distractors=spec.distractors,
                      instruction_mode=config.instruction,
                      image=config.image if policy.needs_images else "off", state=config.state,
                      start=config.start, push=config.push, time_limit_factor=config.time_limit_factor,
                      references=references, criteria=config.criteria,
                      camera_every=getattr(policy, "image_every", 1) if policy.needs_images else 1)


def run_episode(policy, spec: EpisodeSpec, config: BenchmarkConfig, references: ReferenceCache,
                training: dict[str, list[dict]] | None = None) -> dict:
    from wolfvla.benchmark.unseen import nearest_training_distance
    from wolfvla.ocp.feasibility import terrain_from_dict

    env = episode_env(policy, spec, config, references)
    start = time.perf_counter()
    observation, info = env.reset(seed=spec.scene_seed, options={"task_seed": spec.task_seed})
    episode = env.episode_record()  # the examiner's: never handed to a learned policy
    if getattr(policy, "sees_reference", False):
        policy.give_reference(episode.reference)
    policy.reset(observation)  # first, since a checkpoint loads here (its init draws from torch)
    seed_sampling(spec.scene_seed + 100_000_000 * config.sampling_seed)
    terminated = truncated = False
    while not (terminated or truncated):
        observation, _, terminated, truncated, info = env.step(policy.act(observation))
    tracker, reference, task = episode.tracker, episode.reference, episode.task
    terrain = terrain_from_dict(reference.terrain)
    record = {
        "policy": policy.name, "family": spec.family, "horizon": spec.horizon, "distractors": spec.distractors,
        "episode": spec.index, "key": spec.key, "task_seed": episode.task_seed, "scene_seed": spec.scene_seed,
        "success": bool(info["is_success"]), "soft_success": tracker.soft_success, "fell": bool(tracker.fell),
        "goal_counted_at": tracker.goal_counted_at, "end": tracker.end_state(),  # why an upright one failed
        "steps": env.steps, "reference_steps": reference.knots, "camera_every": env.camera_every,
        "reference_id": reference.id, "params": task.params, "n_distractors": len(task.scene.distractors),
        "target": f"{task.scene.target.colour} {task.scene.target.type}", "instruction": env.instruction,
        "start": episode.start, "pushes": len(episode.pushes),
        "nearest_train_distance": (nearest_training_distance(spec.family, task.params, training)
                                   if training is not None else None),
        "rom_steps": step_roms(np.array(episode.q), episode.robot, terrain),
        "rom_reference_steps": step_roms(reference.q, episode.robot, terrain),
        "safety": episode.safety.summary(),
        "wall_s": round(time.perf_counter() - start, 3),
    }
    env.close()
    return record


def _run_many(policy, specs: list[EpisodeSpec], config: BenchmarkConfig, root: str | None,
              training) -> list[dict]:
    import wolfvla  # noqa: F401

    cache = ReferenceCache(root)
    return [run_episode(policy, spec, config, cache, training) for spec in specs]


# -- the whole protocol --------------------------------------------------------------------------
def _read_done(out: Path, identity: dict) -> list[dict]:
    """Records of a previous run into ``out`` with the same protocol (resume)."""
    protocol_file, episodes_file = out / "protocol.json", out / "episodes.jsonl"
    if not protocol_file.exists():
        return []
    stored = json.loads(protocol_file.read_text())
    if "preset" in stored.get("protocol", {}):  # written before the preset was split in two: one name for both
        preset = stored["protocol"].pop("preset")
        stored["protocol"] = {"normaliser_preset": preset, "dataset_preset": preset, **stored["protocol"]}
    if stored != identity:
        raise ValueError(f"{out} holds results of another protocol or policy; use another --out")
    return read_json_lines(episodes_file)  # an episode whose line a kill cut short runs again


def evaluate(policy, config: BenchmarkConfig, out: Path | str, references_dir: Path | str | None = DEFAULT_DIR,
             progress: bool = True, workers: int = 1, training: dict[str, list[dict]] | None = None) -> dict:
    """Run the protocol; write episodes.jsonl, aggregate.csv and summary.json into ``out``.

    ``training``: parameters of the training tasks to measure each episode's unseen
    distance against (default: every task the preset's dataset generation may solve).
    """
    from wolfvla.benchmark.results import aggregate, min_unseen_distance, write_results
    from wolfvla.benchmark.unseen import cached_training_parameters

    out = Path(out)
    if out.exists() and not out.is_dir():
        raise ValueError(f"--out {out} exists and is not a folder")
    if getattr(policy, "observation", None) is not None:  # a checkpoint: examined as it was trained to observe
        from wolfvla.benchmark.lerobot_policy import observation_protocol

        observation_protocol(policy.observation, config.state, config.image, config.instruction)
    identity = {"policy": policy.name, "protocol": config.to_dict()}
    done = _read_done(out, identity)
    out.mkdir(parents=True, exist_ok=True)
    (out / "protocol.json").write_text(json.dumps(identity, indent=1))
    references = ReferenceCache(references_dir)
    if training is None:
        from wolfvla.config import get_preset

        training = cached_training_parameters(get_preset(config.dataset_preset).dataset, references.root)
    normaliser = reference_normaliser(config, references, workers, progress)
    specs = episode_specs(config)
    finished = {r["key"] for r in done}
    todo = [s for s in specs if s.key not in finished]
    solve_references(todo, references, workers, progress)
    wanted = {s.key for s in specs}
    records = [r for r in done if r["key"] in wanted]
    with (out / "episodes.jsonl").open("w") as stream:  # rewritten whole: drops a cut-short line
        for record in records:
            stream.write(json.dumps(record) + "\n")
        stream.flush()
        bar = tqdm(total=len(specs), initial=len(records), desc=f"evaluating {policy.name}", unit="episode",
                   disable=not progress)
        for batch in _episodes(policy, todo, config, references, workers, training):
            for record in batch:
                stream.write(json.dumps(record) + "\n")
                records.append(record)
            stream.flush()
            bar.update(len(batch))
            bar.set_postfix(success=f"{100 * np.mean([r['success'] for r in records]):.0f}%")
        bar.close()
    order = {s.key: k for k, s in enumerate(specs)}
    records.sort(key=lambda r: order[r["key"]])
    table = aggregate(records, normaliser["normaliser"])
    write_results(records, table, out, policy.name, config.to_dict(), normaliser)
    return {"policy": policy.name, "episodes": len(records),
            "success": round(100.0 * float(np.mean([r["success"] for r in records])), 1),
            "fell": round(100.0 * float(np.mean([r["fell"] for r in records])), 1),
            "min_nearest_train_distance": min_unseen_distance(records),
            "out": str(out)}


def _episodes(policy, specs, config, references, workers, training):
    """Batches of finished episode records: one episode at a time, cell by cell (family,
    horizon, distractors), in this process; or, with ``workers`` processes, up to 5
    episodes of a cell per job, as the jobs finish."""
    cells: dict[tuple, list[EpisodeSpec]] = {}
    for spec in specs:
        cells.setdefault((spec.family, spec.horizon, spec.distractors), []).append(spec)
    if workers <= 1:
        for cell in cells.values():
            for spec in cell:
                yield [run_episode(policy, spec, config, references, training)]
        return
    root = str(references.root) if references.root is not None else None
    with ProcessPoolExecutor(max_workers=workers, mp_context=get_context("spawn")) as pool:
        futures = [pool.submit(_run_many, policy, cell[k:k + 5], config, root, training)
                   for cell in cells.values() for k in range(0, len(cell), 5)]
        for future in as_completed(futures):
            yield future.result()
