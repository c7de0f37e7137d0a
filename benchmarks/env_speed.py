"""Environment steps per second, with and without the ego camera, against a bare MuJoCo
stepping loop on the same model (15 physics steps of 2 ms per 30 ms control step),
measured in the same run.

    .venv/bin/python benchmarks/env_speed.py [--steps 300]
"""

from __future__ import annotations

import argparse
import time


import wolfvla  # noqa: F401
import mujoco  # noqa: E402

from wolfvla.benchmark.policies import ExpertPolicy  # noqa: E402
from wolfvla.benchmark.references import ReferenceCache  # noqa: E402
from wolfvla.env.wolfvla_env import WolfVLAEnv  # noqa: E402


def env_rate(render: bool, steps: int, references: ReferenceCache) -> tuple[float, WolfVLAEnv]:
    env = WolfVLAEnv(family="walk_forward", horizon="S", render_images=render, references=references,
                     time_limit_factor=10.0)
    observation, info = env.reset(seed=0)
    policy = ExpertPolicy()
    policy.reset(observation, info, env.reference)
    start = time.perf_counter()
    for _ in range(steps):
        observation, _, terminated, truncated, _ = env.step(policy.act(observation))
        if terminated or truncated:
            observation, info = env.reset(seed=0)
            policy.reset(observation, info, env.reference)
    return steps / (time.perf_counter() - start), env


def bare_rate(model: mujoco.MjModel, steps: int, substeps: int) -> float:
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    start = time.perf_counter()
    for _ in range(steps):
        mujoco.mj_step(model, data, nstep=substeps)
    return steps / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=300)
    args = parser.parse_args()
    references = ReferenceCache()
    with_images, env = env_rate(True, args.steps, references)
    without, _ = env_rate(False, args.steps, references)
    bare = bare_rate(env.world.model, args.steps, env.world.substeps)
    print(f"bare MuJoCo loop (15 x 2 ms)      {bare:8.1f} control steps/s")
    print(f"env + expert, no rendering        {without:8.1f} steps/s   ratio {without / bare:.2f}")
    print(f"env + expert, ego camera 224 px   {with_images:8.1f} steps/s   ratio {with_images / bare:.2f}")
    print(f"(real time is {1 / env.world.control_period_s:.1f} steps/s)")


if __name__ == "__main__":
    main()
