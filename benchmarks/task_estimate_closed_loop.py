"""How far a ``vl_path="task"`` checkpoint's goal estimate is off on the `small` protocol's
evaluation episodes, closed loop: the estimate the policy itself computes from its
observation, against the goal its instruction states (``processor_clone.Goal``), beside the
episode's outcome from the exam's records. It says whether a family's failures are the
estimator's (a wrong goal) or the head's (the right goal, not reached).

    .venv/bin/python benchmarks/task_estimate_closed_loop.py --policy RUN/train \\
        --records RUN/episodes.jsonl [--family walk_around] [--follow KEY ...] [--page NAME]

Every episode of the family is reset as the exam resets it and acted on once (the first
estimate); each ``--follow`` key is run to its end and its estimate read at every refresh
(the image changes as the robot moves, so the estimate may drift). A polar or world
estimator says where the goal is in the start frame: that is compared. Writes
``benchmarks/results/PAGE.md`` (default ``task_estimate_<family>``).
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

from results_file import Results


def episodes(family: str):
    from wolfvla.benchmark.protocol import episode_specs, get_benchmark

    config = get_benchmark("small", families=(family,))
    return config, episode_specs(config)


def estimates_of(policy, env, spec, whole: bool) -> tuple[list, object]:
    """The start-frame goals [(x, y)] the policy's estimator gave (first step, or every call
    to the end) and the instruction's goal."""
    from wolfvla.policy.clone.processor_clone import Goal
    from wolfvla.policy.vla.fast_head import cartesian_goal

    observation, _ = env.reset(seed=spec.scene_seed, options={"task_seed": spec.task_seed})
    policy.reset(observation)
    model = policy._loaded[0]
    if getattr(model, "task", None) is None or model.task.frame == "base":
        raise SystemExit(f"{policy.path}: not a vl_path='task' checkpoint with a polar or world estimator")
    outputs = []
    hook = model.task.net.register_forward_hook(lambda module, inputs, output: outputs.append(output.detach()))
    try:
        done = False
        while not done:
            observation, _, terminated, truncated, _ = env.step(policy.act(observation))
            done = terminated or truncated or not whole
    finally:
        hook.remove()
    goal = Goal.from_instruction(env.instruction)
    polar = model.task.frame == "polar"
    points = [(cartesian_goal(o) if polar else o)[0, :2].tolist() for o in outputs]
    return points, goal


def main() -> None:
    import numpy as np

    from wolfvla.benchmark.lerobot_policy import LeRobotCheckpointPolicy
    from wolfvla.benchmark.protocol import episode_env

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--policy", type=Path, required=True, help="a WOLF-VLA checkpoint (run/train)")
    parser.add_argument("--records", type=Path, required=True, help="the exam's episodes.jsonl of that checkpoint")
    parser.add_argument("--family", default="walk_around")
    parser.add_argument("--follow", nargs="*", default=[], help="episode keys run to the end")
    parser.add_argument("--page", default=None)
    args = parser.parse_args()
    records = {r["key"]: r for r in map(json.loads, args.records.read_text().splitlines())}
    config, specs = episodes(args.family)
    missing = [s.key for s in specs if s.key not in records]
    if missing:
        parser.error(f"{args.records} lacks {len(missing)} of the family's episodes (first: {missing[0]})")
    policy = LeRobotCheckpointPolicy(args.policy)

    out = Results(args.page or f"task_estimate_{args.family}",
                  f"The task estimate closed loop: {args.family}", timed=False)
    out.line(f"{args.policy}, the small protocol's {len(specs)} {args.family} episodes; the goal in the start "
             "frame (m) as the instruction states it and as the policy's first estimate, the miss, and the exam's outcome")
    out.line()
    out.line("| episode | goal x, y | estimate x, y | miss (m) | success | end distance (m) |")
    out.line("|---|---|---|---:|---|---:|")
    misses = {True: [], False: []}
    for spec in specs:
        env = episode_env(policy, spec, config)
        (first, *_), goal = estimates_of(policy, env, spec, whole=False)
        env.close()
        miss = math.hypot(first[0] - goal.x, first[1] - goal.y)
        record = records[spec.key]
        misses[bool(record["success"])].append(miss)
        out.line(f"| {spec.key} | {goal.x:.2f}, {goal.y:.2f} | {first[0]:.2f}, {first[1]:.2f} | {miss:.3f} | "
                 f"{record['success']} | {record['end'].get('goal_distance_m', float('nan')):.3f} |")
    out.line()
    for outcome, values in misses.items():
        if values:
            out.line(f"{'succeeded' if outcome else 'failed'}: {len(values)} episodes, miss median "
                     f"{np.median(values):.3f} m, mean {np.mean(values):.3f} m, max {np.max(values):.3f} m")
    for key in args.follow:
        spec = next((s for s in specs if s.key == key), None)
        if spec is None:
            parser.error(f"--follow {key}: not one of the family's episodes")
        env = episode_env(policy, spec, config)
        points, goal = estimates_of(policy, env, spec, whole=True)
        steps = env.steps
        env.close()
        miss = np.hypot(*(np.array(points) - [goal.x, goal.y]).T)
        out.line(f"followed {key} ({steps} steps, {len(points)} estimates): miss first {miss[0]:.3f}, median "
                 f"{np.median(miss):.3f}, last {miss[-1]:.3f}, max {miss.max():.3f} m")
    out.write()


if __name__ == "__main__":
    main()
