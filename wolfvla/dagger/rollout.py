"""One DAgger episode: the learner drives (the expert with probability beta), the expert
labels every visited state, and a fall cuts the episode before it started, as does the
first frame farther from the plan than ``DaggerConfig.max_phase_distance_m``; the frames
after the plan's end are left out unless ``DaggerConfig.label_after_end``. The plan's end
is the labels' end: its last step by time with time-index labels; with nearest-phase
labels the first step whose label knot is the plan's last, so a learner that lags keeps
its labels until it has done the motion (``plan_end_frame``).

The episode runs through ``wolfvla.sim.execute`` with ``MixedActor`` as its actor, so the
expert's label at a state is computed exactly as generation computes its demonstrations
(``FeedbackExpert`` at the step's knot, from the measured state): with beta = 1 an episode
is the expert's own rollout from the same start. With ``label_knot = "nearest"`` the
expert's knot is a ``PhaseClock``'s instead (``wolfvla.dagger.label_quality``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from wolfvla.dagger.config import DaggerConfig, FallCut
from wolfvla.dagger.learner import MixedActor
from wolfvla.sim.execute import Episode, ExecutionConfig, execute
from wolfvla.sim.falls import FallCriteria
from wolfvla.task.start import perturbed_start
from wolfvla.trajectory import Trajectory


@dataclass
class DaggerEpisode:
    """The kept frames (``episode`` cut before a fall) and what happened."""

    episode: Episode
    kept: int  # frames kept (up to the plan's end, ``plan_end_frame``, or all with label_after_end)
    fell: bool
    fall_step: int | None
    expert_steps: list[bool]
    start: dict
    label_knots: list[int] | None = None  # the expert's knot at each step (None: the step's own)
    far_cut_frames: int = 0  # frames the far-from-the-plan cut removed (max_phase_distance_m)

    @property
    def arrays(self) -> dict:
        """What the dataset stores: states, the expert's labels, ego frames (kept frames)."""
        e, n = self.episode, self.kept
        return {"state": e.state[:n], "action": e.action[:n], "images": e.images[:n]}

    @property
    def label_shift(self) -> float:
        """Mean |label knot - step| over the kept frames (0 with time-index labels)."""
        if not self.label_knots or not self.kept:
            return 0.0
        return float(np.mean(np.abs(np.array(self.label_knots[:self.kept]) - np.arange(self.kept))))

    @property
    def learner_share(self) -> float:
        steps = self.expert_steps[:self.kept]
        return float(1.0 - np.mean(steps)) if steps else 0.0


def fall_start(state: np.ndarray, traj: Trajectory, fall_step: int, cut: FallCut, ground) -> int:
    """The first frame of the trailing run, up to the detection at ``fall_step``, in which
    the robot is no longer upright (``FallCut``); frames before it are kept."""
    tilt = FallCriteria().tilt_deg
    start = fall_step + 1
    for k in range(fall_step, -1, -1):
        q = state[k, :32]
        plan = traj.q[min(k, traj.knots)]
        sunk = (plan[2] - ground(plan[0], plan[1])) - (q[2] - ground(q[0], q[1]))
        if tilt(q) <= cut.upright_tilt_deg and sunk <= cut.sink_m:
            break
        start = k
    return start


def first_far_frame(state: np.ndarray, traj: Trajectory, knots: np.ndarray, limit_m: float) -> int:
    """The first frame whose phase distance to the plan at its label's knot (``knots``,
    one per frame) exceeds ``limit_m``; ``len(state)`` when none does."""
    from wolfvla.dagger.label_quality import phase_distance

    for k, (q, knot) in enumerate(zip(state[:, :32], knots)):
        if phase_distance(traj, np.asarray(q, dtype=float), np.array([int(knot)]))[0] > limit_m:
            return k
    return len(state)


def plan_end_frame(label_knots: list[int] | None, knots: int) -> int:
    """Frames up to and including the first labelled with the plan's last knot: ``knots``
    with time-index labels (frame k is step k, the plan's steps 0..knots-1); with a phase
    clock's labels (``label_knots``) one past the first frame at the last knot, or every
    frame when the learner never got there."""
    if label_knots is None:
        return knots
    at_end = np.flatnonzero(np.asarray(label_knots) >= knots - 1)
    return int(at_end[0]) + 1 if at_end.size else len(label_knots)


def after_end_steps(traj: Trajectory, config: DaggerConfig) -> int:
    """Control steps run after the plan's end: the episode lasts
    ``int(time_limit_factor * knots) + extra_steps`` steps, as an exam's does."""
    return int(config.time_limit_factor * traj.knots) - traj.knots + config.extra_steps


def dagger_episode(policy, traj: Trajectory, robot, instruction: str, config: DaggerConfig,
                   seed: int) -> DaggerEpisode:
    """Roll the learner out on the plan ``traj`` in ``robot``'s scene from a start drawn
    from ``seed``; ``instruction`` is what the learner reads (and the dataset records)."""
    from wolfvla.ocp.feasibility import terrain_from_dict
    from wolfvla.scene.seeds import derive_seed

    q0, offsets = perturbed_start(robot, traj.q[0], np.random.default_rng([seed, 7]), config.start)
    actor = MixedActor(policy, instruction, config.beta, config.beta_mode, derive_seed(seed, "beta"),
                       sampling_seed=seed)
    execution = ExecutionConfig(render=True, target_noise=config.target_noise,
                                noise_seed=derive_seed(seed, "noise"), extra_steps=after_end_steps(traj, config))
    clock = None
    if config.label_knot == "nearest":
        from wolfvla.dagger.label_quality import PhaseClock

        clock = PhaseClock(traj, config.label_window)
    episode = execute(traj, robot, execution, start=(q0, np.zeros(robot.pin_model.nv)), actor=actor, clock=clock)
    fall_step = episode.report["fall_step"]
    kept = episode.frames
    if fall_step is not None:
        terrain = terrain_from_dict(traj.terrain)

        def ground(x, y):
            return float(terrain.height(np.array([x]), np.array([y]))[0])

        kept = fall_start(episode.state, traj, fall_step, config.fall, ground)
    if not config.label_after_end:
        kept = min(kept, plan_end_frame(clock.knots if clock is not None else None, traj.knots))
    before_far_cut = kept
    if np.isfinite(config.max_phase_distance_m):
        knots = np.array(clock.knots) if clock is not None else np.minimum(np.arange(episode.frames), traj.knots - 1)
        kept = min(kept, first_far_frame(episode.state[:kept], traj, knots[:kept], config.max_phase_distance_m))
    return DaggerEpisode(episode, kept, fall_step is not None, fall_step, actor.expert_steps, offsets,
                         clock.knots if clock is not None else None, before_far_cut - kept)
