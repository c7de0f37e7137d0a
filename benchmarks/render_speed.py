"""Ego-camera frames per second of the pipeline against a bare ``mujoco.Renderer`` on the
same scene, and the physics real-time factor, measured in the same run.

    .venv/bin/python benchmarks/render_speed.py [--frames 300]

The pipeline number is ``wolfvla.sim.execute`` recording a solved walk (physics,
expert, ego camera); the reference renders the same scene, same camera, same size
with nothing else around it. Writes ``benchmarks/results/render_speed.md``.
"""

from __future__ import annotations

import argparse
import time

import wolfvla  # noqa: F401  (headless EGL before mujoco)
import mujoco  # noqa: E402

from results_file import Results  # noqa: E402
from wolfvla.ocp import synthesize  # noqa: E402
from wolfvla.robot import rh5_constants as rh5  # noqa: E402
from wolfvla.scene import build_robot, sample_task  # noqa: E402
from wolfvla.sim.execute import ExecutionConfig, execute  # noqa: E402


def bare_renderer_fps(model: mujoco.MjModel, frames: int) -> float:
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    mujoco.mj_forward(model, data)
    renderer = mujoco.Renderer(model, height=rh5.EGO_IMAGE_SIZE[0], width=rh5.EGO_IMAGE_SIZE[1])
    renderer.update_scene(data, camera=rh5.HEAD_CAMERA)
    renderer.render()  # warm up
    start = time.perf_counter()
    for _ in range(frames):
        renderer.update_scene(data, camera=rh5.HEAD_CAMERA)
        renderer.render()
    elapsed = time.perf_counter() - start
    renderer.close()
    return frames / elapsed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=300)
    args = parser.parse_args()
    out = Results("render_speed", "Ego-camera frames per second against a bare mujoco.Renderer; physics real time")
    task = sample_task("walk_forward", seed=3, distractors=3)
    traj = synthesize(task.skill())
    robot = build_robot(task.scene)
    bare = bare_renderer_fps(robot.mj_model, args.frames)
    rendered = execute(traj, robot, ExecutionConfig(render=True)).report
    physics = execute(traj, robot, ExecutionConfig(render=False)).report
    out.line(f"scene: walk_forward seed 3, {len(task.scene.distractors)} distractors, "
             f"{traj.knots} control steps of {traj.dt * 1000:.0f} ms; {args.frames} frames for the bare renderer")
    out.line(f"bare mujoco.Renderer          {bare:7.1f} frames/s")
    out.line(f"pipeline ego camera           {rendered['render_fps']:7.1f} frames/s   "
             f"ratio {rendered['render_fps'] / bare:.2f}")
    out.line(f"physics + expert, no render   {physics['realtime_factor']:7.1f} x real time")
    out.line(f"physics + expert + ego camera {rendered['realtime_factor_with_rendering']:7.1f} x real time")
    out.write()


if __name__ == "__main__":
    main()
