"""Command line: ``wolfvla <subcommand>``. Bad input exits with status 2."""

from __future__ import annotations

import argparse
import json
import sys

from wolfvla.config import PRESETS


class UsageError(Exception):
    """Bad input from the user: reported in one line, exit status 2."""


def _cmd_run(args) -> int:
    from wolfvla.config import get_preset
    from wolfvla.pipeline import run_main_job

    report = run_main_job(get_preset(args.preset))
    print(json.dumps(report, indent=2))
    ok = (not report["stand"]["fell"] and all(r["accepted"] for r in report["solve"].values())
          and all(r["accepted"] for r in report["execute"].values()))
    return 0 if ok else 1


def _cmd_execute(args) -> int:
    from pathlib import Path

    import numpy as np

    from wolfvla.scene.spec import SceneSpec
    from wolfvla.sim.execute import ExecutionConfig, execute, scene_robot
    from wolfvla.sim.video import write_gif, write_mp4
    from wolfvla.trajectory import Trajectory

    try:
        traj = Trajectory.load(args.trajectory)
        scene = SceneSpec.load(args.scene) if args.scene else None
        robot, scene = scene_robot(traj, scene)
        config = ExecutionConfig(mode=args.mode, render=args.render, chase=args.render,
                                 target_noise=args.noise, noise_seed=args.seed)
    except (FileNotFoundError, ValueError) as exc:
        raise UsageError(str(exc)) from None
    if not traj.accepted and not args.force:
        raise UsageError(f"{args.trajectory} was rejected by its checks ({traj.report.get('failures')}); "
                         "--force executes it anyway")
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise UsageError(f"--out {out} exists and is not a folder")
    episode = execute(traj, robot, config)
    out.mkdir(parents=True, exist_ok=True)
    scene.save(out / "scene.json")
    tmp = out / "episode.part.npz"
    np.savez_compressed(tmp, t=episode.t, state=episode.state, action=episode.action,
                        executed_targets=episode.executed_targets, base_error=episode.base_error)
    tmp.replace(out / "episode.npz")
    if episode.images is not None:
        fps = 1.0 / traj.dt
        episode.report["ego_video"] = str(write_mp4(list(episode.images), out / "ego.mp4", fps))
        episode.report["chase_video"] = str(write_mp4(list(episode.chase), out / "chase.mp4", fps))
        episode.report["chase_gif"] = str(write_gif(list(episode.chase[::2]), out / "chase.gif", fps / 2))
    (out / "report.json").write_text(json.dumps(episode.report, indent=1))
    print(json.dumps(episode.report))
    return 0 if episode.report["accepted"] else 1


def _cmd_preview(args) -> int:
    from pathlib import Path

    from wolfvla.trajectory import Trajectory
    from wolfvla.viz.meshcat_view import animate, open_viewer, show_terrain, static_html

    try:
        traj = Trajectory.load(args.trajectory)
    except FileNotFoundError as exc:
        raise UsageError(str(exc)) from None
    viz = open_viewer()
    show_terrain(viz, traj.terrain)
    animate(viz, traj.q, traj.dt)
    if args.html:
        Path(args.html).write_text(static_html(viz))
        print(f"wrote {args.html}")
        return 0
    print(f"meshcat: {viz.viewer.url()}  (press the play button; Ctrl-C to quit)")
    import time

    try:
        while True:
            time.sleep(1.0)
    except KeyboardInterrupt:
        return 0


def _cmd_robot(args) -> int:
    from wolfvla.robot import RobotModel

    robot = RobotModel.load()
    pm = robot.pin_model
    print(json.dumps({
        "nq": pm.nq, "nv": pm.nv,
        "mass_kg": round(float(sum(i.mass for i in pm.inertias)), 3),
        "actuated_joints": list(robot.actuated_joints),
        "standing_base_height_m": round(float(robot.standing_q[2]), 4),
    }, indent=2))
    return 0


SOLVE_REPORT_KEYS = (
    "family", "converged", "iterations", "solve_s", "motion_s", "max_joint_limit_ratio",
    "max_velocity_ratio", "max_torque_ratio", "friction_cone_ok", "max_cop_ratio",
    "min_mid_swing_clearance_m", "final_target_error_m", "accepted", "failures",
)


def _parse_params(pairs: list[str]) -> dict[str, str]:
    params = {}
    for pair in pairs:
        name, sep, value = pair.partition("=")
        if not sep or not name:
            raise UsageError(f"--param wants NAME=VALUE, got {pair!r}")
        params[name] = value
    return params


def _cmd_solve(args) -> int:
    from pathlib import Path

    from wolfvla.ocp import make_skill, synthesize

    out = Path(args.out)
    if out.suffix != ".npz":
        raise UsageError(f"--out must end in .npz, got {out}")
    try:
        skill = make_skill(args.family, **_parse_params(args.param))
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    traj = synthesize(skill, seed=args.seed)
    traj.save(out)
    report = {k: traj.report[k] for k in SOLVE_REPORT_KEYS}
    report["params"] = traj.params
    report["out"] = str(out)
    print(json.dumps(report))
    return 0 if traj.accepted else 1


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="wolfvla",
        description="Whole-body humanoid locomotion learned from optimal control (WOLF-VLA).",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    run = sub.add_parser("run", help="run the main job (every pipeline stage) on a preset")
    run.add_argument("--preset", default="tiny", choices=sorted(PRESETS))
    run.set_defaults(func=_cmd_run)
    robot = sub.add_parser("robot", help="print the robot model's summary")
    robot.set_defaults(func=_cmd_robot)
    from wolfvla.ocp.skills import SKILLS

    solve = sub.add_parser("solve", help="solve one motion (OCP) and save it as a trajectory",
                           description="Solve a task family's OCP; prints the feasibility report as JSON. "
                                       "Exit status 0 accepted, 1 rejected, 2 bad input.")
    solve.add_argument("family", metavar="FAMILY", help=f"one of: {', '.join(SKILLS)}")
    solve.add_argument("--param", action="append", default=[], metavar="NAME=VALUE",
                       help="a skill parameter, e.g. distance=1.5 (repeatable)")
    solve.add_argument("--seed", type=int, default=0)
    solve.add_argument("--out", required=True, metavar="PATH.npz")
    solve.set_defaults(func=_cmd_solve)
    execute = sub.add_parser("execute", help="execute a trajectory in MuJoCo physics and record it",
                             description="Exit status 0 accepted, 1 fell or off the plan, 2 bad input.")
    execute.add_argument("trajectory", metavar="TRAJ.npz")
    execute.add_argument("--scene", metavar="SPEC.json", help="scene spec (default: one that fits the motion)")
    execute.add_argument("--render", action="store_true", help="record ego and third-person videos")
    execute.add_argument("--mode", default="expert", choices=["expert", "replay", "kinematic"])
    execute.add_argument("--noise", type=float, default=0.0, help="std [rad] of noise on executed targets")
    execute.add_argument("--seed", type=int, default=0, help="seed of the target noise")
    execute.add_argument("--force", action="store_true", help="execute a trajectory its checks rejected")
    execute.add_argument("--out", required=True, metavar="DIR")
    execute.set_defaults(func=_cmd_execute)
    preview = sub.add_parser("preview", help="show a trajectory in meshcat (or export it as HTML)")
    preview.add_argument("trajectory", metavar="TRAJ.npz")
    preview.add_argument("--html", metavar="OUT.html", help="write a self-contained HTML animation and exit")
    preview.set_defaults(func=_cmd_preview)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except UsageError as exc:
        print(f"wolfvla {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
