"""What a dataset holds and how it is made (``DatasetConfig``), and the DART noise each
family's perturbed rollouts get unless a config says otherwise."""

from __future__ import annotations

from dataclasses import dataclass, field, replace

from wolfvla.ocp.skills import SKILLS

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


def with_overrides(config: DatasetConfig, families=None, episodes: int | None = None,
                   seed: int | None = None, dart_per_plan: int | None = None) -> DatasetConfig:
    """The preset's config with the CLI's --families / --episodes / --seed / --dart-per-plan
    applied (--episodes last: it counts each plan's rollouts)."""
    changes = {}
    if dart_per_plan is not None:
        if dart_per_plan < 0:
            raise ValueError("--dart-per-plan must be at least 0")
        changes["perturbed_per_plan"] = dart_per_plan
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
