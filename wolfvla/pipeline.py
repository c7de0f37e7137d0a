"""The main job: every pipeline stage that exists, run on one preset.

Today: load RH5 in both engines and let it stand in MuJoCo physics (ego video,
figure); solve and plot one motion; generate the preset's dataset (every family solved,
executed in physics with nominal and perturbed rollouts, rendered, instructed, written
as LeRobot v3.0), validate it, print its statistics; draw Fig. 1 from the dataset;
run the benchmark (unseen motions, perturbed starts, success that holds) for the
expert, the stand and zero policies and the clone baseline (cloned with and without
the perturbed rollouts); train WOLF-VLA, choose its checkpoint on validation tasks and
evaluate it; run the ablation study and the robustness table; regenerate the paper's
tables and figures from all of it. Each later stage appends itself here.
"""

from __future__ import annotations

import os
import time
from pathlib import Path

from tqdm import tqdm

from wolfvla.config import Preset
from wolfvla.reports.figures import standing_figure
from wolfvla.results_layout import RunsLayout, project_root
from wolfvla.robot import RobotModel
from wolfvla.sim.render import ChaseCamera, EgoCamera
from wolfvla.sim.standing import stand
from wolfvla.sim.video import write_mp4
from wolfvla.sim.world import World


def run_stand_stage(preset: Preset, figures_dir: Path) -> dict:
    robot = RobotModel.load()
    world = World(robot)
    ego = EgoCamera(world.model)
    frames = [ego.render(world.data)]
    video_steps = int(round(preset.stand.video_s / world.control_period_s))
    steps = int(round(preset.stand.duration_s / world.control_period_s))
    bar = tqdm(total=steps, desc="standing in physics", unit="step", leave=False)

    def record(w: World) -> None:
        if len(frames) <= video_steps:
            frames.append(ego.render(w.data))
        bar.update()

    start = time.perf_counter()
    log = stand(world, preset.stand.duration_s, on_step=record)
    wall = time.perf_counter() - start
    bar.close()
    chase = ChaseCamera(world.model).render(world.data)
    fps = 1.0 / world.control_period_s
    video = write_mp4(frames, figures_dir / "standing_ego.mp4", fps)
    figure = standing_figure(log, frames[0], frames[-1], chase, figures_dir / "standing.png")
    ego.close()
    return {
        "robot": {"nq": robot.pin_model.nq, "nv": robot.pin_model.nv,
                  "actuated_joints": len(robot.actuated_joints),
                  "mass_kg": round(float(sum(i.mass for i in robot.pin_model.inertias)), 3)},
        **{k: (round(v, 5) if isinstance(v, float) else v) for k, v in log.summary().items()},
        "simulator_warnings": world.warnings(),
        "realtime_factor_with_rendering": round(preset.stand.duration_s / wall, 2),
        "video": _relative(video),
        "figure": _relative(figure),
    }


def run_ocp_figure_stage(figures_dir: Path) -> dict:
    """One quick motion solved and plotted: the OCP at a glance."""
    import matplotlib.pyplot as plt

    from wolfvla.ocp import make_skill, synthesize
    from wolfvla.ocp.skills import SMALL_PARAMS
    from wolfvla.reports.trajectory_plots import trajectory_overview

    traj = synthesize(make_skill("walk_forward", **SMALL_PARAMS["walk_forward"]))
    plt.close(trajectory_overview(traj, RobotModel.load(), figures_dir / "ocp_walk_forward.png"))
    return {k: traj.report[k] for k in ("accepted", "iterations", "solve_s", "motion_s")}


def run_dataset_stage(preset: Preset, out_dir: Path, workers: int) -> dict:
    """Generate the preset's dataset (solve, execute, render, instruct, write), validate
    it and print its statistics table. The main job's dataset is regenerated each run."""
    import shutil

    from wolfvla.dataset.validate import validate
    from wolfvla.dataset.writer import STATISTICS
    from wolfvla.generate import generate, staging_for

    root = out_dir / "dataset"
    for path in (root, staging_for(root)):
        if path.exists():
            shutil.rmtree(path)
    summary = generate(preset.dataset, root, workers=workers)
    problems = validate(root)
    summary["valid"] = not problems
    summary["problems"] = problems
    summary["path"] = _relative(root)
    summary["statistics"] = (root / STATISTICS).read_text()
    return summary


def _relative(path: Path) -> str:
    path = Path(path).resolve()
    root = project_root()
    return str(path.relative_to(root) if path.is_relative_to(root) else path)


def run_benchmark_stage(preset: Preset, dataset: Path, out_dir: Path, references_dir: Path | None,
                        workers: int = 1) -> dict:
    """The benchmark protocol for the reference policies (expert: must succeed; stand and
    zero: must fail) and the clone baseline, cloned from the dataset with and without
    its perturbed rollouts; unseen distances are measured against the dataset's plans."""
    import shutil
    from dataclasses import replace

    from wolfvla.benchmark.policies import ExpertPolicy, StandPolicy, ZeroPolicy
    from wolfvla.benchmark.protocol import evaluate, get_benchmark
    from wolfvla.benchmark.unseen import dataset_parameters
    from wolfvla.policy.clone.modeling_clone import train_clone
    from wolfvla.reports.evaluation_tables import write_evaluation_tables
    from wolfvla.task.references import DEFAULT_DIR

    config = get_benchmark(preset.benchmark)
    references = references_dir or DEFAULT_DIR
    training = dataset_parameters(dataset)
    results = {}
    for policy in (ExpertPolicy(), StandPolicy(), ZeroPolicy()):
        results[policy.name] = evaluate(policy, config, out_dir / "eval" / policy.name, references, progress=True,
                                        workers=workers, training=training)
        write_evaluation_tables(out_dir / "eval" / policy.name)
    for name, nominal_only in (("clone", False), ("clone_nominal_only", True)):
        shutil.rmtree(out_dir / "eval" / name, ignore_errors=True)  # retrained: no old episodes reused
        policy = train_clone(dataset, replace(preset.clone, nominal_only=nominal_only),
                             out=out_dir / "eval" / name / "clone.pt", progress=True)
        policy.name = name
        results[name] = {**evaluate(policy, config, out_dir / "eval" / name, references, progress=True,
                                    workers=workers, training=training),
                         "train_frames": policy.meta["frames"], "final_loss": round(policy.meta["final_loss"], 5)}
        write_evaluation_tables(out_dir / "eval" / name)
    return results


def run_vla_stage(preset: Preset, dataset: Path, out_dir: Path, references_dir: Path | None,
                  workers: int = 1) -> dict:
    """WOLF-VLA trained by the paper's recipe for the preset's steps (from the encoders'
    feature cache, built once), its checkpoint chosen on validation tasks, evaluated on
    the preset's protocol through LeRobot's loading of the checkpoint."""
    import shutil
    import time

    from wolfvla.benchmark.lerobot_policy import LeRobotCheckpointPolicy
    from wolfvla.benchmark.protocol import evaluate, get_benchmark
    from wolfvla.benchmark.selection import select_checkpoint
    from wolfvla.benchmark.unseen import dataset_parameters
    from wolfvla.policy.vla.train import train_vla
    from wolfvla.reports.evaluation_tables import write_evaluation_tables, write_tables_below
    from wolfvla.task.references import DEFAULT_DIR

    run, references = out_dir / "vla", references_dir or DEFAULT_DIR
    settings, overrides = preset.vla.training(cache_workers=workers)
    started = time.perf_counter()
    for stale in (run, out_dir / "eval" / "wolfvla"):  # a retrained policy must not inherit old episodes
        shutil.rmtree(stale, ignore_errors=True)
    train_vla(dataset, run, settings, overrides, cache_dir=out_dir / "cache")
    trained = time.perf_counter()
    selection = select_checkpoint(run, preset.benchmark, workers=workers, references_dir=references,
                                  families=preset.vla.validation_families)
    write_tables_below(run / "validation")
    policy = LeRobotCheckpointPolicy(run, threads=1 if workers > 1 else None)
    result = evaluate(policy, get_benchmark(preset.benchmark), out_dir / "eval" / "wolfvla", references,
                      progress=True, workers=workers, training=dataset_parameters(dataset))
    write_evaluation_tables(out_dir / "eval" / "wolfvla")
    return {**result, "steps": settings.steps, "train_wall_s": round(trained - started, 1),
            "chosen_step": selection["best"]["step"], "validation_success": selection["best"]["success"],
            "checkpoint": _relative(policy.path), "cache": _relative(out_dir / "cache")}


def run_studies_stage(preset: Preset, out_dir: Path, references_dir: Path | None, workers: int = 1) -> dict:
    """The ablation study (the preset's variants and training budget) and the robustness
    table (the expert, both clones and WOLF-VLA, unpushed and pushed), both on the
    preset's studies' part of the protocol; redone on every run, as the dataset is."""
    import shutil

    from wolfvla.benchmark.protocol import get_benchmark
    from wolfvla.studies.ablations import VARIANTS, run_ablations
    from wolfvla.studies.robustness import DEFAULT_POLICIES, run_robustness, write_robustness_tables
    from wolfvla.task.pushes import PushConfig
    from wolfvla.task.references import DEFAULT_DIR

    layout, part = RunsLayout(out_dir), preset.ablations
    robustness = layout.root / "robustness"
    for stale in (layout.ablations, robustness):
        shutil.rmtree(stale, ignore_errors=True)
    references = references_dir or DEFAULT_DIR
    variants = run_ablations(layout.dataset, layout.ablations, part, preset.benchmark, part.variants or tuple(VARIANTS),
                             references, out_dir / "cache", workers=workers)
    protocol = get_benchmark(preset.benchmark, families=part.families, horizons=part.horizons, episodes=part.episodes)
    push = PushConfig(count=2)
    pushed = run_robustness(DEFAULT_POLICIES, protocol, push, robustness, layout, layout.dataset, references, workers)
    write_robustness_tables(robustness, push)
    return {"ablations": {name: {k: r[k] for k in ("success", "fell", "episodes", "wall_s")}
                          for name, r in variants.items()},
            "robustness": {policy: {s: r[s]["success"] for s in r} for policy, r in pushed.items()}}


EXPERT_MIN_SUCCESS, STAND_MAX_SUCCESS = 98.0, 2.0  # [%] on the preset's protocol


def main_job_passed(report: dict) -> bool:
    """The main job's own checks: RH5 stands, the OCP motion is accepted, the dataset is
    valid, and the benchmark tells apart a policy that walks from one that only stands
    (the expert succeeds, the standing policy fails)."""
    benchmark = report["benchmark"]
    return (not report["stand"]["fell"] and report["ocp"]["accepted"] and report["dataset"]["valid"]
            and benchmark["expert"]["success"] >= EXPERT_MIN_SUCCESS
            and benchmark["stand"]["success"] <= STAND_MAX_SUCCESS)


def run_results_stages(preset: Preset, figures_dir: Path, out_dir: Path, workers: int,
                       references_dir: Path | None = None) -> dict:
    """The main job up to WOLF-VLA evaluated: RH5 standing, the OCP figure, the dataset
    and Fig. 1, the benchmark of the reference policies and clones, WOLF-VLA. The studies
    and the paper read what these leave in ``out_dir``."""
    from wolfvla.reports.dataset_figures import dataset_snapshots

    report = {"preset": preset.name}
    report["stand"] = run_stand_stage(preset, figures_dir)
    report["ocp"] = run_ocp_figure_stage(figures_dir)
    report["dataset"] = run_dataset_stage(preset, out_dir, workers)
    figure = dataset_snapshots(out_dir / "dataset", figures_dir / "fig1_snapshots.png")
    report["figures"] = [_relative(figure)]
    report["benchmark"] = run_benchmark_stage(preset, out_dir / "dataset", out_dir, references_dir, workers)
    report["benchmark"]["wolfvla"] = run_vla_stage(preset, out_dir / "dataset", out_dir, references_dir, workers)
    return report


def run_paper_stage(preset: Preset, out_dir: Path) -> dict:
    """The paper's tables and figures regenerated from everything under ``out_dir``."""
    from wolfvla.reports.paper import regenerate

    paper = regenerate(RunsLayout(out_dir), out_dir / "paper", preset.name)
    return {"out": _relative(out_dir / "paper"), "written": len(paper.written),
            "missing": [what for what, _ in paper.missing]}


def run_main_job(preset: Preset, figures_dir: Path | None = None,
                 out_dir: Path | None = None, workers: int | None = None,
                 references_dir: Path | None = None) -> dict:
    """Every stage on ``preset``; results under the preset's folder of ``results_layout``
    and figures under the project's ``figures/`` unless given."""
    figures_dir = Path(figures_dir) if figures_dir is not None else project_root() / "figures"
    out_dir = Path(out_dir) if out_dir is not None else RunsLayout.for_preset(preset.name).root
    workers = workers or min(2, os.cpu_count() or 1)
    report = run_results_stages(preset, figures_dir, out_dir, workers, references_dir)
    report["studies"] = run_studies_stage(preset, out_dir, references_dir, workers)
    report["paper"] = run_paper_stage(preset, out_dir)
    return report
