"""Execute a trajectory in MuJoCo physics and record what the dataset needs.

Modes:
  expert     closed loop: the OC feedback law through the servos (``expert.py``)
  replay     open loop: the planned positions plus the planned torques as servo
             feed-forward, no feedback (RH5 falls: tests/sim/test_execution.py)
  kinematic  no physics: qpos set to the plan (previews, figures)

At each 30 ms control step the recorder stores, *before* acting: the time, the state
(q 32 + v 31, Pinocchio's convention), the ego image, and the action of
``action.py`` (delta joint targets relative to the measured joints). With
``target_noise`` > 0 the executed targets get Gaussian noise while the recorded action
stays the expert's clean action at the visited state (DART demonstrations). With an
``actor`` someone else chooses the executed targets (DAgger's learner,
``wolfvla.dagger``) while the recorded action still is the expert's: its label. With
``start_knot`` the run starts part-way through the plan (the label-quality measurement
restores a visited state there); with a ``clock`` the expert tracks the knot it names
at each step instead of the step's own (DAgger's nearest-phase labels).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import mujoco
import numpy as np

from wolfvla.ocp.feasibility import terrain_from_dict
from wolfvla.robot import rh5_constants as rh5
from wolfvla.robot.model import RobotModel
from wolfvla.robot.state import pinocchio_to_mujoco
from wolfvla.sim.action import action_from_targets
from wolfvla.sim.expert import FeedbackExpert
from wolfvla.sim.falls import FallCriteria
from wolfvla.sim.render import ChaseCamera, EgoCamera
from wolfvla.sim.world import World
from wolfvla.trajectory import Trajectory

MODES = ("expert", "replay", "kinematic")


@dataclass(frozen=True)
class ExecutionConfig:
    """mode: expert | replay | kinematic. gain_scale multiplies K. target_noise: std [rad]
    of the noise on executed targets (DART), drawn from noise_seed. render: ego frames;
    chase: third-person frames too. extra_steps: control steps held at the final knot
    after the plan ends (the robot must stay up)."""

    mode: str = "expert"
    gain_scale: float = 1.0
    target_noise: float = 0.0
    noise_seed: int = 0
    render: bool = False
    chase: bool = False
    extra_steps: int = 0
    stop_on_fall: bool = True
    max_base_error_m: float = 0.05  # acceptance: base within this of the plan
    final_error_m: float = 0.05  # acceptance: feet midpoint within this of the plan's end
    falls: FallCriteria = field(default_factory=FallCriteria)

    def __post_init__(self):
        if self.mode not in MODES:
            raise ValueError(f"unknown execution mode {self.mode!r}; modes are {MODES}")
        if self.target_noise < 0 or self.extra_steps < 0:
            raise ValueError("target_noise and extra_steps must be >= 0")


@dataclass
class Episode:
    """One execution, one row per control step."""

    t: np.ndarray  # (T,)
    state: np.ndarray  # (T, 63)
    action: np.ndarray  # (T, 25) recorded (clean) actions
    executed_targets: np.ndarray  # (T, 25)
    base_error: np.ndarray  # (T,) base position minus plan [m]
    images: np.ndarray | None  # (T, 224, 224, 3) uint8
    chase: np.ndarray | None
    final_state: np.ndarray  # (63,) after the last step
    report: dict

    @property
    def frames(self) -> int:
        return len(self.t)


def recovered(report: dict, max_base_error_m: float = 0.15, final_error_m: float = 0.10) -> bool:
    """A perturbed rollout counts when the expert stayed up and brought the robot back
    near the plan (its labels are then those of an expert that recovered)."""
    return (not report["fell"] and report["max_base_error_m"] <= max_base_error_m
            and report["final_target_error_m"] <= final_error_m)


def _ground_height(terrain, x: float, y: float) -> float:
    return float(terrain.height(np.array([x]), np.array([y]))[0])


def execute(traj: Trajectory, robot: RobotModel, config: ExecutionConfig = ExecutionConfig(),
            start: tuple[np.ndarray, np.ndarray] | None = None, actor=None, start_knot: int = 0,
            clock=None) -> Episode:
    """Run the trajectory in ``robot``'s MuJoCo model (build it with the scene's stairs).

    start: (q, v) to start from instead of the plan's state at ``start_knot`` (a perturbed
    start, a restored visited state).
    actor: ``actor(k, q, v, image, expert_targets) -> joint targets`` executed instead of
    the expert's (``image``: the ego frame, None without ``render``); the recorded action
    stays the expert's at the visited state. Not with the kinematic mode.
    start_knot: the first step's knot; the run covers steps start_knot .. knots +
    extra_steps - 1 (times and base errors are the plan's at those knots), and is
    accepted when it ran all of them.
    clock: ``clock(k, q, v) -> knot`` the expert tracks at step k (default: k, the time
    index); the base error and the fall stay measured against the plan at step k."""
    if actor is not None and config.mode == "kinematic":
        raise ValueError("an actor needs physics; the kinematic mode only sets positions")
    if not 0 <= start_knot < traj.knots + config.extra_steps:
        raise ValueError(f"start_knot {start_knot} is outside the run's steps 0..{traj.knots + config.extra_steps - 1}")
    world = World(robot)
    first = min(start_knot, traj.knots)
    world.reset(*(start if start is not None else (traj.q[first], traj.v[first])))
    expert = FeedbackExpert(robot, traj, gain_scale=0.0 if config.mode == "replay" else config.gain_scale)
    terrain = terrain_from_dict(traj.terrain)
    rng = np.random.default_rng(config.noise_seed)
    ego = EgoCamera(world.model) if config.render else None
    chase = ChaseCamera(world.model) if config.chase else None
    steps = traj.knots + config.extra_steps
    rows = {"t": [], "state": [], "action": [], "targets": [], "error": [], "images": [], "chase": []}
    physics_s = render_s = chase_s = 0.0
    fell_at = None
    for k in range(start_knot, steps):
        q, v = world.state()
        if config.mode == "kinematic":
            knot = min(k, traj.knots)
            q, v = traj.q[knot], traj.v[knot]
            pinocchio_to_mujoco(robot, q, v, world.data.qpos, world.data.qvel)
            mujoco.mj_forward(world.model, world.data)
        start = time.perf_counter()
        if ego is not None:
            rows["images"].append(ego.render(world.data))
        render_s += time.perf_counter() - start
        start = time.perf_counter()
        if chase is not None:
            rows["chase"].append(chase.render(world.data))
        chase_s += time.perf_counter() - start
        if config.mode == "kinematic":
            targets = traj.q[min(k + 1, traj.knots), 7:]
        else:
            targets = expert.joint_targets(k if clock is None else clock(k, q, v), q, v)
        rows["t"].append(k * traj.dt)
        rows["state"].append(np.r_[q, v])
        rows["action"].append(action_from_targets(targets, q[7:]))
        if actor is not None:
            targets = actor(k, q, v, rows["images"][-1] if ego is not None else None, targets)
        executed = targets + (rng.normal(scale=config.target_noise, size=targets.shape)
                              if config.target_noise > 0 else 0.0)
        rows["targets"].append(executed)
        start = time.perf_counter()
        if config.mode == "kinematic":
            world.data.time += traj.dt
        else:
            world.step(executed)
        physics_s += time.perf_counter() - start
        q_next, _ = (world.state() if config.mode != "kinematic"
                     else (traj.q[min(k + 1, traj.knots)], None))
        plan_next = traj.q[min(k + 1, traj.knots)]
        rows["error"].append(float(np.linalg.norm(q_next[:3] - plan_next[:3])))
        if fell_at is None and config.falls.fallen(q_next, _ground_height(terrain, q_next[0], q_next[1])):
            fell_at = k
            if config.stop_on_fall:
                break
    q_end, v_end = world.state() if config.mode != "kinematic" else (traj.q[-1], traj.v[-1])
    for camera in (ego, chase):
        if camera is not None:
            camera.close()
    report = _report(traj, robot, world, rows, q_end, fell_at, physics_s, render_s, config, steps - start_knot)
    report["chase_render_s"] = round(chase_s, 3)
    return Episode(
        t=np.array(rows["t"]), state=np.array(rows["state"]), action=np.array(rows["action"]),
        executed_targets=np.array(rows["targets"]), base_error=np.array(rows["error"]),
        images=np.array(rows["images"]) if rows["images"] else None,
        chase=np.array(rows["chase"]) if rows["chase"] else None,
        final_state=np.r_[q_end, v_end], report=report,
    )


def _report(traj, robot, world, rows, q_end, fell_at, physics_s, render_s, config, planned_steps) -> dict:
    import pinocchio as pin

    model = robot.pin_model
    data = model.createData()
    pin.framesForwardKinematics(model, data, q_end)
    soles = np.array([data.oMf[model.getFrameId(rh5.FEET_SITES[f])].translation for f in ("left", "right")])
    planned = traj.feet_ref[-1, :, :3]
    final_error = float(np.linalg.norm(soles.mean(axis=0)[:2] - planned.mean(axis=0)[:2]))
    sim_s = len(rows["t"]) * traj.dt
    frames = len(rows["images"])
    errors = np.array(rows["error"]) if rows["error"] else np.zeros(1)
    fell = fell_at is not None
    report = {
        "trajectory": traj.id, "family": traj.family, "mode": config.mode,
        "fell": fell, "fall_step": fell_at, "steps": len(rows["t"]),
        "max_base_error_m": round(float(errors.max()), 5), "mean_base_error_m": round(float(errors.mean()), 5),
        "final_target_error_m": round(final_error, 5),
        "final_sole_heights_m": [round(float(z), 4) for z in soles[:, 2]],
        "frames": frames,
        "render_fps": round(frames / render_s, 1) if frames and render_s > 0 else None,
        "realtime_factor": round(sim_s / physics_s, 2) if physics_s > 0 else None,
        "realtime_factor_with_rendering": round(sim_s / (physics_s + render_s), 2) if physics_s > 0 else None,
        # render_fps and realtime_factor_with_rendering count the ego camera only
        "target_noise": config.target_noise, "simulator_warnings": world.warnings(),
    }
    report["accepted"] = bool(
        not fell and report["max_base_error_m"] <= config.max_base_error_m
        and final_error <= config.final_error_m and not report["simulator_warnings"]
        and len(rows["t"]) == planned_steps
    )
    return report


def scene_robot(traj: Trajectory, scene=None) -> tuple[RobotModel, "SceneSpec"]:
    """The robot in the given scene, or in a default scene consistent with the trajectory.

    The stairs of the scene must be the stairs the trajectory was planned on.
    """
    from wolfvla.scene.mjcf import build_robot
    from wolfvla.scene.tasks import scene_for_params

    if scene is None:
        scene = scene_for_params(traj.family, traj.params, seed=traj.seed)
    planned = traj.terrain or None
    built = scene.staircase.to_dict() if scene.staircase is not None else None
    if planned != built:
        raise ValueError(f"the scene's stairs {built} differ from the stairs the trajectory was "
                         f"planned on {planned}")
    return build_robot(scene), scene
