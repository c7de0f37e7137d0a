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
    return 0 if not report["stand"]["fell"] else 1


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
