"""Command line: ``wolfvla <subcommand>``. Bad input exits with status 2.

One module per group of commands, each holding its commands' parsers beside their
handlers: ``motions`` (robot, solve, execute, preview), ``data`` (generate, validate,
calibrate-noise), ``training`` (train), ``evaluation`` (evaluate, select-checkpoint)
and ``studies`` (run, ablate, robustness, paper, dagger, dagger-labels,
dagger-coverage); ``validators`` holds the
checks they share.
"""

from __future__ import annotations

import argparse
import sys

from wolfvla.cli import data, evaluation, motions, studies, training
from wolfvla.cli.validators import UsageError

# in the order ``wolfvla --help`` lists them
COMMANDS = (studies.add_run, motions.add_robot, motions.add_solve, motions.add_execute, data.add_generate,
            data.add_validate, data.add_calibrate_noise, evaluation.add_evaluate, training.add_train,
            studies.add_ablate, studies.add_robustness, studies.add_paper, evaluation.add_select_checkpoint,
            motions.add_preview, studies.add_dagger, studies.add_dagger_labels,
            studies.add_dagger_coverage)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="wolfvla",
        description="Whole-body humanoid locomotion learned from optimal control (WOLF-VLA).",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for add in COMMANDS:
        add(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except UsageError as exc:
        print(f"wolfvla {args.command}: error: {exc}", file=sys.stderr)
        return 2


__all__ = ["UsageError", "build_parser", "main"]
