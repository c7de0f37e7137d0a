"""The one model file, read by Pinocchio and by MuJoCo, describes the same robot."""

from __future__ import annotations

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from wolfvla.dynamics import mujoco_dynamics
from wolfvla.robot import rh5_constants as rh5
from wolfvla.robot.model import velocity_limits_from_mjcf
from wolfvla.robot.state import mujoco_to_pinocchio, pinocchio_to_mujoco


def test_dimensions(robot):
    assert robot.pin_model.nq == rh5.NQ == 32
    assert robot.pin_model.nv == rh5.NV == 31
    assert robot.mj_model.nq == 32 and robot.mj_model.nv == 31
    assert robot.mj_model.nu == 25 and len(robot.actuated_joints) == 25


def test_same_joint_names_and_order(robot):
    m = robot.mj_model
    mj_hinges = [m.joint(j).name for j in range(m.njnt) if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE]
    assert tuple(mj_hinges) == robot.actuated_joints == rh5.ACTUATED_JOINTS
    assert m.joint(0).name == rh5.ROOT_JOINT == robot.pin_model.names[1]
    assert np.array_equal(robot.mj_qpos_adr, np.arange(7, 32))
    assert [m.actuator(a).name for a in range(m.nu)] == list(rh5.ACTUATED_JOINTS)


def test_locked_joints_are_absent(robot):
    assert len(rh5.LOCKED_JOINTS) == 7
    for joint in rh5.LOCKED_JOINTS:
        assert joint not in robot.actuated_joints


def test_masses_equal_per_body(robot):
    m = robot.mj_model
    pm = robot.pin_model
    assert sum(i.mass for i in pm.inertias) == pytest.approx(float(m.body_subtreemass[0]), rel=1e-12)
    assert sum(i.mass for i in pm.inertias) == pytest.approx(64.977, abs=1e-3)  # reference: 65.0 kg
    for j in range(1, pm.njoints):  # one body per joint
        (body,) = [f.name for f in pm.frames if f.parentJoint == j and f.type == pin.FrameType.BODY]
        assert pm.inertias[j].mass == pytest.approx(float(m.body(body).mass[0]), rel=1e-12), body


def test_limits_equal(robot):
    m = robot.mj_model
    for k, joint in enumerate(robot.actuated_joints):
        lo, hi = m.joint(joint).range
        assert robot.lower_position_limit[k] == pytest.approx(lo)
        assert robot.upper_position_limit[k] == pytest.approx(hi)
        assert robot.effort_limit[k] == pytest.approx(m.jnt_actfrcrange[m.joint(joint).id, 1])
        a = robot.mj_actuator_of_joint[k]
        assert m.actuator_forcerange[a, 1] == pytest.approx(robot.effort_limit[k])
    velocity = velocity_limits_from_mjcf(rh5.MODEL_XML)
    assert set(velocity) == set(robot.actuated_joints)
    assert np.all(np.isfinite(robot.velocity_limit)) and np.all(robot.velocity_limit > 0)
    assert robot.velocity_limit[robot.actuated_joints.index("LLKnee")] == pytest.approx(2.247)


def random_states(robot, n=20, seed=0):
    rng = np.random.default_rng(seed)
    pm = robot.pin_model
    lo = np.r_[-2.0 * np.ones(3), -np.ones(4), robot.lower_position_limit]
    hi = np.r_[2.0 * np.ones(3), np.ones(4), robot.upper_position_limit]
    for _ in range(n):
        yield pin.randomConfiguration(pm, lo, hi), rng.normal(scale=1.0, size=pm.nv)


def test_frame_placements_equal(robot):
    pm, pd = robot.pin_model, robot.pin_model.createData()
    data = mujoco.MjData(robot.mj_model)
    sites = [*rh5.FEET_SITES.values(), rh5.HEAD_CAMERA]
    for q, v in random_states(robot):
        pinocchio_to_mujoco(robot, q, v, data.qpos, data.qvel)
        mujoco.mj_kinematics(robot.mj_model, data)
        mujoco.mj_camlight(robot.mj_model, data)
        pin.framesForwardKinematics(pm, pd, q)
        for site in sites:
            placement = pd.oMf[pm.getFrameId(site)]
            np.testing.assert_allclose(placement.translation, data.site(site).xpos, atol=1e-9)
            np.testing.assert_allclose(placement.rotation, data.site(site).xmat.reshape(3, 3), atol=1e-9)
        cam = data.cam(rh5.HEAD_CAMERA)
        np.testing.assert_allclose(cam.xpos, data.site(rh5.HEAD_CAMERA).xpos, atol=1e-12)
        np.testing.assert_allclose(cam.xmat, data.site(rh5.HEAD_CAMERA).xmat, atol=1e-12)


def test_mass_matrix_and_nonlinear_effects_equal(robot):
    pm, pd = robot.pin_model, robot.pin_model.createData()
    for q, v in random_states(robot):
        m_pin = pin.crba(pm, pd, q)
        m_pin = np.triu(m_pin) + np.triu(m_pin, 1).T
        b_pin = pin.nle(pm, pd, q, v)
        m_mj, b_mj = mujoco_dynamics(robot, q, v)
        assert np.abs(m_mj - m_pin).max() <= 1e-8 * np.abs(m_pin).max()
        assert np.abs(b_mj - b_pin).max() <= 1e-8 * np.abs(b_pin).max()


def test_state_conversion_round_trip(robot):
    for q, v in random_states(robot, n=5, seed=1):
        qpos, qvel = pinocchio_to_mujoco(robot, q, v)
        q2, v2 = mujoco_to_pinocchio(robot, qpos, qvel)
        np.testing.assert_allclose(q2, q, atol=1e-14)
        np.testing.assert_allclose(v2, v, atol=1e-12)


def test_head_camera(robot):
    cam = robot.mj_model.camera(rh5.HEAD_CAMERA)
    assert float(cam.fovy[0]) == pytest.approx(rh5.HEAD_CAMERA_FOVY_DEG)
    data = mujoco.MjData(robot.mj_model)
    mujoco.mj_resetDataKeyframe(robot.mj_model, data, 0)
    mujoco.mj_kinematics(robot.mj_model, data)
    mujoco.mj_camlight(robot.mj_model, data)
    view = -data.cam(rh5.HEAD_CAMERA).xmat.reshape(3, 3)[:, 2]  # MuJoCo cameras look along -z
    # the URDF's angles are rounded (1.5708, 3.1416), which tilts frames by ~1e-5 rad
    np.testing.assert_allclose(view, [1, 0, 0], atol=1e-4)
    assert 1.8 < data.cam(rh5.HEAD_CAMERA).xpos[2] < 1.9


def test_standing_keyframe(robot):
    """Feet flat on the floor, knees bent, CoM above the support polygon."""
    m = robot.mj_model
    data = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, data, m.key(rh5.STANDING_KEYFRAME).id)
    mujoco.mj_forward(m, data)
    soles = []
    for site in rh5.FEET_SITES.values():
        np.testing.assert_allclose(data.site(site).xpos[2], 0.0, atol=1e-9)
        np.testing.assert_allclose(data.site(site).xmat.reshape(3, 3), np.eye(3), atol=1e-4)
        soles.append(data.site(site).xpos)
    for knee in ("LLKnee", "LRKnee"):
        assert 0.3 < data.qpos[m.joint(knee).qposadr[0]] < 1.0
    com = data.subtree_com[m.body(rh5.ROOT_BODY).id]
    hx, hy = rh5.FOOT_SUPPORT_HALF
    ys = sorted(s[1] for s in soles)
    assert abs(com[0] - soles[0][0]) < hx and ys[0] - hy < com[1] < ys[1] + hy
    assert abs(com[0] - np.mean([s[0] for s in soles])) < 1e-6
    assert np.all(data.qpos[7:] >= robot.lower_position_limit) and np.all(data.qpos[7:] <= robot.upper_position_limit)
