"""The main job: every pipeline stage that exists, run on one preset.

Today: load RH5 in both engines, let it stand in MuJoCo physics (ego-camera video
and figure), solve one OCP per task family, execute each in physics in a scene
(Fig. 1 snapshots). Each later stage appends itself here.
"""

from __future__ import annotations

import time
from pathlib import Path

from tqdm import tqdm

from wolfvla.config import Preset
from wolfvla.reports.figures import standing_figure
from wolfvla.robot import RobotModel
from wolfvla.sim.render import ChaseCamera, EgoCamera
from wolfvla.sim.standing import stand
from wolfvla.sim.video import write_mp4
from wolfvla.sim.world import World

REPO_ROOT = Path(__file__).resolve().parents[1]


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


def run_solve_stage(preset: Preset, figures_dir: Path, out_dir: Path) -> dict:
    """One OCP solve per family; trajectories saved, an overview figure of the walk."""
    from wolfvla.ocp import make_skill, synthesize
    from wolfvla.ocp.skills import SMALL_PARAMS
    from wolfvla.reports.trajectory_plots import trajectory_overview

    robot = RobotModel.load()
    results = {}
    for family in tqdm(preset.solve.families, desc="solving OCPs", unit="motion", leave=False):
        params = SMALL_PARAMS[family] if preset.solve.small else {}
        traj = synthesize(make_skill(family, **params))
        path = traj.save(out_dir / "trajectories" / f"{family}.npz")
        results[family] = {k: traj.report[k] for k in ("accepted", "iterations", "solve_s", "motion_s")}
        results[family]["path"] = str(path)
        if family == "walk_forward":
            import matplotlib.pyplot as plt

            fig = trajectory_overview(traj, robot, figures_dir / "ocp_walk_forward.png")
            plt.close(fig)
    return results


def run_execute_stage(trajectories: dict[str, Path], figures_dir: Path, out_dir: Path) -> dict:
    """Every solved motion executed in MuJoCo physics by the feedback expert, in a scene
    with its target and two distractors; ego and third-person frames; Fig. 1 snapshots."""
    from wolfvla.reports.figures import snapshot_grid
    from wolfvla.scene.tasks import scene_for_params
    from wolfvla.sim.execute import ExecutionConfig, execute, scene_robot
    from wolfvla.trajectory import Trajectory

    results, rows = {}, []
    for index, (family, path) in enumerate(tqdm(trajectories.items(), desc="executing in physics",
                                                 unit="motion", leave=False)):
        traj = Trajectory.load(path)
        scene = scene_for_params(family, traj.params, seed=index, distractors=2)
        robot, scene = scene_robot(traj, scene)
        episode = execute(traj, robot, ExecutionConfig(render=True, chase=True))
        scene.save(out_dir / "scenes" / f"{family}.json")
        keys = ("accepted", "fell", "max_base_error_m", "final_target_error_m", "render_fps", "realtime_factor")
        results[family] = {k: episode.report[k] for k in keys}
        picks = [0, len(episode.images) // 2, len(episode.images) - 1]
        rows.append({"label": f"{family}\n{scene.target.colour} {scene.target.type}",
                     "ego": [episode.images[i] for i in picks], "chase": episode.chase[len(episode.chase) // 2],
                     "ego_titles": ["ego, start", "ego, middle", "ego, end"]})
    snapshot_grid(rows, figures_dir / "fig1_snapshots.png",
                  "WOLF-VLA tasks executed in MuJoCo physics by the OC feedback expert")
    return results


def _relative(path: Path) -> str:
    path = Path(path).resolve()
    return str(path.relative_to(REPO_ROOT) if path.is_relative_to(REPO_ROOT) else path)


def run_main_job(preset: Preset, figures_dir: Path = REPO_ROOT / "figures",
                 out_dir: Path | None = None) -> dict:
    figures_dir = Path(figures_dir)
    out_dir = Path(out_dir) if out_dir is not None else REPO_ROOT / "data" / "runs" / preset.name
    report = {"preset": preset.name}
    report["stand"] = run_stand_stage(preset, figures_dir)
    report["solve"] = run_solve_stage(preset, figures_dir, out_dir)
    solved = {f: Path(r["path"]) for f, r in report["solve"].items() if r["accepted"]}
    report["execute"] = run_execute_stage(solved, figures_dir, out_dir)
    return report
