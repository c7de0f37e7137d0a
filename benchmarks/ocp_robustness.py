"""Cold solves of sampled training tasks under the default OCP and under other cost
weights or other OCP settings, side by side: accepted, Box-FDDP iterations, motion per
CPU-second, and whether the expert then executes the motion in physics without falling.

    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/ocp_robustness.py \\
        --weights '{"joint_limits": 1e5, "wrench_cone": 1e3}' --tasks 3 [--families stairs_up turn]
    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/ocp_robustness.py --config '{"stance_bias": 0.0}' \\
        --name ocp_robustness_stance_bias --tasks 1 --families walk_forward side_walk

Ratios are measured in the same process, so the comparison holds on a noisy machine.
Writes ``benchmarks/results/<--name>.md``.
"""

from __future__ import annotations

import argparse
import json
import os
import time
from dataclasses import replace

os.environ.setdefault("OMP_NUM_THREADS", "1")

import wolfvla  # noqa: E402,F401
from results_file import Results  # noqa: E402
from wolfvla.ocp import SKILLS, make_skill, synthesize  # noqa: E402
from wolfvla.ocp.builder import OCPConfig, ProblemBuilder  # noqa: E402
from wolfvla.robot.model import RobotModel  # noqa: E402
from wolfvla.scene.mjcf import build_robot  # noqa: E402
from wolfvla.scene.tasks import sample_task  # noqa: E402
from wolfvla.sim.execute import ExecutionConfig, execute  # noqa: E402


def solve_and_execute(task, builder) -> str:
    start = time.process_time()
    traj = synthesize(task.skill(), builder=builder)
    rate = traj.duration_s / (time.process_time() - start)
    text = f"it {traj.solver['iterations']:3d}  {rate:4.2f} s/cpu-s  accepted {traj.accepted!s:5s}"
    if traj.accepted:
        report = execute(traj, build_robot(task.scene), ExecutionConfig(render=False)).report
        text += f"  fell {report['fell']!s:5s} base err {100 * report['max_base_error_m']:.1f} cm"
    return text


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--weights", default="{}", help="JSON dict of cost weights to compare")
    parser.add_argument("--config", default="{}", help="JSON dict of OCPConfig fields to compare")
    parser.add_argument("--name", default="ocp_robustness", help="the results file's name")
    parser.add_argument("--tasks", type=int, default=3, help="sampled tasks per family (horizons S, M, L in turn)")
    parser.add_argument("--families", nargs="*", default=list(SKILLS))
    args = parser.parse_args()
    weights, config = json.loads(args.weights), json.loads(args.config)
    if not (weights or config):
        parser.error("give --weights or --config: what to compare the default OCP with")
    out = Results(args.name, f"The default OCP against weights {weights} and settings {config}, cold solves")
    robot = RobotModel.load()
    builders = {"default": ProblemBuilder(robot),
                "other": ProblemBuilder(robot, weights=weights, config=replace(OCPConfig(), **config))}
    synthesize(make_skill("squat"), builder=builders["default"])  # warm-up: first-call costs out of the timings
    for family in args.families:
        for i in range(args.tasks):
            horizon = "SML"[i % 3]
            task = sample_task(family, 1000 + i, "train", horizon=horizon)
            for name, builder in builders.items():
                out.line(f"{family:15s} {i} {horizon} {name:8s} {solve_and_execute(task, builder)}")
    out.write()


if __name__ == "__main__":
    main()
