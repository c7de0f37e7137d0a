"""Seconds of motion solved per CPU-second, per task family, against Crocoddyl's own
biped walking problem (Talos legs, ``crocoddyl.utils.biped``) measured in the same run.

For each family at its default parameters: a cold solve (kinematic guess) and a solve
of a neighbouring task (parameters moved by a few per cent, same knots) warm-started
from the first solution, the lever a dataset of thousands of similar motions can use.

    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/ocp_speed.py [--families walk_forward turn]

Writes the table to ``benchmarks/results/ocp_speed.md`` (the README cites it).
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")

import wolfvla  # noqa: E402,F401
from results_file import Results  # noqa: E402
from wolfvla.ocp import SKILLS, make_skill, synthesize  # noqa: E402

NEIGHBOURS = {  # a nearby task with the same number of knots
    "walk_forward": {"distance": 0.97},
    "side_walk": {"distance": 0.58},
    "stairs_up": {"distance": 0.62},
    "stairs_up_down": {"distance": 0.62},
    "turn": {"angle": 3.05},
    "squat": {"height": 0.88},
    "walk_around": {"x": 1.03, "y": 0.97},
}


def reference_talos_legs() -> float:
    """Motion seconds per CPU-second of Crocoddyl's bipedal_walk example (one gait phase
    of 2 steps, 35 + 10 knots each, 30 ms), solved like the example does."""
    import crocoddyl
    import example_robot_data
    import numpy as np
    from crocoddyl.utils.biped import SimpleBipedGaitProblem

    talos = example_robot_data.load("talos_legs")
    model = talos.model
    model.effortLimit = model.effortLimit * 0.5
    q0 = model.referenceConfigurations["half_sitting"].copy()
    x0 = np.concatenate([q0, np.zeros(model.nv)])
    gait = SimpleBipedGaitProblem(model, "right_sole_link", "left_sole_link")
    motion = cpu = 0.0
    for _ in range(4):  # the example's four gait phases
        problem = gait.createWalkingProblem(x0, 0.6, 0.1, 0.03, 35, 10)
        solver = crocoddyl.SolverBoxFDDP(problem)
        solver.th_stop = 1e-7
        start = time.process_time()
        xs = [x0] * (problem.T + 1)
        us = problem.quasiStatic([x0] * problem.T)
        solver.solve(xs, us, 100, False, 0.1)
        cpu += time.process_time() - start
        motion += sum(getattr(m, "dt", 0.0) for m in problem.runningModels)
        x0 = solver.xs[-1]
    return motion / cpu


def timed(skill, **kwargs):
    start = time.process_time()
    traj = synthesize(skill, **kwargs)
    return traj, time.process_time() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--families", nargs="*", default=list(SKILLS))
    args = parser.parse_args()
    out = Results("ocp_speed", "Seconds of motion solved per CPU-second, against Crocoddyl's Talos-legs walk")
    reference = reference_talos_legs()
    out.line(f"reference: Crocoddyl biped walk, Talos legs: {reference:.2f} s of motion per CPU-second")
    out.line()
    out.line(f"{'family':16s} {'motion s':>8s} {'cold it':>7s} {'cold s/cpu-s':>12s} {'vs ref':>6s} "
             f"{'warm it':>7s} {'warm s/cpu-s':>12s} {'vs ref':>6s} accepted")
    for family in args.families:
        cold, cold_cpu = timed(make_skill(family))
        warm, warm_cpu = timed(make_skill(family, **NEIGHBOURS[family]), warm_start=cold)
        r_cold = cold.duration_s / cold_cpu
        r_warm = warm.duration_s / warm_cpu
        out.line(f"{family:16s} {cold.duration_s:8.2f} {cold.solver['iterations']:7d} {r_cold:12.2f} "
                 f"{r_cold / reference:6.2f} {warm.solver['iterations']:7d} {r_warm:12.2f} {r_warm / reference:6.2f} "
                 f"{cold.accepted}/{warm.accepted}{'' if warm.report['warm_started'] else ' (warm start not used)'}")
    out.write()


if __name__ == "__main__":
    main()
