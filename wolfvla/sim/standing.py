"""Holding the standing posture with the joint servos.

The servo target of each joint is the standing angle plus the static torque that
joint needs, divided by its stiffness (tau = kp (target - q) at rest), so the
servos carry the robot's weight at the standing posture instead of sagging.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from wolfvla.dynamics import static_standing_torques
from wolfvla.sim.falls import FallCriteria
from wolfvla.sim.world import World


def standing_joint_targets(world: World, q: np.ndarray | None = None) -> np.ndarray:
    """Servo targets (25) that hold configuration q (default: the keyframe)."""
    robot = world.robot
    q = robot.standing_q if q is None else q
    tau, _ = static_standing_torques(robot.pin_model, q)
    return q[7:] + tau / robot.servo_kp


@dataclass
class StandingLog:
    """What a standing run recorded, one row per control period."""

    t: list[float] = field(default_factory=list)
    base_height: list[float] = field(default_factory=list)
    com: list[np.ndarray] = field(default_factory=list)
    fell: bool = False

    def summary(self) -> dict:
        h = np.asarray(self.base_height)
        return {
            "duration_s": float(self.t[-1]) if self.t else 0.0,
            "base_height_start_m": float(h[0]),
            "base_height_drift_m": float(np.max(np.abs(h - h[0]))),
            "fell": self.fell,
        }


def stand(world: World, duration_s: float, on_step=None,
          falls: FallCriteria = FallCriteria()) -> StandingLog:
    """Run the standing servos for ``duration_s``; ``on_step(world)`` after every period."""
    targets = standing_joint_targets(world)
    log = StandingLog()
    steps = int(round(duration_s / world.control_period_s))
    for _ in range(steps):
        world.step(targets)
        q, _ = world.state()
        log.t.append(world.time)
        log.base_height.append(float(q[2]))
        log.com.append(world.com())
        log.fell = log.fell or falls.fallen(q)
        if on_step is not None:
            on_step(world)
    return log


__all__ = ["StandingLog", "stand", "standing_joint_targets"]
