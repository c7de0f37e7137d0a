"""Commands that make and check datasets: ``generate``, ``validate``, ``calibrate-noise``."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from wolfvla.cli.validators import UsageError, at_least_one, reported_as_usage
from wolfvla.config import PRESETS


# -- generate ---------------------------------------------------------------------------------
def add_generate(sub) -> None:
    generate = sub.add_parser("generate", help="generate a WOLF-VLA dataset (LeRobot v3.0)",
                              description="Sample tasks from the training split, solve, execute and render, "
                                          "instruct, write. Exit 2 on bad input, nothing written.")
    generate.add_argument("--preset", default="tiny", choices=sorted(PRESETS))
    generate.add_argument("--families", nargs="+", metavar="FAMILY")
    generate.add_argument("--episodes", type=int, help="total episodes wanted (sets plans per family)")
    generate.add_argument("--seed", type=int)
    generate.add_argument("--dart-per-plan", type=int, metavar="N",
                          help="DART rollouts per plan besides the nominal one (the preset's otherwise); the "
                               "first ones are those of a smaller N, so a larger N grows the same plans' data "
                               "(DAgger's 'more of the same' comparison)")
    generate.add_argument("--workers", type=int, default=1)
    generate.add_argument("--backend", default="process", choices=["process", "ray"])
    generate.add_argument("--address", help="Ray cluster address (with --backend ray)")
    generate.add_argument("--resume", action="store_true", help="continue a killed run")
    generate.add_argument("--keep-staging", action="store_true", help="keep the staged episodes after writing")
    generate.add_argument("--out", required=True, metavar="DIR")
    generate.set_defaults(func=cmd_generate)


def cmd_generate(args) -> int:
    from wolfvla.config import get_preset
    from wolfvla.dataset.writer import STATISTICS
    from wolfvla.generate import OutputExists, check_backend, check_output, generate, with_overrides

    with reported_as_usage(OutputExists, ValueError):
        config = with_overrides(get_preset(args.preset).dataset, args.families, args.episodes, args.seed,
                                args.dart_per_plan)
        at_least_one("--workers", args.workers)
        check_backend(args.backend)
        check_output(Path(args.out), config, args.resume)  # every check before any work
    try:
        summary = generate(config, Path(args.out), workers=args.workers, backend=args.backend,
                           address=args.address, resume=args.resume, keep_staging=args.keep_staging)
    except FileExistsError as exc:  # --out appeared while generating: kept, and so is the staging area
        raise UsageError(f"{exc}; move it away and rerun with --resume") from None
    print((Path(args.out) / STATISTICS).read_text(), file=sys.stderr)
    print(json.dumps(summary))
    return 0 if summary["episodes"] > 0 else 1


# -- validate ---------------------------------------------------------------------------------
def add_validate(sub) -> None:
    validate = sub.add_parser("validate", help="check a dataset (exit 1 with the problems when invalid)")
    validate.add_argument("dataset", metavar="DIR")
    validate.add_argument("--no-videos", action="store_true", help="skip decoding the videos")
    validate.set_defaults(func=cmd_validate)


def cmd_validate(args) -> int:
    from wolfvla.dataset.validate import validate

    problems = validate(args.dataset, decode_videos=not args.no_videos)
    print(json.dumps({"dataset": args.dataset, "valid": not problems, "problems": problems}, indent=1))
    return 0 if not problems else 1


# -- calibrate-noise --------------------------------------------------------------------------
def add_calibrate_noise(sub) -> None:
    calibrate = sub.add_parser("calibrate-noise", help="calibrate the DART noise level of each family")
    calibrate.add_argument("--families", nargs="*", default=[])
    calibrate.add_argument("--plans", type=int, default=3)
    calibrate.add_argument("--rollouts", type=int, default=10)
    calibrate.set_defaults(func=cmd_calibrate_noise)


def cmd_calibrate_noise(args) -> int:
    from wolfvla.ocp.skills import SKILLS

    unknown = [f for f in args.families if f not in SKILLS]
    if unknown:
        raise UsageError(f"unknown task famil{'y' if len(unknown) == 1 else 'ies'} {unknown}; "
                         f"families are {list(SKILLS)}")
    at_least_one("--plans", args.plans, say_value=True)
    at_least_one("--rollouts", args.rollouts, say_value=True)
    from wolfvla.generate.calibrate import calibrate_family, noise_table

    results = [calibrate_family(f, plans=args.plans, rollouts=args.rollouts) for f in args.families or SKILLS]
    print(noise_table(results), file=sys.stderr)
    print(json.dumps({r.family: r.to_dict() for r in results}))
    return 0
