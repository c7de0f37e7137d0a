"""Per-family calibration of the DART noise: the largest level the expert survives.

The perturbed demonstrations inject Gaussian noise on the executed joint targets; too
little teaches no feedback (none: the nominal-only clone falls in every episode,
``benchmarks/results/clone_feedback.md``; a prototype clone taught with 0.02 rad walked
15 of 30 times), too much and the expert itself falls. For each family this runs the
expert on a few solved plans at several noise levels and keeps the largest level at
which it recovers (stays up and ends near the plan, ``wolfvla.sim.execute.recovered``)
in at least ``survival`` of the rollouts (about 70%).

    .venv/bin/wolfvla calibrate-noise --plans 3 --rollouts 10
"""

from __future__ import annotations

from dataclasses import dataclass

from tqdm import tqdm

from wolfvla.ocp import synthesize
from wolfvla.scene.mjcf import build_robot
from wolfvla.scene.tasks import sample_task
from wolfvla.sim.execute import ExecutionConfig, execute, recovered

LEVELS = (0.01, 0.02, 0.03, 0.04, 0.05, 0.06, 0.08)


@dataclass
class Calibration:
    family: str
    levels: tuple[float, ...]
    survival: list[float]
    chosen: float

    def to_dict(self) -> dict:
        return {"family": self.family, "levels": list(self.levels),
                "survival": [round(s, 3) for s in self.survival], "chosen": self.chosen}


def calibrate_family(family: str, plans: int = 3, rollouts: int = 10, levels=LEVELS,
                     survival: float = 0.7, seed: int = 1000, horizon: str | None = "S") -> Calibration:
    solved = []
    for k in range(plans * 3):  # some samples may be rejected by the OCP checks
        task = sample_task(family, seed + k, horizon=horizon, distractors=0)
        traj = synthesize(task.skill(), seed=seed + k)
        if traj.accepted:
            solved.append((traj, build_robot(task.scene)))
        if len(solved) == plans:
            break
    rates = []
    bar = tqdm(total=len(levels) * len(solved) * rollouts, desc=f"calibrating {family}", leave=False)
    for sigma in levels:
        alive = 0
        for p, (traj, robot) in enumerate(solved):
            for r in range(rollouts):
                report = execute(traj, robot, ExecutionConfig(target_noise=sigma, noise_seed=10_000 * p + r)).report
                alive += recovered(report)
                bar.update()
        rates.append(alive / (len(solved) * rollouts))
    bar.close()
    ok = [s for s, rate in zip(levels, rates) if rate >= survival]
    return Calibration(family, tuple(levels), rates, max(ok) if ok else min(levels))


def noise_table(calibrations: list[Calibration]) -> str:
    header = "| family | " + " | ".join(f"{s:.2f} rad" for s in calibrations[0].levels) + " | chosen |"
    rule = "|---" * (len(calibrations[0].levels) + 2) + "|"
    rows = [f"| {c.family} | " + " | ".join(f"{100 * r:.0f}%" for r in c.survival) + f" | {c.chosen:.2f} |"
            for c in calibrations]
    return "\n".join([header, rule, *rows])


