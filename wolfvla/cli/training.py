"""``wolfvla train``: WOLF-VLA, the clone baseline, or a LeRobot baseline on a dataset."""

from __future__ import annotations

import json
import sys

from wolfvla.cli.validators import (UsageError, at_least_one, parse_settings, positive, reported_as_usage,
                                    require_dataset, require_writable_out)
from wolfvla.config import PRESETS


def add_train(sub) -> None:
    from wolfvla.policy.lerobot_baselines import PRETRAINED, SCRATCH

    train = sub.add_parser("train", help="train a policy on a dataset (LeRobot checkpoint layout)",
                           description="WOLF-VLA by the paper's recipe from the encoders' feature cache, or the "
                                       "clone baseline. Checkpoints under OUT/checkpoints/<step>/pretrained_model.")
    train.add_argument("--policy", default="wolfvla", choices=["wolfvla", "clone", *SCRATCH, *PRETRAINED],
                       help="act, diffusion: LeRobot's own, from scratch; pi05, smolvla, groot: from --pretrained")
    train.add_argument("--pretrained", metavar="DIR", help="local weights of pi05, smolvla or groot (nothing is "
                                                           "downloaded)")
    train.add_argument("--budget-minutes", type=float, help="act, diffusion: the steps that fill this training "
                                                            "wall-clock, timed by a short calibration run")
    train.add_argument("--preset", default="tiny", choices=sorted(PRESETS), help="sets the training steps")
    train.add_argument("--dataset", required=True, metavar="DIR")
    train.add_argument("--out", required=True, metavar="DIR")
    train.add_argument("--resume", action="store_true", help="continue a killed run from its last checkpoint")
    train.add_argument("--set", nargs="*", metavar="KEY=VALUE",
                       help="policy settings, e.g. head=flow num_inference_steps=10 numeric_tags=true")
    train.add_argument("--steps", type=int, help="optimiser steps (default: the preset's)")
    train.add_argument("--save-every", type=int, help="checkpoint period in steps (default: the preset's)")
    train.add_argument("--batch-size", type=int, help="default: 256 for wolfvla (32 with expert=dit), the preset's "
                                                      "for the baselines")
    train.add_argument("--seed", type=int, default=0)
    train.add_argument("--nominal-only", action="store_true", help="train on the nominal rollouts only (no DART)")
    train.add_argument("--plans-per-family", type=int, help="train on this many plans per family (data scaling)")
    train.add_argument("--image", choices=["on", "off"], default="on", help="off: no camera input (w/o vision)")
    train.add_argument("--state", choices=["full", "proprio"], default="full",
                       help="proprio: the policy observes no world position or heading")
    train.add_argument("--instruction", choices=["tagged", "stripped", "empty"], default="tagged",
                       help="stripped: no spatial tags (w/o spatial info); empty: no language (w/o language)")
    train.add_argument("--cache", metavar="DIR", help="feature cache folder (default data/cache/vla_features)")
    train.set_defaults(func=cmd_train)


def cmd_train(args) -> int:
    from wolfvla.config import get_preset

    preset = get_preset(args.preset)
    dataset = require_dataset(args.dataset)
    out = require_writable_out(args.out)
    for flag, count in (("--steps", args.steps), ("--save-every", args.save_every), ("--batch-size", args.batch_size),
                        ("--plans-per-family", args.plans_per_family)):
        at_least_one(flag, count, say_value=True)
    overrides = parse_settings(args.set or [])
    if args.policy in ("wolfvla", "clone") and (args.pretrained or args.budget_minutes is not None):
        raise UsageError(f"--pretrained and --budget-minutes apply to the LeRobot baselines, not to {args.policy}")
    if args.policy == "clone":
        return _train_clone(args, preset, dataset, out, overrides)
    if args.policy != "wolfvla":
        return _train_baseline(args, preset, dataset, out, overrides)
    from wolfvla.policy.vla.train import train_vla

    with reported_as_usage(ValueError, FileExistsError):
        settings, overrides = preset.vla.training(
            steps=args.steps, save_every=args.save_every, overrides=overrides, seed=args.seed,
            nominal_only=args.nominal_only, plans_per_family=args.plans_per_family, image=args.image == "on",
            state=args.state, instruction=args.instruction, batch_size=args.batch_size)
        checkpoint = train_vla(dataset, out, settings, overrides, resume=args.resume, cache_dir=args.cache)
    print(json.dumps({"checkpoint": str(checkpoint)}))
    return 0


def refuse_flags(flags: list[tuple[str, object]], why: str) -> None:
    """UsageError naming every (flag, given) that was given, with ``why`` they do not apply."""
    given = [flag for flag, value in flags if value]
    if given:
        raise UsageError(f"{', '.join(given)}: {why}")


def _train_clone(args, preset, dataset, out, overrides: dict) -> int:
    from dataclasses import replace

    from wolfvla.policy.clone.modeling_clone import train_clone

    refuse_flags([("--save-every", args.save_every), ("--plans-per-family", args.plans_per_family),
                  ("--image off", args.image == "off"), ("--state proprio", args.state == "proprio"),
                  ("--instruction", args.instruction != "tagged"), ("--cache", args.cache), ("--resume", args.resume)],
                 "not settings of the clone (it trains in about a minute, on its own features: the base-frame "
                 "state and the goal parsed from the tags)")
    chosen = {"seed": args.seed, **({"steps": args.steps, "epochs": 0.0} if args.steps else {}),
              **({"batch": args.batch_size} if args.batch_size else {})}
    with reported_as_usage(TypeError, prefix="--set: "):
        config = replace(preset.clone, nominal_only=args.nominal_only, **{**chosen, **overrides})
    policy = train_clone(dataset, config, out=out / "clone.pt", progress=True)
    print(json.dumps({"checkpoint": str(out / "clone.pt"), **policy.meta}))
    return 0


def _train_baseline(args, preset, dataset, out, overrides: dict) -> int:
    """ACT or Diffusion from scratch, or a pretrained VLA from --pretrained, by lerobot-train."""
    from wolfvla.policy.lerobot_baselines import PRETRAINED, BaselineSettings, train_baseline

    refuse_flags([("--nominal-only", args.nominal_only), ("--plans-per-family", args.plans_per_family),
                  ("--image off", args.image == "off"), ("--state proprio", args.state == "proprio"),
                  ("--instruction", args.instruction != "tagged"), ("--cache", args.cache)],
                 f"WOLF-VLA's settings; --policy {args.policy} trains on the whole dataset as LeRobot reads it")
    if args.pretrained and args.policy not in PRETRAINED:
        raise UsageError(f"--pretrained applies to {', '.join(PRETRAINED)}; {args.policy} starts from scratch")
    chosen = preset.baselines
    budget = args.budget_minutes if args.budget_minutes is not None else (None if args.steps else chosen.budget_minutes)
    try:
        with reported_as_usage(ValueError, FileExistsError):
            settings = BaselineSettings(steps=args.steps or chosen.steps,
                                        batch_size=args.batch_size or chosen.batch_size, seed=args.seed,
                                        save_every=args.save_every or chosen.save_every, log_every=chosen.log_every,
                                        overrides={**chosen.policy_overrides(args.policy), **overrides})
            positive("--budget-minutes", budget)
            checkpoint = train_baseline(args.policy, dataset, out, settings, resume=args.resume,
                                        pretrained=args.pretrained, budget_s=None if budget is None else 60 * budget)
    except RuntimeError as exc:  # lerobot-train itself failed: its output's tail, no traceback of ours
        print(f"wolfvla train: {exc}", file=sys.stderr)
        return 1
    print(json.dumps({"checkpoint": str(checkpoint)}))
    return 0
