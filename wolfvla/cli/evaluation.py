"""Commands that examine policies: ``evaluate`` (the benchmark protocol) and
``select-checkpoint`` (a run's checkpoint chosen on validation tasks)."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from wolfvla.cli.validators import (UsageError, at_least_one, parse_settings, reported_as_usage, require_dataset,
                                    require_writable_out)


# -- evaluate ---------------------------------------------------------------------------------
def add_evaluate(sub) -> None:
    from wolfvla.benchmark.policies import BUILT_IN

    evaluate = sub.add_parser("evaluate", help="run the benchmark protocol for a policy",
                              description="Tasks x S/M/L x {no distractors, distractors} x N rollouts on the "
                                          "evaluation split; writes episodes.jsonl, aggregate.csv, tables.")
    evaluate.add_argument("--policy", required=True, metavar="NAME|PATH",
                          help=f"a built-in policy ({', '.join(BUILT_IN)}) or any LeRobot checkpoint folder "
                               "(pretrained_model/, or a training run's --out: its last checkpoint)")
    evaluate.add_argument("--policy-set", nargs="*", metavar="KEY=VALUE",
                          help="inference settings of a LeRobot checkpoint, e.g. n_action_steps=1 "
                               "temporal_ensemble_coeff=0.01 (ACT re-queried every step)")
    evaluate.add_argument("--dataset", help="dataset to clone from (--policy clone); also the training tasks "
                                            "each episode's unseen distance is measured against")
    evaluate.add_argument("--checkpoint", help="a saved clone policy (clone.pt)")
    evaluate.add_argument("--nominal-only", action="store_true", help="clone from the nominal rollouts only")
    evaluate.add_argument("--preset", default="tiny", choices=["tiny", "small", "paper"],
                          help="protocol: tiny 14 episodes, small 210, paper 840")
    evaluate.add_argument("--episodes", type=int, help="rollouts per task and setting (paper: 20)")
    evaluate.add_argument("--families", nargs="+", metavar="FAMILY")
    evaluate.add_argument("--horizons", nargs="+", choices=["S", "M", "L"], help="a subset of the horizons")
    evaluate.add_argument("--split", choices=["eval", "validation"],
                          help="eval (default: the exam) or validation (unseen plans of the training region)")
    evaluate.add_argument("--instruction", choices=["tagged", "paraphrased", "stripped", "empty"],
                          help="language ablation (default tagged)")
    evaluate.add_argument("--image", choices=["on", "off"], help="off: a black ego frame (default on)")
    evaluate.add_argument("--state", choices=["full", "proprio"],
                          help="proprio: no world position or heading, as an IMU would know (default full)")
    evaluate.add_argument("--push", type=int, default=0, metavar="N", help="N seeded pushes on the torso per episode")
    evaluate.add_argument("--push-force", type=float, default=60.0, metavar="NEWTON",
                          help="force of each push, held 0.09 s (default 60 N: 5.4 N s)")
    evaluate.add_argument("--sampling-seed", type=int, metavar="N",
                          help="other draws of a stochastic policy (flow noise) on the same episodes (default 0)")
    evaluate.add_argument("--no-start-perturbation", action="store_true",
                          help="start every episode from the exact standing pose")
    evaluate.add_argument("--workers", type=int, default=1, help="episodes run in parallel processes")
    evaluate.add_argument("--references", default=None, help="cache of the OC references "
                                                              "(default data/benchmark/references)")
    evaluate.add_argument("--out", required=True, metavar="DIR")
    evaluate.set_defaults(func=cmd_evaluate)


def _check_evaluate_paths(args) -> None:
    """UsageError for evaluate's paths before any work: a checkpoint that is missing, does
    not load or whose weights are cut short, an --out that is a file or cannot be written."""
    from wolfvla.benchmark.policies import BUILT_IN

    if args.policy not in BUILT_IN:
        from wolfvla.benchmark.lerobot_policy import check_weights, checkpoint_type

        if not Path(args.policy).exists():
            raise UsageError(f"--policy {args.policy}: neither a built-in policy ({', '.join(BUILT_IN)}) "
                             "nor a LeRobot checkpoint folder")
        with reported_as_usage(prefix="--policy "):
            checkpoint_type(args.policy)
            check_weights(args.policy)
    if args.checkpoint:
        checkpoint = Path(args.checkpoint)
        if not checkpoint.is_file():
            raise UsageError(f"--checkpoint {checkpoint} not found" if not checkpoint.exists()
                             else f"--checkpoint {checkpoint} is not a file")
        if args.policy == "clone":
            from wolfvla.policy.clone.modeling_clone import ClonePolicy

            with reported_as_usage(prefix="--checkpoint "):
                ClonePolicy.load(checkpoint)
    require_writable_out(args.out)


def _benchmark_config(args):
    """The protocol preset with the command line's overrides and ablation switches; a
    LeRobot checkpoint's own observation sets the switches not given (and refuses others)."""
    from wolfvla.benchmark.lerobot_policy import checkpoint_observation, observation_protocol
    from wolfvla.benchmark.policies import BUILT_IN
    from wolfvla.benchmark.protocol import get_benchmark
    from wolfvla.task.pushes import PushConfig
    from wolfvla.task.start import NO_PERTURBATION

    observation = {"instruction": args.instruction, "image": args.image, "state": args.state}
    if args.policy not in BUILT_IN:
        observation = observation_protocol(checkpoint_observation(args.policy), **observation)
    overrides = {"episodes": args.episodes, "families": tuple(args.families) if args.families else None,
                 "horizons": tuple(args.horizons) if args.horizons else None, "split": args.split,
                 **observation, "sampling_seed": args.sampling_seed}
    if args.push:
        overrides["push"] = PushConfig(count=args.push, force_n=args.push_force)
    if args.no_start_perturbation:
        overrides["start"] = NO_PERTURBATION
    return get_benchmark(args.preset, **overrides)


def cmd_evaluate(args) -> int:
    _check_evaluate_paths(args)
    from wolfvla.benchmark.policies import BUILT_IN, make_policy
    from wolfvla.benchmark.protocol import evaluate
    from wolfvla.task.references import DEFAULT_DIR

    with reported_as_usage():
        config = _benchmark_config(args)
        at_least_one("--workers", args.workers)
        if args.policy == "clone" and not (args.dataset or args.checkpoint):
            raise ValueError("--policy clone needs --dataset DIR (or --checkpoint PATH)")
    if args.dataset:
        require_dataset(args.dataset, flag=None)
    kwargs = {}
    if args.policy == "clone" and args.dataset:
        from wolfvla.policy.clone.configuration_clone import CloneConfig

        kwargs = {"config": CloneConfig(nominal_only=args.nominal_only),
                  "out": Path(args.out) / "clone.pt", "progress": True}
    if args.policy not in BUILT_IN:
        kwargs = {"threads": 1 if args.workers > 1 else None, "overrides": parse_settings(args.policy_set or [])}
    elif args.policy_set:
        raise UsageError("--policy-set applies to LeRobot checkpoints, not to built-in policies")
    with reported_as_usage():  # not a checkpoint, or a setting it does not have
        policy = make_policy(args.policy, dataset=args.dataset, checkpoint=args.checkpoint, **kwargs)
    training = None
    if args.dataset:
        from wolfvla.benchmark.unseen import dataset_parameters

        training = dataset_parameters(args.dataset)
    with reported_as_usage():  # e.g. --out holds another protocol's results
        summary = evaluate(policy, config, args.out, references_dir=args.references or DEFAULT_DIR,
                           workers=args.workers, training=training)
    from wolfvla.reports.evaluation_tables import write_evaluation_tables

    write_evaluation_tables(args.out)
    print((Path(args.out) / "table1.md").read_text(), file=sys.stderr)
    print(json.dumps(summary))
    return 0


# -- select-checkpoint ------------------------------------------------------------------------
def add_select_checkpoint(sub) -> None:
    select = sub.add_parser("select-checkpoint", help="choose a run's checkpoint on validation tasks",
                            description="Roll out every checkpoint of a training run on the validation split "
                                        "(unseen plans of the training region) and link checkpoints/best.")
    select.add_argument("run", metavar="RUN", help="a training run's --out folder")
    select.add_argument("--preset", default="tiny", choices=["tiny", "small", "paper"])
    select.add_argument("--episodes", type=int, default=1, help="rollouts per family, horizon and setting")
    select.add_argument("--horizons", nargs="+", default=["S"], choices=["S", "M", "L"])
    select.add_argument("--families", nargs="+", metavar="FAMILY", help="default: every family")
    select.add_argument("--no-distractors", action="store_true", help="validate on scenes without distractors")
    select.add_argument("--workers", type=int, default=1)
    select.add_argument("--references", default=None)
    select.set_defaults(func=cmd_select_checkpoint)


def cmd_select_checkpoint(args) -> int:
    from wolfvla.benchmark.selection import select_checkpoint

    if args.episodes < 1 or args.workers < 1:
        raise UsageError("--episodes and --workers must be at least 1")
    with reported_as_usage():
        result = select_checkpoint(args.run, args.preset, args.episodes, tuple(args.horizons), args.workers,
                                   args.references, families=tuple(args.families) if args.families else None,
                                   distractors=(False,) if args.no_distractors else (False, True))
    from wolfvla.reports.evaluation_tables import write_tables_below

    write_tables_below(Path(args.run) / "validation")
    for row in result["checkpoints"]:
        print(f"step {row['step']:>7}: success {row['success']:5.1f}%  fell {row['fell']:5.1f}%  "
              f"({row['episodes']} validation episodes)", file=sys.stderr)
    print(json.dumps(result["best"]))
    return 0
