"""The evaluation protocol: tasks x horizons {S, M, L} x {no distractors, distractors} x N
rollouts, seeded and reproducible; per-episode records, aggregates and paper tables.

    wolfvla evaluate --policy expert --preset tiny --out data/eval/expert
"""

from __future__ import annotations

import json
import time
from dataclasses import asdict, dataclass, replace
from pathlib import Path

import numpy as np
from tqdm import tqdm

from wolfvla.benchmark.metrics import rom
from wolfvla.benchmark.references import DEFAULT_DIR, ReferenceCache
from wolfvla.ocp.skills import SKILLS


@dataclass(frozen=True)
class BenchmarkConfig:
    """families x horizons x distractor settings x episodes rollouts.

    instruction: tagged (default), paraphrased (held-out paraphrases) or stripped (no
    spatial tags), the paper's language ablations.
    """

    families: tuple[str, ...] = tuple(SKILLS)
    horizons: tuple[str, ...] = ("S", "M", "L")
    distractors: tuple[bool, ...] = (False, True)
    episodes: int = 20
    seed: int = 0
    instruction: str = "tagged"
    time_limit_factor: float = 1.5

    def __post_init__(self):
        unknown = [f for f in self.families if f not in SKILLS]
        if unknown:
            raise ValueError(f"unknown task families {unknown}; families are {list(SKILLS)}")
        bad = [h for h in self.horizons if h not in ("S", "M", "L")]
        if bad or not self.horizons:
            raise ValueError(f"horizons must be among S, M, L; got {self.horizons}")
        if self.episodes < 1:
            raise ValueError("--episodes must be at least 1")


BENCHMARK_PRESETS = {
    "tiny": BenchmarkConfig(horizons=("S",), episodes=1),
    "paper": BenchmarkConfig(),
}


def get_benchmark(name: str, **overrides) -> BenchmarkConfig:
    if name not in BENCHMARK_PRESETS:
        raise ValueError(f"unknown benchmark preset {name!r}; choose one of {', '.join(BENCHMARK_PRESETS)}")
    config = BENCHMARK_PRESETS[name]
    return replace(config, **{k: v for k, v in overrides.items() if v is not None})


@dataclass(frozen=True)
class EpisodeSpec:
    family: str
    horizon: str
    distractors: bool
    index: int
    seed: int


def episode_specs(config: BenchmarkConfig) -> list[EpisodeSpec]:
    specs = []
    for f, family in enumerate(config.families):
        for h, horizon in enumerate(config.horizons):
            for d, distractors in enumerate(config.distractors):
                for i in range(config.episodes):
                    seed = config.seed + 1_000_000 * (f + 1) + 10_000 * h + 1_000 * d + i
                    specs.append(EpisodeSpec(family, horizon, distractors, i, seed))
    return specs


def run_episode(policy, spec: EpisodeSpec, config: BenchmarkConfig, references: ReferenceCache) -> dict:
    from wolfvla.env.wolfvla_env import WolfVLAEnv

    env = WolfVLAEnv(family=spec.family, horizon=spec.horizon, distractors=spec.distractors,
                     instruction_mode=config.instruction, render_images=policy.needs_images,
                     time_limit_factor=config.time_limit_factor, references=references)
    start = time.perf_counter()
    observation, info = env.reset(seed=spec.seed)
    policy.reset(observation, info, env.reference)
    qs = [observation["state"][:32]]
    terminated = truncated = False
    while not (terminated or truncated):
        observation, _, terminated, truncated, info = env.step(policy.act(observation))
        qs.append(observation["state"][:32])
    robot = env.world.robot
    record = {
        "policy": policy.name, "family": spec.family, "horizon": spec.horizon, "distractors": spec.distractors,
        "episode": spec.index, "seed": spec.seed, "task_seed": info["task_seed"],
        "success": bool(info["is_success"]), "soft_success": info["soft_success"], "fell": bool(info["fell"]),
        "steps": info["steps"], "reference_steps": env.reference.knots, "reference_id": info["reference_id"],
        "n_distractors": info["distractors"], "instruction": env.instruction,
        "rom": rom(np.array(qs), robot), "rom_reference": rom(env.reference.q, robot),
        "wall_s": round(time.perf_counter() - start, 3),
    }
    env.close()
    return record


def evaluate(policy, config: BenchmarkConfig, out: Path | str, references_dir: Path | str | None = DEFAULT_DIR,
             progress: bool = True) -> dict:
    """Run the protocol; write episodes.jsonl, aggregate.csv and the tables into ``out``."""
    from wolfvla.benchmark.results import aggregate, write_results

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    references = ReferenceCache(references_dir)
    specs = episode_specs(config)
    records = []
    tmp = out / "episodes.jsonl.part"
    with tmp.open("w") as stream:
        for spec in tqdm(specs, desc=f"evaluating {policy.name}", unit="episode", disable=not progress):
            record = run_episode(policy, spec, config, references)
            stream.write(json.dumps(record) + "\n")
            stream.flush()
            records.append(record)
    tmp.replace(out / "episodes.jsonl")
    table = aggregate(records)
    write_results(records, table, out, policy.name, asdict(config))
    return {"policy": policy.name, "episodes": len(records),
            "success": round(100.0 * float(np.mean([r["success"] for r in records])), 1),
            "fell": round(100.0 * float(np.mean([r["fell"] for r in records])), 1), "out": str(out)}
