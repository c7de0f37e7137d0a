"""Command line: ``wolfvla <subcommand>``. Bad input exits with status 2."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from wolfvla.config import PRESETS


class UsageError(Exception):
    """Bad input from the user: reported in one line, exit status 2."""


def _cmd_run(args) -> int:
    from wolfvla.config import get_preset
    from wolfvla.pipeline import run_main_job

    report = run_main_job(get_preset(args.preset), workers=args.workers)
    print(report["dataset"].pop("statistics"), file=sys.stderr)
    print(json.dumps(report, indent=2))
    ok = (not report["stand"]["fell"] and report["ocp"]["accepted"] and report["dataset"]["valid"]
          and report["benchmark"]["expert"]["success"] >= 98.0 and report["benchmark"]["stand"]["success"] <= 2.0)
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


def _cmd_generate(args) -> int:
    from pathlib import Path

    from wolfvla.config import get_preset
    from wolfvla.dataset.writer import STATISTICS
    from wolfvla.generate import OutputExists, check_backend, check_output, generate, with_overrides

    try:
        config = with_overrides(get_preset(args.preset).dataset, args.families, args.episodes, args.seed)
        if args.workers < 1:
            raise ValueError("--workers must be at least 1")
        check_backend(args.backend)
        check_output(Path(args.out), config, args.resume)  # every check before any work
    except (OutputExists, ValueError) as exc:
        raise UsageError(str(exc)) from None
    try:
        summary = generate(config, Path(args.out), workers=args.workers, backend=args.backend,
                           address=args.address, resume=args.resume, keep_staging=args.keep_staging)
    except FileExistsError as exc:  # --out appeared while generating: kept, and so is the staging area
        raise UsageError(f"{exc}; move it away and rerun with --resume") from None
    print((Path(args.out) / STATISTICS).read_text(), file=sys.stderr)
    print(json.dumps(summary))
    return 0 if summary["episodes"] > 0 else 1


def _cmd_validate(args) -> int:
    from wolfvla.dataset.validate import validate

    problems = validate(args.dataset, decode_videos=not args.no_videos)
    print(json.dumps({"dataset": args.dataset, "valid": not problems, "problems": problems}, indent=1))
    return 0 if not problems else 1


def _cmd_calibrate_noise(args) -> int:
    from wolfvla.ocp.skills import SKILLS

    unknown = [f for f in args.families if f not in SKILLS]
    if unknown:
        raise UsageError(f"unknown task famil{'y' if len(unknown) == 1 else 'ies'} {unknown}; "
                         f"families are {list(SKILLS)}")
    for name in ("plans", "rollouts"):
        if getattr(args, name) < 1:
            raise UsageError(f"--{name} must be at least 1, got {getattr(args, name)}")
    from wolfvla.generate.calibrate import calibrate_family, noise_table

    results = [calibrate_family(f, plans=args.plans, rollouts=args.rollouts) for f in args.families or SKILLS]
    print(noise_table(results), file=sys.stderr)
    print(json.dumps({r.family: r.to_dict() for r in results}))
    return 0


def _check_evaluate_paths(args) -> None:
    """UsageError for evaluate's paths before any work: a checkpoint that is missing or
    does not load, an --out that is an existing file."""
    from wolfvla.benchmark.policies import BUILT_IN

    if args.policy not in BUILT_IN:
        from wolfvla.benchmark.lerobot_policy import checkpoint_type

        if not Path(args.policy).exists():
            raise UsageError(f"--policy {args.policy}: neither a built-in policy ({', '.join(BUILT_IN)}) "
                             "nor a LeRobot checkpoint folder")
        try:
            checkpoint_type(args.policy)
        except ValueError as exc:
            raise UsageError(f"--policy {exc}") from None
    if args.checkpoint:
        checkpoint = Path(args.checkpoint)
        if not checkpoint.is_file():
            raise UsageError(f"--checkpoint {checkpoint} not found" if not checkpoint.exists()
                             else f"--checkpoint {checkpoint} is not a file")
        if args.policy == "clone":
            from wolfvla.policy.clone.modeling_clone import ClonePolicy

            try:
                ClonePolicy.load(checkpoint)
            except ValueError as exc:
                raise UsageError(f"--checkpoint {exc}") from None
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise UsageError(f"--out {out} exists and is not a folder")


def _benchmark_config(args):
    """The protocol preset with the command line's overrides and ablation switches."""
    from wolfvla.benchmark.protocol import get_benchmark
    from wolfvla.task.pushes import PushConfig
    from wolfvla.task.start import NO_PERTURBATION

    overrides = {"episodes": args.episodes, "families": tuple(args.families) if args.families else None,
                 "horizons": tuple(args.horizons) if args.horizons else None, "split": args.split,
                 "instruction": args.instruction, "image": args.image, "state": args.state,
                 "sampling_seed": args.sampling_seed}
    if args.push:
        overrides["push"] = PushConfig(count=args.push, force_n=args.push_force)
    if args.no_start_perturbation:
        overrides["start"] = NO_PERTURBATION
    return get_benchmark(args.preset, **overrides)


def _cmd_evaluate(args) -> int:
    _check_evaluate_paths(args)
    from wolfvla.benchmark.policies import BUILT_IN, make_policy
    from wolfvla.benchmark.protocol import evaluate
    from wolfvla.task.references import DEFAULT_DIR

    try:
        config = _benchmark_config(args)
        if args.workers < 1:
            raise ValueError("--workers must be at least 1")
        if args.policy == "clone" and not (args.dataset or args.checkpoint):
            raise ValueError("--policy clone needs --dataset DIR (or --checkpoint PATH)")
        if args.dataset and not (Path(args.dataset) / "meta" / "info.json").exists():
            raise ValueError(f"{args.dataset} is not a dataset (no meta/info.json)")
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    kwargs = {}
    if args.policy == "clone" and args.dataset:
        from wolfvla.policy.clone.configuration_clone import CloneConfig

        kwargs = {"config": CloneConfig(nominal_only=args.nominal_only),
                  "out": Path(args.out) / "clone.pt", "progress": True}
    if args.policy not in BUILT_IN:
        kwargs = {"threads": 1 if args.workers > 1 else None, "overrides": _parse_settings(args.policy_set or [])}
    elif args.policy_set:
        raise UsageError("--policy-set applies to LeRobot checkpoints, not to built-in policies")
    try:
        policy = make_policy(args.policy, dataset=args.dataset, checkpoint=args.checkpoint, **kwargs)
    except ValueError as exc:  # not a checkpoint, or a setting it does not have
        raise UsageError(str(exc)) from None
    training = None
    if args.dataset:
        from wolfvla.benchmark.unseen import dataset_parameters

        training = dataset_parameters(args.dataset)
    try:
        summary = evaluate(policy, config, args.out, references_dir=args.references or DEFAULT_DIR,
                           workers=args.workers, training=training)
    except ValueError as exc:  # e.g. --out holds another protocol's results
        raise UsageError(str(exc)) from None
    print((Path(args.out) / "table1.md").read_text(), file=sys.stderr)
    print(json.dumps(summary))
    return 0


def _parse_settings(pairs: list[str]) -> dict:
    """``key=value`` pairs; values are read as JSON where they parse (numbers, true, null)."""
    out = {}
    for pair in pairs:
        key, sep, value = pair.partition("=")
        if not sep or not key:
            raise UsageError(f"--set {pair!r}: expected key=value")
        try:
            out[key] = json.loads(value)
        except json.JSONDecodeError:
            out[key] = value
        if isinstance(out[key], list):
            out[key] = tuple(out[key])
    return out


def _cmd_train(args) -> int:
    from wolfvla.config import get_preset

    preset = get_preset(args.preset)
    dataset, out = Path(args.dataset), Path(args.out)
    if not (dataset / "meta" / "info.json").exists():
        raise UsageError(f"--dataset {dataset} is not a dataset (no meta/info.json)")
    if out.exists() and not out.is_dir():
        raise UsageError(f"--out {out} exists and is not a folder")
    overrides = _parse_settings(args.set or [])
    if args.policy in ("wolfvla", "clone") and (args.pretrained or args.budget_minutes is not None):
        raise UsageError(f"--pretrained and --budget-minutes apply to the LeRobot baselines, not to {args.policy}")
    if args.policy == "clone":
        from dataclasses import replace

        from wolfvla.policy.clone.modeling_clone import train_clone

        try:
            config = replace(preset.clone, nominal_only=args.nominal_only, **overrides)
        except TypeError as exc:
            raise UsageError(f"--set: {exc}") from None
        policy = train_clone(dataset, config, out=out / "clone.pt", progress=True)
        print(json.dumps({"checkpoint": str(out / "clone.pt"), **policy.meta}))
        return 0
    if args.policy != "wolfvla":
        return _train_baseline(args, preset, dataset, out, overrides)
    from wolfvla.policy.vla.train import TrainSettings, train_vla

    try:
        settings = TrainSettings(steps=args.steps or preset.vla.steps, save_every=args.save_every or preset.vla.save_every,
                                 log_every=preset.vla.log_every, seed=args.seed, nominal_only=args.nominal_only,
                                 plans_per_family=args.plans_per_family, image=args.image == "on",
                                 state=args.state, instruction=args.instruction,
                                 batch_size=args.batch_size)
        overrides = {**dict(preset.vla.overrides), **overrides}
        checkpoint = train_vla(dataset, out, settings, overrides, resume=args.resume, cache_dir=args.cache)
    except (ValueError, FileExistsError) as exc:
        raise UsageError(str(exc)) from None
    print(json.dumps({"checkpoint": str(checkpoint)}))
    return 0


def _train_baseline(args, preset, dataset: Path, out: Path, overrides: dict) -> int:
    """ACT or Diffusion from scratch, or a pretrained VLA from --pretrained, by lerobot-train."""
    from wolfvla.policy.lerobot_baselines import PRETRAINED, BaselineSettings, train_baseline

    unused = [flag for flag, given in (("--nominal-only", args.nominal_only), ("--plans-per-family", args.plans_per_family),
                                       ("--image off", args.image == "off"), ("--state proprio", args.state == "proprio"),
                                       ("--instruction", args.instruction != "tagged"), ("--cache", args.cache))
              if given]
    if unused:
        raise UsageError(f"{', '.join(unused)}: WOLF-VLA's settings; --policy {args.policy} trains on the whole "
                         "dataset as LeRobot reads it")
    if args.pretrained and args.policy not in PRETRAINED:
        raise UsageError(f"--pretrained applies to {', '.join(PRETRAINED)}; {args.policy} starts from scratch")
    chosen = preset.baselines
    budget = args.budget_minutes if args.budget_minutes is not None else (None if args.steps else chosen.budget_minutes)
    try:
        settings = BaselineSettings(steps=args.steps or chosen.steps, batch_size=args.batch_size or chosen.batch_size,
                                    seed=args.seed, save_every=args.save_every or chosen.save_every,
                                    log_every=chosen.log_every,
                                    overrides={**chosen.policy_overrides(args.policy), **overrides})
        if budget is not None and budget <= 0:
            raise ValueError("--budget-minutes must be positive")
        checkpoint = train_baseline(args.policy, dataset, out, settings, resume=args.resume,
                                    pretrained=args.pretrained, budget_s=None if budget is None else 60 * budget)
    except (ValueError, FileExistsError) as exc:
        raise UsageError(str(exc)) from None
    except RuntimeError as exc:  # lerobot-train itself failed: its output's tail, no traceback of ours
        print(f"wolfvla train: {exc}", file=sys.stderr)
        return 1
    print(json.dumps({"checkpoint": str(checkpoint)}))
    return 0


def _cmd_ablate(args) -> int:
    from dataclasses import replace

    from wolfvla.config import get_preset
    from wolfvla.results_layout import RunsLayout
    from wolfvla.studies.ablations import VARIANTS, check_variants, run_ablations

    preset = get_preset(args.preset)
    layout = RunsLayout.for_preset(preset.name, args.runs)
    dataset = Path(args.dataset) if args.dataset else layout.dataset
    out = Path(args.out) if args.out else layout.ablations
    ablations = preset.ablations
    try:
        variants = check_variants(args.variants or ablations.variants or tuple(VARIANTS))
        if args.budget_minutes is not None:
            if args.budget_minutes <= 0:
                raise ValueError("--budget-minutes must be positive")
            ablations = replace(ablations, budget_minutes=args.budget_minutes)
        if args.steps is not None:
            if args.steps < 1 or args.budget_minutes is not None:
                raise ValueError("--steps must be positive, and not given with --budget-minutes")
            ablations = replace(ablations, budget_minutes=None, steps=args.steps)
        if args.set:
            ablations = replace(ablations, overrides=tuple({**dict(ablations.overrides),
                                                           **_parse_settings(args.set)}.items()))
        if args.episodes is not None:
            if args.episodes < 1:
                raise ValueError("--episodes must be at least 1")
            ablations = replace(ablations, episodes=args.episodes)
        if args.families:
            ablations = replace(ablations, families=tuple(args.families))
        if args.horizons:
            ablations = replace(ablations, horizons=tuple(args.horizons))
        if args.workers < 1:
            raise ValueError("--workers must be at least 1")
        from wolfvla.benchmark.protocol import get_benchmark

        get_benchmark(preset.benchmark, families=ablations.families, horizons=ablations.horizons,
                      episodes=ablations.episodes)  # a bad family fails before any training
        if not (dataset / "meta" / "info.json").exists():
            raise ValueError(f"--dataset {dataset} is not a dataset (no meta/info.json); run the main job or "
                             "wolfvla generate first")
        records = run_ablations(dataset, out, ablations, preset.benchmark, variants, args.references, args.cache,
                                workers=args.workers, seed=args.seed)
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    if (out / "table3.md").exists():
        print((out / "table3.md").read_text(), file=sys.stderr)
    print(json.dumps({name: {k: r[k] for k in ("success", "fell", "episodes", "wall_s")} | {
        "steps": r["training"]["steps"]} for name, r in records.items()}))
    return 0


def _cmd_robustness(args) -> int:
    from wolfvla.benchmark.protocol import get_benchmark
    from wolfvla.config import get_preset
    from wolfvla.results_layout import RunsLayout
    from wolfvla.studies.robustness import DEFAULT_POLICIES, run_robustness, write_robustness_tables
    from wolfvla.task.pushes import PushConfig

    preset = get_preset(args.preset)
    layout = RunsLayout.for_preset(preset.name, args.runs)
    out = Path(args.out) if args.out else layout.root / "robustness"
    dataset = Path(args.dataset) if args.dataset else layout.dataset
    try:
        if args.workers < 1:
            raise ValueError("--workers must be at least 1")
        part = preset.ablations  # the studies' part of the protocol, unless narrowed here
        config = get_benchmark(preset.benchmark, families=tuple(args.families) if args.families else part.families,
                               horizons=tuple(args.horizons) if args.horizons else part.horizons,
                               episodes=args.episodes or part.episodes)
        push = PushConfig(count=args.push, force_n=args.push_force)
        results = run_robustness(args.policies or DEFAULT_POLICIES, config, push, out, layout,
                                 dataset=dataset if (dataset / "meta" / "info.json").exists() else None,
                                 references_dir=args.references, workers=args.workers)
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    for path in write_robustness_tables(out, push):
        print(path.read_text(), file=sys.stderr)
    print(json.dumps({p: {s: r[s]["success"] for s in r} for p, r in results.items()}))
    return 0


def _cmd_paper(args) -> int:
    from wolfvla.reports.paper import regenerate
    from wolfvla.results_layout import RunsLayout

    layout = RunsLayout.for_preset(args.preset, args.runs)
    if not layout.root.is_dir():
        raise UsageError(f"no results for preset {args.preset} under {layout.root}; run "
                         f"`wolfvla run --preset {args.preset}` first")
    out = Path(args.out) if args.out else layout.root / "paper"
    if out.exists() and not out.is_dir():
        raise UsageError(f"--out {out} exists and is not a folder")
    report = regenerate(layout, out, args.preset)
    for what, command in report.missing:
        print(f"missing: {what}\n    make it with: {command}", file=sys.stderr)
    print(json.dumps({"out": str(out), **report.to_dict()}))
    return 0 if report.written else 1


def _cmd_select_checkpoint(args) -> int:
    from wolfvla.benchmark.selection import select_checkpoint

    if args.episodes < 1 or args.workers < 1:
        raise UsageError("--episodes and --workers must be at least 1")
    try:
        result = select_checkpoint(args.run, args.preset, args.episodes, tuple(args.horizons), args.workers,
                                   args.references, families=tuple(args.families) if args.families else None,
                                   distractors=(False,) if args.no_distractors else (False, True))
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    for row in result["checkpoints"]:
        print(f"step {row['step']:>7}: success {row['success']:5.1f}%  fell {row['fell']:5.1f}%  "
              f"({row['episodes']} validation episodes)", file=sys.stderr)
    print(json.dumps(result["best"]))
    return 0


def _cmd_preview(args) -> int:
    from pathlib import Path

    from wolfvla.trajectory import Trajectory
    from wolfvla.viz.meshcat_view import animate, open_viewer, show_terrain, static_html

    try:
        traj = Trajectory.load(args.trajectory)
    except (FileNotFoundError, ValueError) as exc:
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
    run.add_argument("--workers", type=int, help="worker processes for the dataset (default: up to 2)")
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
    generate = sub.add_parser("generate", help="generate a WOLF-VLA dataset (LeRobot v3.0)",
                              description="Sample tasks from the training split, solve, execute and render, "
                                          "instruct, write. Exit 2 on bad input, nothing written.")
    generate.add_argument("--preset", default="tiny", choices=sorted(PRESETS))
    generate.add_argument("--families", nargs="+", metavar="FAMILY")
    generate.add_argument("--episodes", type=int, help="total episodes wanted (sets plans per family)")
    generate.add_argument("--seed", type=int)
    generate.add_argument("--workers", type=int, default=1)
    generate.add_argument("--backend", default="process", choices=["process", "ray"])
    generate.add_argument("--address", help="Ray cluster address (with --backend ray)")
    generate.add_argument("--resume", action="store_true", help="continue a killed run")
    generate.add_argument("--keep-staging", action="store_true", help="keep the staged episodes after writing")
    generate.add_argument("--out", required=True, metavar="DIR")
    generate.set_defaults(func=_cmd_generate)
    validate = sub.add_parser("validate", help="check a dataset (exit 1 with the problems when invalid)")
    validate.add_argument("dataset", metavar="DIR")
    validate.add_argument("--no-videos", action="store_true", help="skip decoding the videos")
    validate.set_defaults(func=_cmd_validate)
    calibrate = sub.add_parser("calibrate-noise", help="calibrate the DART noise level of each family")
    calibrate.add_argument("--families", nargs="*", default=[])
    calibrate.add_argument("--plans", type=int, default=3)
    calibrate.add_argument("--rollouts", type=int, default=10)
    calibrate.set_defaults(func=_cmd_calibrate_noise)
    evaluate = sub.add_parser("evaluate", help="run the benchmark protocol for a policy",
                              description="Tasks x S/M/L x {no distractors, distractors} x N rollouts on the "
                                          "evaluation split; writes episodes.jsonl, aggregate.csv, tables.")
    from wolfvla.benchmark.policies import BUILT_IN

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
    evaluate.set_defaults(func=_cmd_evaluate)
    train = sub.add_parser("train", help="train a policy on a dataset (LeRobot checkpoint layout)",
                           description="WOLF-VLA by the paper's recipe from the encoders' feature cache, or the "
                                       "clone baseline. Checkpoints under OUT/checkpoints/<step>/pretrained_model.")
    from wolfvla.policy.lerobot_baselines import PRETRAINED, SCRATCH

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
                       help="policy settings, e.g. head=regression num_inference_steps=10 numeric_tags=true")
    train.add_argument("--steps", type=int, help="optimiser steps (default: the preset's)")
    train.add_argument("--save-every", type=int, help="checkpoint period in steps (default: the preset's)")
    train.add_argument("--batch-size", type=int, help="default: 256 for wolfvla (32 with expert=dit), the preset's for the baselines")
    train.add_argument("--seed", type=int, default=0)
    train.add_argument("--nominal-only", action="store_true", help="train on the nominal rollouts only (no DART)")
    train.add_argument("--plans-per-family", type=int, help="train on this many plans per family (data scaling)")
    train.add_argument("--image", choices=["on", "off"], default="on", help="off: no camera input (w/o vision)")
    train.add_argument("--state", choices=["full", "proprio"], default="full",
                       help="proprio: the policy observes no world position or heading")
    train.add_argument("--instruction", choices=["tagged", "stripped", "empty"], default="tagged",
                       help="stripped: no spatial tags (w/o spatial info); empty: no language (w/o language)")
    train.add_argument("--cache", metavar="DIR", help="feature cache folder (default data/cache/vla_features)")
    train.set_defaults(func=_cmd_train)
    ablate = sub.add_parser("ablate", help="train and examine the ablation variants of WOLF-VLA (Table III)",
                            description="Each variant changes one switch, trains within the preset's wall-clock "
                                        "budget on the same dataset and is examined on the same protocol. "
                                        "Finished variants are not redone; a killed one resumes.")
    from wolfvla.studies.ablations import VARIANTS

    ablate.add_argument("--preset", default="tiny", choices=sorted(PRESETS))
    ablate.add_argument("--variants", nargs="+", metavar="NAME", help=f"default: the preset's (tiny: the paper's five; else all: {', '.join(VARIANTS)})")
    ablate.add_argument("--dataset", metavar="DIR", help="default: the preset's main-job dataset")
    ablate.add_argument("--runs", default="data/runs", metavar="DIR", help="the results root (data/runs)")
    ablate.add_argument("--out", metavar="DIR", help="default: RUNS/PRESET/ablations")
    ablate.add_argument("--budget-minutes", type=float, help="training wall-clock per variant (default: the preset's)")
    ablate.add_argument("--steps", type=int, help="train every variant for exactly these steps (no budget)")
    ablate.add_argument("--set", nargs="*", metavar="KEY=VALUE", help="WOLF-VLA settings every variant shares, "
                                                                       "e.g. optimizer_lr=1e-3")
    ablate.add_argument("--episodes", type=int, help="rollouts per cell (default: the preset's)")
    ablate.add_argument("--families", nargs="+", metavar="FAMILY")
    ablate.add_argument("--horizons", nargs="+", choices=["S", "M", "L"])
    ablate.add_argument("--seed", type=int, default=0)
    ablate.add_argument("--workers", type=int, default=1, help="episodes run in parallel processes")
    ablate.add_argument("--references", default=None)
    ablate.add_argument("--cache", metavar="DIR", help="feature cache folder (default data/cache/vla_features)")
    ablate.set_defaults(func=_cmd_ablate)
    robust = sub.add_parser("robustness", help="each policy without and with pushes on the same episodes",
                            description="The robustness table (success without and with seeded torso pushes) "
                                        "and the safety table (limit violations, energy per metre).")
    robust.add_argument("--preset", default="tiny", choices=sorted(PRESETS))
    robust.add_argument("--policies", nargs="+", metavar="NAME[=PATH]",
                        help="default: expert clone clone_nominal_only wolfvla (the main job's); "
                             "NAME=PATH for a clone.pt or a LeRobot checkpoint elsewhere")
    robust.add_argument("--push", type=int, default=2, metavar="N", help="pushes per episode (default 2)")
    robust.add_argument("--push-force", type=float, default=60.0, metavar="NEWTON",
                        help="force of each push, held 0.09 s (default 60 N)")
    robust.add_argument("--episodes", type=int, help="rollouts per cell (default: the preset's studies' part of "
                                                     "the protocol, as wolfvla ablate)")
    robust.add_argument("--families", nargs="+", metavar="FAMILY")
    robust.add_argument("--horizons", nargs="+", choices=["S", "M", "L"])
    robust.add_argument("--dataset", metavar="DIR", help="training tasks for the unseen distance (default: the "
                                                         "preset's main-job dataset)")
    robust.add_argument("--runs", default="data/runs", metavar="DIR")
    robust.add_argument("--out", metavar="DIR", help="default: RUNS/PRESET/robustness")
    robust.add_argument("--workers", type=int, default=1)
    robust.add_argument("--references", default=None)
    robust.set_defaults(func=_cmd_robustness)
    paper = sub.add_parser("paper", help="regenerate the paper's tables and figures from results on disk",
                           description="Tables I, II, III, the dataset statistics, robustness and safety (markdown "
                                       "and LaTeX, beside the published numbers) and the figures, from RUNS/PRESET; "
                                       "nothing is trained or rolled out. Missing results are named with the "
                                       "command that makes them.")
    paper.add_argument("--preset", default="tiny", choices=sorted(PRESETS))
    paper.add_argument("--runs", default="data/runs", metavar="DIR", help="the results root (data/runs)")
    paper.add_argument("--out", metavar="DIR", help="default: RUNS/PRESET/paper")
    paper.set_defaults(func=_cmd_paper)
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
    select.set_defaults(func=_cmd_select_checkpoint)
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
