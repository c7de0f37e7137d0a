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
    """Records what the checks need at every control step of one rollout in one World
    (a few index reads: it sits in the environment's step) and checks it all at once in
    ``summary``."""

    def __init__(self, world):
        robot = world.robot
        self._qpos, self._qvel, self._ctrl = world.data.qpos, world.data.qvel, world.data.ctrl
        self._force = world.data.actuator_force
        self._q_adr, self._v_adr = robot.mj_qpos_adr, robot.mj_dof_adr
        self._actuator = robot.mj_actuator_of_joint
        self._root = robot.mj_root_qpos_adr
        self._robot = robot
        self._dt = world.control_period_s
        self._start_xy = self._qpos[self._root:self._root + 2].copy()
        self._rows: dict[str, list[np.ndarray]] = {"q": [], "qd": [], "ctrl": [], "force": [], "xy": []}

    @property
    def steps(self) -> int:
        return len(self._rows["q"])

    def update(self) -> None:
        """Read the state after a control step."""
        rows = self._rows
        rows["q"].append(self._qpos.take(self._q_adr))
        rows["qd"].append(self._qvel.take(self._v_adr))
        rows["ctrl"].append(self._ctrl.take(self._actuator))
        rows["force"].append(self._force.take(self._actuator))
        rows["xy"].append(self._qpos[self._root:self._root + 2].copy())

    def summary(self) -> dict:
        """Counts (joint-steps), worst ratios, energy and energy per metre (None when the
        base moved less than ``MIN_PATH_M``, as in a squat or a turn on the spot)."""
        robot = self._robot
        n = len(robot.actuated_joints)
        q, qd, ctrl, force = (np.array(self._rows[k]).reshape(-1, n) for k in ("q", "qd", "ctrl", "force"))
        lower, upper = robot.lower_position_limit, robot.upper_position_limit
        centre, half = (upper + lower) / 2, (upper - lower) / 2
        ratios = {
            "position": np.abs(q - centre) / half,
            "velocity": np.abs(qd) / robot.velocity_limit,
            "torque": np.abs(robot.servo_kp * (ctrl - q) - robot.servo_kv * qd) / robot.effort_limit,
        }
        bounds = {"position": 1.0 + POSITION_TOLERANCE_RAD / half, "velocity": 1.0, "torque": 1.0}
        xy = np.vstack([self._start_xy, *self._rows["xy"]])
        energy_j = float(np.abs(force * qd).sum()) * self._dt
        path_m = float(np.hypot(*np.diff(xy, axis=0).T).sum())
        return {"steps": self.steps,
                **{f"{name}_violations": int(np.count_nonzero(r > bounds[name])) for name, r in ratios.items()},
                **{f"{name}_worst_ratio": round(float(r.max(initial=0.0)), 4) for name, r in ratios.items()},
                "energy_j": round(energy_j, 2), "path_m": round(path_m, 3),
                "energy_per_m": round(energy_j / path_m, 2) if path_m >= MIN_PATH_M else None}
