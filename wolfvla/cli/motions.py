"""Commands on the robot and single motions: ``robot``, ``solve``, ``execute``, ``preview``."""

from __future__ import annotations

import json

from wolfvla.cli.validators import UsageError, reported_as_usage, require_out_folder

SOLVE_REPORT_KEYS = (
    "family", "converged", "iterations", "solve_s", "motion_s", "max_joint_limit_ratio",
    "max_velocity_ratio", "max_torque_ratio", "friction_cone_ok", "max_cop_ratio",
    "min_mid_swing_clearance_m", "final_target_error_m", "accepted", "failures",
)


# -- robot ------------------------------------------------------------------------------------
def add_robot(sub) -> None:
    robot = sub.add_parser("robot", help="print the robot model's summary")
    robot.set_defaults(func=cmd_robot)


def cmd_robot(args) -> int:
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


# -- solve ------------------------------------------------------------------------------------
def add_solve(sub) -> None:
    from wolfvla.ocp.skills import SKILLS

    solve = sub.add_parser("solve", help="solve one motion (OCP) and save it as a trajectory",
                           description="Solve a task family's OCP; prints the feasibility report as JSON. "
                                       "Exit status 0 accepted, 1 rejected, 2 bad input.")
    solve.add_argument("family", metavar="FAMILY", help=f"one of: {', '.join(SKILLS)}")
    solve.add_argument("--param", action="append", default=[], metavar="NAME=VALUE",
                       help="a skill parameter, e.g. distance=1.5 (repeatable)")
    solve.add_argument("--seed", type=int, default=0)
    solve.add_argument("--out", required=True, metavar="PATH.npz")
    solve.set_defaults(func=cmd_solve)


def _parse_params(pairs: list[str]) -> dict[str, str]:
    params = {}
    for pair in pairs:
        name, sep, value = pair.partition("=")
        if not sep or not name:
            raise UsageError(f"--param wants NAME=VALUE, got {pair!r}")
        params[name] = value
    return params


def cmd_solve(args) -> int:
    from pathlib import Path

    from wolfvla.ocp import make_skill, synthesize

    out = Path(args.out)
    if out.suffix != ".npz":
        raise UsageError(f"--out must end in .npz, got {out}")
    with reported_as_usage():
        skill = make_skill(args.family, **_parse_params(args.param))
    traj = synthesize(skill, seed=args.seed)
    traj.save(out)
    report = {k: traj.report[k] for k in SOLVE_REPORT_KEYS}
    report["params"] = traj.params
    report["out"] = str(out)
    print(json.dumps(report))
    return 0 if traj.accepted else 1


# -- execute ----------------------------------------------------------------------------------
def add_execute(sub) -> None:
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
    execute.set_defaults(func=cmd_execute)


def cmd_execute(args) -> int:
    from wolfvla.scene.spec import SceneSpec
    from wolfvla.sim.episode_files import write_episode
    from wolfvla.sim.execute import ExecutionConfig, execute, scene_robot
    from wolfvla.trajectory import Trajectory

    with reported_as_usage(FileNotFoundError, ValueError):
        traj = Trajectory.load(args.trajectory)
        scene = SceneSpec.load(args.scene) if args.scene else None
        robot, scene = scene_robot(traj, scene)
        config = ExecutionConfig(mode=args.mode, render=args.render, chase=args.render,
                                 target_noise=args.noise, noise_seed=args.seed)
    if not traj.accepted and not args.force:
        raise UsageError(f"{args.trajectory} was rejected by its checks ({traj.report.get('failures')}); "
                         "--force executes it anyway")
    out = require_out_folder(args.out)
    episode = execute(traj, robot, config)
    write_episode(out, episode, scene, fps=1.0 / traj.dt)
    print(json.dumps(episode.report))
    return 0 if episode.report["accepted"] else 1


# -- preview ----------------------------------------------------------------------------------
def add_preview(sub) -> None:
    preview = sub.add_parser("preview", help="show a trajectory in meshcat (or export it as HTML)")
    preview.add_argument("trajectory", metavar="TRAJ.npz")
    preview.add_argument("--html", metavar="OUT.html", help="write a self-contained HTML animation and exit")
    preview.set_defaults(func=cmd_preview)


def cmd_preview(args) -> int:
    import time
    from pathlib import Path

    from wolfvla.trajectory import Trajectory
    from wolfvla.viz.meshcat_view import animate, open_viewer, show_terrain, static_html

    with reported_as_usage(FileNotFoundError, ValueError):
        traj = Trajectory.load(args.trajectory)
    viz = open_viewer()
    show_terrain(viz, traj.terrain)
    animate(viz, traj.q, traj.dt)
    if args.html:
        Path(args.html).write_text(static_html(viz))
        print(f"wrote {args.html}")
        return 0
    print(f"meshcat: {viz.viewer.url()}  (press the play button; Ctrl-C to quit)")
    try:
        while True:
            time.sleep(1.0)
    except KeyboardInterrupt:
        return 0
