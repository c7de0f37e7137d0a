"""Environment steps per second, with and without the ego camera (every step, and every
third step as WOLF-VLA's default reads it), against a bare MuJoCo stepping loop on the
same model (15 physics steps of 2 ms per 30 ms control step), measured in the same run.

The expert drives walk_forward (horizon S) episodes, so the physics has the contacts
of real walking. Only ``env.step`` is timed, not the policy. After each episode without
the camera, the bare loop replays it: the same start state, the same servo targets
every control step, ``mj_step`` and nothing else; it must end in the same state (the
printed deviation), so both loops do the same physics and the ratio is the
environment's own overhead. Episodes alternate between the two, so that a machine
busy with other work slows both alike.

Rates count this thread's CPU time (``time.thread_time``), not the time other
processes hold the core. In brackets: the ratio of the median steps (which a step
slowed by another process's turn on the core does not move) and the wall-clock ratio.
With the camera, wall clock only: the renderer works in threads of its own.

    .venv/bin/python benchmarks/env_speed.py [--steps 300] [--references DIR]

Writes ``benchmarks/results/env_speed.md``.
"""

from __future__ import annotations

import argparse
import time
from dataclasses import dataclass, field

import numpy as np

import wolfvla  # noqa: F401  (selects headless rendering before mujoco is imported)
import mujoco  # noqa: E402

from results_file import Results  # noqa: E402
from wolfvla.benchmark.policies import ExpertPolicy  # noqa: E402
from wolfvla.env.wolfvla_env import WolfVLAEnv  # noqa: E402
from wolfvla.task.references import ReferenceCache  # noqa: E402

FAMILY, HORIZON, SEED = "walk_forward", "S", 0
STATE = mujoco.mjtState.mjSTATE_INTEGRATION


@dataclass
class Timing:
    """Per control step: this thread's CPU seconds and the wall-clock seconds."""

    cpu: list[float] = field(default_factory=list)
    wall: list[float] = field(default_factory=list)

    def add(self, cpu: float, wall: float) -> None:
        self.cpu.append(cpu)
        self.wall.append(wall)

    def extend(self, other: Timing) -> None:
        self.cpu += other.cpu
        self.wall += other.wall

    @property
    def steps(self) -> int:
        return len(self.cpu)

    def rate(self) -> float:
        """Steps per CPU second."""
        return self.steps / sum(self.cpu)

    def wall_rate(self) -> float:
        return self.steps / sum(self.wall)


@dataclass
class Episode:
    """One expert episode: how long each ``env.step`` took, what the bare loop needs to
    replay it (start state, servo targets of every step) and the state it ended in."""

    model: mujoco.MjModel
    start: np.ndarray
    ctrl: list[np.ndarray] = field(default_factory=list)
    timing: Timing = field(default_factory=Timing)
    end: np.ndarray | None = None


def state_of(model: mujoco.MjModel, data: mujoco.MjData) -> np.ndarray:
    state = np.empty(mujoco.mj_stateSize(model, STATE))
    mujoco.mj_getState(model, data, state, STATE)
    return state


def run_episode(env: WolfVLAEnv, policy: ExpertPolicy, max_steps: int) -> Episode:
    """Reset and let the expert drive until the episode ends or ``max_steps`` are done."""
    observation, _ = env.reset(seed=SEED)
    policy.give_reference(env.episode_record().reference)
    policy.reset(observation)
    episode = Episode(env.world.model, state_of(env.world.model, env.world.data))
    for _ in range(max_steps):
        action = policy.act(observation)
        cpu, wall = time.thread_time(), time.perf_counter()
        observation, _, terminated, truncated, _ = env.step(action)
        episode.timing.add(time.thread_time() - cpu, time.perf_counter() - wall)
        episode.ctrl.append(env.world.data.ctrl.copy())
        if terminated or truncated:
            break
    episode.end = state_of(env.world.model, env.world.data)
    return episode


def replay(episode: Episode, substeps: int) -> tuple[Timing, float]:
    """The bare loop on the episode, timed as ``env.step`` is: (timing, largest deviation
    from the env's end state)."""
    model = episode.model
    data = mujoco.MjData(model)
    mujoco.mj_setState(model, data, episode.start, STATE)
    ctrl, timing = data.ctrl, Timing()
    for targets in episode.ctrl:
        cpu, wall = time.thread_time(), time.perf_counter()
        ctrl[:] = targets
        mujoco.mj_step(model, data, nstep=substeps)
        timing.add(time.thread_time() - cpu, time.perf_counter() - wall)
    return timing, float(np.max(np.abs(state_of(model, data) - episode.end)))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=300, help="control steps timed in each setting")
    parser.add_argument("--references", default=None, help="reference cache (default: the package's)")
    args = parser.parse_args()
    out = Results("env_speed", "Environment steps per second against a bare MuJoCo loop on the same model")
    references = ReferenceCache(args.references) if args.references else ReferenceCache()
    kwargs = dict(family=FAMILY, horizon=HORIZON, references=references, time_limit_factor=10.0)
    policy = ExpertPolicy()

    env = WolfVLAEnv(image="off", **kwargs)
    without, bare, deviation = Timing(), Timing(), 0.0
    while without.steps < args.steps:
        episode = run_episode(env, policy, args.steps - without.steps)
        timing, error = replay(episode, env.world.substeps)
        without.extend(episode.timing)
        bare.extend(timing)
        deviation = max(deviation, error)

    def camera_timing(every: int) -> Timing:
        camera = WolfVLAEnv(image="on", camera_every=every, **kwargs)
        timing = Timing()
        while timing.steps < args.steps:
            timing.extend(run_episode(camera, policy, args.steps - timing.steps).timing)
        camera.close()
        return timing

    with_images = camera_timing(1)
    every_third = camera_timing(3)  # WOLF-VLA's default reads the frame at each refresh, every 3rd step

    median = np.median(bare.wall) / np.median(without.wall)
    wall = without.wall_rate() / bare.wall_rate()
    out.line(f"{FAMILY} {HORIZON} seed {SEED}, expert driving, {without.steps} control steps per setting")
    out.line(f"bare MuJoCo loop (15 x 2 ms)      {bare.rate():8.1f} control steps/s   "
             f"(replay deviates {deviation:.1e})")
    out.line(f"env.step, image off               {without.rate():8.1f} steps/s   "
             f"ratio {without.rate() / bare.rate():.2f}   (median step {median:.2f}, wall clock {wall:.2f})")
    out.line(f"env.step, ego camera 224 px       {with_images.wall_rate():8.1f} steps/s   "
             f"ratio {with_images.wall_rate() / bare.wall_rate():.2f}   (wall clock)")
    out.line(f"env.step, camera every 3rd step   {every_third.wall_rate():8.1f} steps/s   "
             f"ratio {every_third.wall_rate() / bare.wall_rate():.2f}   "
             f"({every_third.wall_rate() / with_images.wall_rate():.2f} x every step; wall clock)")
    out.line(f"(real time is {1 / env.world.control_period_s:.1f} steps/s)")
    out.write()


if __name__ == "__main__":
    main()
