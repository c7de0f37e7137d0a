"""Phases -> Crocoddyl action models: contact dynamics, costs, references.

One ``ProblemBuilder`` per robot. ``build(x0, phases)`` walks the phase list while
keeping the planned foot placements; every knot is 30 ms of Euler-integrated contact
forward dynamics (6D foot contacts in LOCAL_WORLD_ALIGNED), every touchdown a 6D
impulse model on both feet. The whole plan is one shooting problem: solving it step
by step, each step from where the last ended, failed on RH5 (without look-ahead the
first step ends with the CoM over the wrong foot and the second diverges), while the
whole horizon converges in 10-35 iterations from the kinematic guess (guess.py),
which is itself built phase after phase.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import crocoddyl
import numpy as np
import pinocchio as pin

from wolfvla.ocp import costs
from wolfvla.ocp.phases import FEET, CoMMove, DoubleSupport, FootPose, Hold, Phase, Step
from wolfvla.robot import rh5_constants as rh5
from wolfvla.robot.model import RobotModel
from wolfvla.robot.state import wrap_angle, yaw_of


@dataclass(frozen=True)
class OCPConfig:
    """Discretisation and physical margins of the problems.

    dt: knot duration (one camera frame at 33.33 Hz).
    mu: friction coefficient of the OCP's cones (below MuJoCo's 1.0).
    cop_box: CoP region (length, width) inside the 0.20 x 0.08 m support rectangle.
    torque_fraction: share of each effort limit the OCP may use; the rest is left to the
        feedback that tracks the plan in physics.
    position_margin: rad kept free at each joint limit; velocity_fraction likewise.
    stance_bias: single-support CoM target, from the feet midpoint toward the stance sole
        (0.7: with a midline target a prototype's plan kept the centre of pressure at the
        edge of the 8 cm wide foot and RH5 fell in physics; compare with
        ``benchmarks/ocp_robustness.py --config '{"stance_bias": 0.0}'``).
    contact_gains: Baumgarte gains (position, velocity) of the contact constraints.
    """

    dt: float = rh5.CONTROL_PERIOD_S
    mu: float = 0.7
    cop_box: tuple[float, float] = (0.14, 0.05)
    torque_fraction: float = 0.9
    position_margin: float = 0.05
    velocity_fraction: float = 0.9
    stance_bias: float = 0.7
    contact_gains: tuple[float, float] = (0.0, 50.0)
    posture: costs.PostureWeights = field(default_factory=costs.PostureWeights)


@dataclass
class Knot:
    """What the plan asks of one knot (kept with the trajectory for checks and plots)."""

    kind: str  # "running" or "impulse"
    contacts: tuple[str, ...]
    com_target: np.ndarray
    heading: float
    feet: dict[str, FootPose]  # planned sole placements (the swing foot's: where it left)
    swing: str | None = None
    swing_ref: pin.SE3 | None = None
    phase: int = 0


@dataclass
class Plan:
    """The shooting problem of a phase plan: running models (one per knot, touchdown
    impulses included), the terminal model, each knot's references, the final targets."""

    models: list
    terminal: object
    knots: list[Knot]
    guess_heading: np.ndarray  # planned base yaw of every state (len(models) + 1)
    guess_shift: np.ndarray  # planned base xy shift from x0 of every state
    final_feet: dict[str, FootPose]
    final_com: np.ndarray


def _smooth(s):
    s = np.clip(s, 0.0, 1.0)
    return s * s * (3.0 - 2.0 * s)


def swing_reference(start: FootPose, end: FootPose, clearance: float, s: float) -> pin.SE3:
    """Sole placement at phase fraction s in (0, 1]: lift, travel, lower.

    Going up a step the foot rises before it travels; going down it travels first, so
    the toe clears the riser either way.
    """
    dz = end.z - start.z
    if abs(dz) <= 1e-3:  # level: a smooth arc
        travel = _smooth(s)
        z = start.z + dz * travel + clearance * np.sin(np.pi * s)
    else:  # a stair: rise to above the higher level, travel, lower onto the new level
        top = max(start.z, end.z) + clearance
        if dz > 0:  # up: at full height before the toe reaches the riser
            lift, travel, lower = _smooth(s / 0.4), _smooth((s - 0.3) / 0.55), _smooth((s - 0.8) / 0.2)
        else:  # down: clear of the edge before going down
            lift, travel, lower = _smooth(s / 0.25), _smooth((s - 0.15) / 0.6), _smooth((s - 0.55) / 0.45)
        z = start.z + (top - start.z) * lift - (top - end.z) * lower
    x = start.x + (end.x - start.x) * travel
    y = start.y + (end.y - start.y) * travel
    dyaw = wrap_angle(end.yaw - start.yaw)
    yaw = start.yaw + dyaw * travel
    return pin.SE3(FootPose(x, y, z, yaw).rotation(), np.array([x, y, z]))


class ProblemBuilder:
    def __init__(self, robot: RobotModel, weights: dict[str, float] | None = None,
                 config: OCPConfig = OCPConfig()):
        self.robot = robot
        self.config = config
        self.weights = costs.check_weights(weights or {})
        self.model = robot.pin_model.copy()
        self.model.effortLimit = self.model.effortLimit * config.torque_fraction
        self.state = crocoddyl.StateMultibody(self.model)
        self.actuation = crocoddyl.ActuationModelFloatingBase(self.state)
        self.nu = self.actuation.nu
        if self.nu != self.model.nv - 6:
            raise ValueError("free flyer must be named root_joint for a floating-base actuation")
        self.foot_ids = {f: self.model.getFrameId(rh5.FEET_SITES[f]) for f in FEET}
        self.x_standing = np.r_[robot.standing_q, np.zeros(self.model.nv)]
        self.posture_wq, self.posture_wv = config.posture.vectors(robot.actuated_joints)
        nv = self.model.nv
        big = 1e10
        self.limit_lower = np.r_[[-big] * 6, robot.lower_position_limit + config.position_margin,
                                 [-big] * 6, -config.velocity_fraction * robot.velocity_limit]
        self.limit_upper = np.r_[[big] * 6, robot.upper_position_limit - config.position_margin,
                                 [big] * 6, config.velocity_fraction * robot.velocity_limit]
        assert self.limit_lower.shape == (2 * nv,)
        self.ik_data = self.model.createData()
        data = self.model.createData()
        pin.centerOfMass(self.model, data, robot.standing_q)
        pin.framesForwardKinematics(self.model, data, robot.standing_q)
        soles = np.mean([data.oMf[i].translation for i in self.foot_ids.values()], axis=0)
        self.standing_com_height = float(data.com[0][2] - soles[2])

    # -- feet ------------------------------------------------------------------------
    def feet_poses(self, q: np.ndarray) -> dict[str, FootPose]:
        data = self.model.createData()
        pin.framesForwardKinematics(self.model, data, q)
        out = {}
        for foot, fid in self.foot_ids.items():
            m = data.oMf[fid]
            out[foot] = FootPose(*(float(c) for c in m.translation), yaw=yaw_of(m.rotation))
        return out

    # -- references --------------------------------------------------------------------
    def posture_reference(self, heading: float) -> np.ndarray:
        x = self.x_standing.copy()
        x[3:7] = pin.Quaternion(pin.utils.rpyToMatrix(0.0, 0.0, heading)).coeffs()
        return x

    @staticmethod
    def heading_of(feet: dict[str, FootPose]) -> float:
        a, b = feet["left"].yaw, feet["right"].yaw
        return float(a + wrap_angle(b - a) / 2)

    def com_target(self, feet: dict[str, FootPose], toward: str | None, height: float) -> np.ndarray:
        mid = (feet["left"].position + feet["right"].position) / 2
        target = mid.copy()
        if toward is not None:
            target[:2] = mid[:2] + self.config.stance_bias * (feet[toward].position[:2] - mid[:2])
        target[2] = mid[2] + height
        return target

    # -- action models -------------------------------------------------------------------
    def _contacts(self, feet: dict[str, FootPose], support: tuple[str, ...]):
        contacts = crocoddyl.ContactModelMultiple(self.state, self.nu)
        for foot in support:
            pose = feet[foot]
            contacts.addContact(
                f"contact/{foot}",
                crocoddyl.ContactModel6D(self.state, self.foot_ids[foot],
                                         pin.SE3(pose.rotation(), pose.position),
                                         pin.LOCAL_WORLD_ALIGNED, self.nu,
                                         np.array(self.config.contact_gains)),
            )
        return contacts

    def running_model(self, feet: dict[str, FootPose], support: tuple[str, ...], com: np.ndarray,
                      heading: float, swing: str | None = None, swing_ref: pin.SE3 | None = None,
                      dt: float | None = None, final: bool = False, com_move: bool = False):
        w, st, nu = self.weights, self.state, self.nu
        c = crocoddyl.CostModelSum(st, nu)
        xref = self.posture_reference(heading)
        c.addCost("com", costs.cost_com(st, com, nu), w["com_move"] if com_move else w["com"])
        if swing is not None:
            c.addCost(f"foot/{swing}", costs.cost_foot(st, self.foot_ids[swing], swing_ref, nu), w["foot"])
        c.addCost("torque", costs.cost_torque(st, nu), w["torque"])
        c.addCost("posture", costs.cost_posture(st, xref, self.posture_wq, nu), w["posture"])
        c.addCost("velocity", costs.cost_velocity(st, xref, self.posture_wv, nu),
                  w["final_velocity"] if final else w["velocity"])
        c.addCost("joint_limits", costs.cost_joint_limits(st, self.limit_lower, self.limit_upper, nu),
                  w["joint_limits"])
        for foot in support:
            fid = self.foot_ids[foot]
            c.addCost(f"wrench_cone/{foot}", costs.cost_wrench_cone(
                st, fid, feet[foot].yaw, self.config.mu, self.config.cop_box, nu), w["wrench_cone"])
            c.addCost(f"contact_moment/{foot}", costs.cost_contact_moment(st, fid, nu), w["contact_moment"])
        dam = crocoddyl.DifferentialActionModelContactFwdDynamics(
            st, self.actuation, self._contacts(feet, support), c, 0.0, True)
        model = crocoddyl.IntegratedActionModelEuler(dam, self.config.dt if dt is None else dt)
        effort = self.model.effortLimit[6:]
        model.u_lb, model.u_ub = -effort, effort
        return model

    def impulse_model(self, feet: dict[str, FootPose], landing: str, heading: float):
        """Touchdown of ``landing``: an impulse on both feet, the landing sole at its target."""
        st = self.state
        impulses = crocoddyl.ImpulseModelMultiple(st)
        for foot in FEET:
            impulses.addImpulse(f"impulse/{foot}", crocoddyl.ImpulseModel6D(
                st, self.foot_ids[foot], pin.LOCAL_WORLD_ALIGNED))
        c = crocoddyl.CostModelSum(st, 0)
        pose = feet[landing]
        c.addCost(f"touchdown/{landing}", costs.cost_foot(
            st, self.foot_ids[landing], pin.SE3(pose.rotation(), pose.position), 0), self.weights["touchdown"])
        xref = self.posture_reference(heading)
        c.addCost("posture", costs.cost_posture(st, xref, self.posture_wq, 0), self.weights["posture"])
        model = crocoddyl.ActionModelImpulseFwdDynamics(st, impulses, c)
        model.JMinvJt_damping = 1e-12
        model.r_coeff = 0.0
        return model

    # -- phases -> problem --------------------------------------------------------------------
    def build(self, x0: np.ndarray, phases: list[Phase]) -> Plan:
        """Action models of the whole plan, in time order, with their references."""
        if not phases:
            raise ValueError("a plan needs at least one phase")
        feet = self.feet_poses(x0[: self.model.nq])
        start_mid = (feet["left"].position + feet["right"].position)[:2] / 2
        height = self.standing_com_height
        models, knots, headings, shifts = [], [], [], []

        def mid_shift(fs):
            return (fs["left"].position + fs["right"].position)[:2] / 2 - start_mid

        data = self.model.createData()
        previous_com = pin.centerOfMass(self.model, data, x0[: self.model.nq]).copy()

        def add(model, knot, shift):
            models.append(model)
            knots.append(knot)
            headings.append(knot.heading)
            shifts.append(shift)

        for index, phase in enumerate(phases):
            following = phases[index + 1] if index + 1 < len(phases) else None
            toward = following.stance if isinstance(following, Step) else None
            if isinstance(phase, (DoubleSupport, Hold)):
                if isinstance(phase, DoubleSupport) and phase.com_height is not None:
                    height = phase.com_height
                com = self.com_target(feet, None if isinstance(phase, Hold) else toward, height)
                heading = self.heading_of(feet)
                moving = isinstance(phase, CoMMove)
                for k in range(phase.knots):
                    # a CoM move (a squat) tracks a smooth path to its phase-end target,
                    # firmly: reaching the height is the task
                    target = com
                    if moving:
                        target = previous_com + (com - previous_com) * _smooth((k + 1) / phase.knots)
                    add(self.running_model(feet, FEET, target, heading, com_move=moving),
                        Knot("running", FEET, com, heading, dict(feet), phase=index), mid_shift(feet))
                previous_com = com
            elif isinstance(phase, Step):
                start, end = feet[phase.swing], phase.target
                after = {**feet, phase.swing: end}
                com = self.com_target(after, phase.stance, height)
                com[2] = (self.com_target(feet, None, height)[2] + self.com_target(after, None, height)[2]) / 2
                for k in range(phase.knots):
                    s = (k + 1) / phase.knots
                    ref = swing_reference(start, end, phase.clearance, s)
                    heading = self.heading_of({**feet, phase.swing: FootPose(0, 0, 0, yaw_of(ref.rotation))})
                    add(self.running_model(feet, (phase.stance,), com, heading, swing=phase.swing, swing_ref=ref),
                        Knot("running", (phase.stance,), com, heading, dict(feet), phase.swing, ref, index),
                        mid_shift(feet) + (end.position[:2] - start.position[:2]) * s / 2)
                feet = after
                heading = self.heading_of(feet)
                add(self.impulse_model(feet, phase.swing, heading),
                    Knot("impulse", FEET, com, heading, dict(feet), phase.swing, None, index), mid_shift(feet))
                previous_com = com
            else:
                raise TypeError(f"unknown phase {phase!r}")
        com = self.com_target(feet, None, height)
        heading = self.heading_of(feet)
        terminal = self.running_model(feet, FEET, com, heading, final=True)
        return Plan(models, terminal, knots, np.array(headings + [heading]),
                    np.array(shifts + [mid_shift(feet)]), feet, com)
