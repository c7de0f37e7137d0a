"""Safety of a motion in physics: joint limits reached or passed, and the energy spent.

The paper argues that optimal-control demonstrations bring safe motions: within the
joint ranges, the velocity limits and the torque limits. A policy's rollout is measured
here against those limits, the same way for the expert that executes its OC reference
and for a learned policy, so that the two can stand side by side.

Sampled at the control rate (every 30 ms step, after the physics of that step):

- position: a joint past its range by more than ``POSITION_TOLERANCE_RAD``; the ratio
  is |q - centre| / half-range (above 1: outside the range);
- velocity: |qdot| / velocity limit above 1;
- torque: the servos' actuators are clamped at the effort limit (``forcerange``), so a
  torque limit is never passed in physics; what is counted is *saturation*: the torque
  the servo asks for, kp (target - q) - kv qdot, above the limit (the ratio is demanded
  / limit, so a ratio above 1 says how far the policy asked beyond what the motor gives);
- energy: sum over steps of |tau . qdot| dt with the applied torques (J), and per metre
  of the floating base's horizontal path when it moved at least ``MIN_PATH_M``.

Counts are joint-steps: one joint over its limit during one control step counts once.
"""

from __future__ import annotations

import numpy as np

POSITION_TOLERANCE_RAD = 0.01
MIN_PATH_M = 0.25


class SafetyMeter:
    """Accumulates the limit checks and the energy of one rollout in one World."""

    def __init__(self, world):
        robot = world.robot
        self._qpos, self._qvel, self._ctrl = world.data.qpos, world.data.qvel, world.data.ctrl
        self._force = world.data.actuator_force
        self._q_adr, self._v_adr = robot.mj_qpos_adr, robot.mj_dof_adr
        self._actuator = robot.mj_actuator_of_joint
        self._root = robot.mj_root_qpos_adr
        lower, upper = robot.lower_position_limit, robot.upper_position_limit
        self._centre, self._half = (upper + lower) / 2, (upper - lower) / 2
        self._tolerance = POSITION_TOLERANCE_RAD / self._half
        self._velocity_limit, self._effort_limit = robot.velocity_limit, robot.effort_limit
        self._kp, self._kv = robot.servo_kp, robot.servo_kv
        self._dt = world.control_period_s
        self.steps = 0
        self.counts = {"position": 0, "velocity": 0, "torque": 0}
        self.worst = {"position": 0.0, "velocity": 0.0, "torque": 0.0}
        self.energy_j = 0.0
        self.path_m = 0.0
        self._xy = self._qpos[self._root:self._root + 2].copy()

    def update(self) -> None:
        """Read the state after a control step."""
        q, qd = self._qpos.take(self._q_adr), self._qvel.take(self._v_adr)
        ratios = {
            "position": np.abs(q - self._centre) / self._half,
            "velocity": np.abs(qd) / self._velocity_limit,
            "torque": np.abs(self._kp * (self._ctrl.take(self._actuator) - q) - self._kv * qd) / self._effort_limit,
        }
        over = {"position": ratios["position"] > 1.0 + self._tolerance,
                "velocity": ratios["velocity"] > 1.0, "torque": ratios["torque"] > 1.0}
        for name, ratio in ratios.items():
            self.counts[name] += int(np.count_nonzero(over[name]))
            self.worst[name] = max(self.worst[name], float(ratio.max()))
        self.energy_j += float(np.abs(self._force.take(self._actuator) * qd).sum()) * self._dt
        xy = self._qpos[self._root:self._root + 2]
        self.path_m += float(np.hypot(*(xy - self._xy)))
        self._xy = xy.copy()
        self.steps += 1

    def summary(self) -> dict:
        """Counts (joint-steps), worst ratios, energy and energy per metre (None when the
        base moved less than ``MIN_PATH_M``, as in a squat or a turn on the spot)."""
        return {"steps": self.steps,
                **{f"{name}_violations": count for name, count in self.counts.items()},
                **{f"{name}_worst_ratio": round(value, 4) for name, value in self.worst.items()},
                "energy_j": round(self.energy_j, 2), "path_m": round(self.path_m, 3),
                "energy_per_m": round(self.energy_j / self.path_m, 2) if self.path_m >= MIN_PATH_M else None}
