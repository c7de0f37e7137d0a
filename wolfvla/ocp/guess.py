"""Kinematic initial guesses: whole-body inverse kinematics along the plan's references.

Starting Box-FDDP from a standing guess makes the first iterations pay for the whole
swing-foot and CoM error (initial costs of 1e6 on a step); starting from a guess that
already moves the feet and the CoM as planned leaves the solver the dynamics only.
Each knot solves a damped least-squares IK: support feet held, swing foot on its
reference, CoM (smoothly interpolated toward each phase's target), base upright and
turned to the planned heading, joints near the standing posture.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from wolfvla.ocp.builder import Plan, ProblemBuilder, _smooth


def _ik(builder: ProblemBuilder, q: np.ndarray, feet_targets: dict[str, pin.SE3], com: np.ndarray,
        heading: float, iterations: int = 6, damping: float = 1e-4) -> np.ndarray:
    model, data = builder.model, builder.ik_data
    q_post = builder.posture_reference(heading)[: model.nq]
    rot_ref = pin.utils.rpyToMatrix(0.0, 0.0, heading)
    base_w = 1.0
    post_w = 1e-2
    for _ in range(iterations):
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        rows, errs = [], []
        for foot, target in feet_targets.items():
            fid = builder.foot_ids[foot]
            err = pin.log6(data.oMf[fid].actInv(target)).vector
            jac = pin.getFrameJacobian(model, data, fid, pin.LOCAL)
            rows.append(jac)
            errs.append(err)
        com_now = pin.centerOfMass(model, data, q)
        jcom = pin.jacobianCenterOfMass(model, data, q)
        rows.append(jcom)
        errs.append(com - com_now)
        # base orientation upright at the planned heading
        rot = data.oMi[1].rotation
        rows.append(base_w * np.hstack([np.zeros((3, 3)), np.eye(3), np.zeros((3, model.nv - 6))]))
        errs.append(base_w * pin.log3(rot.T @ rot_ref))
        # posture of the joints
        rows.append(post_w * np.hstack([np.zeros((model.nv - 6, 6)), np.eye(model.nv - 6)]))
        errs.append(post_w * (q_post[7:] - q[7:]))
        a = np.vstack(rows)
        e = np.concatenate(errs)
        dq = np.linalg.solve(a.T @ a + damping * np.eye(model.nv), a.T @ e)
        q = pin.integrate(model, q, dq)
        q[7:] = np.clip(q[7:], builder.limit_lower[6:model.nv], builder.limit_upper[6:model.nv])
    return q


def kinematic_guess(builder: ProblemBuilder, x0: np.ndarray, plan: Plan) -> list[np.ndarray]:
    """States (len(models) + 1) that follow the plan's foot and CoM references."""
    model = builder.model
    nq, dt = model.nq, builder.config.dt
    data = builder.ik_data
    q = x0[:nq].copy()
    com_start = pin.centerOfMass(model, data, q).copy()
    qs = [q.copy()]
    # the CoM moves smoothly from each phase's target to the next one's
    running = [k for k in plan.knots if k.kind == "running"]
    phase_length = {p: sum(1 for k in running if k.phase == p) for p in {k.phase for k in running}}
    com_from, position, previous = com_start, 0, None
    for knot in plan.knots:
        if knot.kind == "impulse":
            qs.append(q.copy())
            continue
        if previous is not None and knot.phase != previous.phase:
            com_from, position = previous.com_target, 0
        position += 1
        previous = knot
        com = com_from + (knot.com_target - com_from) * _smooth(position / phase_length[knot.phase])
        targets = {f: pin.SE3(p.rotation(), p.position) for f, p in knot.feet.items() if f in knot.contacts}
        if knot.swing is not None and knot.swing_ref is not None:
            targets[knot.swing] = knot.swing_ref
        q = _ik(builder, q, targets, com, knot.heading)
        qs.append(q.copy())
    xs = []
    for k, q in enumerate(qs):
        nxt = qs[min(k + 1, len(qs) - 1)]
        v = pin.difference(model, q, nxt) / dt if k + 1 < len(qs) else np.zeros(model.nv)
        xs.append(np.r_[q, v])
    xs[0] = x0.copy()
    xs[-1][nq:] = 0.0
    return xs

