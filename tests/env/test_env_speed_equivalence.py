"""The fast ``WolfVLAEnv.step`` does what the straightforward code did.

The speed-up (``benchmarks/env_speed.py``) reads the state with
``wolfvla.sim.world.StateReader``, judges success on floats taken once from Pinocchio's
forward kinematics and the terrain, and gets the torso tilt without building a
quaternion. Here the environment runs next to a twin world stepped the way ``step``
was written before, with the success rules fed the geometry computed the plain way
(``terrain.height``, ``framesForwardKinematics``, ``heading_of_feet``, ``wrap_angle``,
``np.linalg.norm``, ``pin.Quaternion``): the states must agree to the bit, the physics
too, and the tracker's verdicts at every step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import SimpleNamespace

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from wolfvla.benchmark.policies import ExpertPolicy
from wolfvla.env.wolfvla_env import WolfVLAEnv
from wolfvla.ocp.terrain import Staircase
from wolfvla.robot import rh5_constants as rh5
from wolfvla.robot.state import mujoco_to_pinocchio, wrap_angle
from wolfvla.sim.action import targets_from_action
from wolfvla.sim.falls import FallCriteria
from wolfvla.sim.world import StateReader, all_finite
from wolfvla.task.pushes import PushConfig
from wolfvla.task.references import ReferenceCache
from wolfvla.task.success import SuccessCriteria, SuccessTracker, heading_of_feet


# -- the straightforward computations: the code as it was before the speed-up ----------------
def plain_tilt_deg(q) -> float:
    rot = pin.Quaternion(np.asarray(q[3:7])).toRotationMatrix()
    return float(np.degrees(np.arccos(np.clip(rot[2, 2], -1.0, 1.0))))


@dataclass(frozen=True)
class PlainFalls(FallCriteria):
    def tilt_deg(self, q) -> float:
        return plain_tilt_deg(q)

    def fallen(self, q, ground_height_m: float = 0.0, tilt_deg: float | None = None) -> bool:
        return bool(q[2] - ground_height_m < self.min_base_height_m or plain_tilt_deg(q) > self.max_tilt_deg)


class PlainSole:
    """A sole's SE3 placement, with the fields the success rules read."""

    def __init__(self, placement: pin.SE3):
        self.translation, self.rotation = placement.translation.copy(), placement.rotation.copy()
        self.x, self.y, self.z = self.translation
        self.r00, self.r10 = self.rotation[0, 0], self.rotation[1, 0]


class PlainTracker(SuccessTracker):
    """The same rules (inherited) on geometry computed the plain way."""

    def _ground(self, x, y):
        return float(self.terrain.height(np.array([x]), np.array([y]))[0])

    def _soles(self, q):
        pin.framesForwardKinematics(self.model, self.data, q)
        return [PlainSole(self.data.oMf[i]) for i in self.feet_ids]

    def _on(self, soles, x0, x1, z):
        tol = self.criteria.sole_tol_m
        half_width = self.terrain.width / 2 if isinstance(self.terrain, Staircase) else math.inf
        center_y = self.terrain.center_y if isinstance(self.terrain, Staircase) else 0.0
        return all(x0 - 0.02 <= s.x <= x1 + 0.02 and abs(s.y - center_y) <= half_width and abs(s.z - z) < tol
                   for s in soles)

    def _heading_error_deg(self, soles):
        yaw = heading_of_feet([s.rotation for s in soles])
        return abs(math.degrees(wrap_angle(yaw - self.goal_yaw)))

    def _distance_to_goal(self, soles):
        mid = np.mean([s.translation[:2] for s in soles], axis=0)
        return float(np.linalg.norm(mid - self.goal_mid))


def plain_step(world, tracker, pushes, steps_done: int, action):
    """What ``WolfVLAEnv.step`` did to the world and the tracker, written as before."""
    robot, data = world.robot, world.data
    force = next((np.array(p.force) for p in pushes if p.step <= steps_done < p.step + p.steps), None)
    data.xfrc_applied[world.model.body(rh5.TORSO_BODY).id] = 0.0
    if force is not None:
        data.xfrc_applied[world.model.body(rh5.TORSO_BODY).id, :3] = force
    q, _ = mujoco_to_pinocchio(robot, data.qpos, data.qvel)
    data.ctrl[robot.mj_actuator_of_joint] = targets_from_action(action, q[7:])
    mujoco.mj_step(world.model, data, nstep=world.substeps)
    q, v = mujoco_to_pinocchio(robot, data.qpos, data.qvel)
    tracker.update(q, v)
    return q, v


def verdicts(tracker: SuccessTracker) -> tuple:
    return (tracker.steps, tracker.reached, bool(tracker.squatted), tracker.fell, tracker.succeeded,
            tracker.goal_counted_at, tracker.holding_since)


def assert_same_geometry(fast: SuccessTracker, plain: PlainTracker, q: np.ndarray) -> None:
    """The fast geometry against the plain one on one state (equal to the bit on the
    machines tried; the tolerance only spares other BLAS and libm builds)."""
    base = q[:7].tolist()
    assert fast._ground(base[0], base[1]) == plain._ground(base[0], base[1])
    assert FallCriteria().tilt_deg(base) == pytest.approx(plain_tilt_deg(q), abs=1e-12)
    soles, plain_soles = fast._soles(q), plain._soles(q)
    for sole, plain_sole in zip(soles, plain_soles):
        np.testing.assert_allclose([sole.x, sole.y, sole.z, sole.r00, sole.r10],
                                   [plain_sole.x, plain_sole.y, plain_sole.z, plain_sole.r00, plain_sole.r10],
                                   rtol=0, atol=1e-12)
    assert fast._heading_error_deg(soles) == pytest.approx(plain._heading_error_deg(plain_soles), abs=1e-9)
    assert fast._distance_to_goal(soles) == pytest.approx(plain._distance_to_goal(plain_soles), abs=1e-12)


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return ReferenceCache(tmp_path_factory.mktemp("references"))


# -- one short episode each, the expert driving ----------------------------------------------
@pytest.mark.parametrize("family", ["squat", "walk_forward"])
def test_step_matches_the_straightforward_code(family, cache):
    kwargs = dict(family=family, horizon="S", image="off", references=cache, push=PushConfig(count=2))
    env, twin = WolfVLAEnv(**kwargs), WolfVLAEnv(**kwargs)
    observation, _ = env.reset(seed=3)
    twin.reset(seed=3)
    record, twin_record = env.episode_record(), twin.episode_record()
    assert record.pushes and record.pushes == twin_record.pushes
    np.testing.assert_array_equal(env.world.data.qpos, twin.world.data.qpos)
    plain = PlainTracker(twin_record.robot, twin_record.reference, SuccessCriteria(falls=PlainFalls()))
    expert = ExpertPolicy()
    expert.give_reference(record.reference)
    expert.reset(observation)
    for steps_done in range(env.time_limit):
        action = expert.act(observation)
        q, v = plain_step(twin.world, plain, twin_record.pushes, steps_done, action)
        observation, reward, terminated, truncated, info = env.step(action)
        np.testing.assert_array_equal(observation["state"], np.concatenate([q, v]))
        np.testing.assert_array_equal(record.q[-1], q)
        np.testing.assert_array_equal(env.world.data.qvel, twin.world.data.qvel)
        if not terminated and env.steps >= env.time_limit:
            plain.finish()
        assert verdicts(record.tracker) == verdicts(plain)
        assert terminated == (plain.succeeded or plain.fell) and reward == float(plain.succeeded)
        assert info == {"is_success": plain.succeeded}
        assert_same_geometry(record.tracker, plain, q)
        if terminated or truncated:
            break
    assert plain.goal_counted_at is not None  # the goal's rules were exercised, not only the falls'
    assert len(record.q) == env.steps + 1 > 100


# -- the parts on states no episode reaches -----------------------------------------------------
def test_state_reader_is_mujoco_to_pinocchio_to_the_bit(robot):
    reader, rng = StateReader(robot), np.random.default_rng(0)
    qpos, qvel = robot.mj_model.qpos0.copy(), np.zeros(robot.mj_model.nv)
    a = robot.mj_root_qpos_adr
    for scale in [1e-3, 1.0, 1e3]:
        for _ in range(200):
            qpos[:] = rng.normal(size=qpos.shape)
            qpos[a + 3:a + 7] *= scale  # not unit: both normalise
            qvel[:] = rng.normal(size=qvel.shape) * 5
            q, v = reader(qpos, qvel)
            q_plain, v_plain = mujoco_to_pinocchio(robot, qpos, qvel)
            np.testing.assert_array_equal(q, q_plain)
            np.testing.assert_array_equal(v, v_plain)


def test_tilt_and_fall_without_a_quaternion():
    rng, falls, plain = np.random.default_rng(1), FallCriteria(), PlainFalls()
    for _ in range(2000):
        q = np.concatenate([rng.normal(size=3), rng.normal(size=4) * rng.choice([1e-2, 1.0, 3.0]), np.zeros(25)])
        q[2] = rng.uniform(0.4, 0.8)
        assert falls.tilt_deg(q) == pytest.approx(plain.tilt_deg(q), abs=1e-12)
        assert falls.fallen(q, 0.1) == falls.fallen(q, 0.1, falls.tilt_deg(q)) == plain.fallen(q, 0.1)
    upright = np.r_[0.0, 0.0, 0.9, 0.0, 0.0, 0.0, 1.0, np.zeros(25)]
    assert falls.tilt_deg(upright) == 0.0 and falls.tilt_deg(-upright) == 0.0


def test_all_finite_is_isfinite_all():
    rng = np.random.default_rng(2)
    for special in [None, np.nan, np.inf, -np.inf, 1e308, -1e308, 5e-324, 0.0]:
        values = rng.normal(size=25)
        if special is not None:
            values[rng.integers(25)] = special
        assert all_finite(values) == bool(np.isfinite(values).all())


def test_ground_and_treads_on_stairs(robot):
    stairs = Staircase(start_x=0.5, rise=0.12, tread=0.3, n_up=3, n_down=2, width=1.0, center_y=0.2)
    reference = SimpleNamespace(family="stairs_up_down", terrain=stairs.to_dict(), feet_ref=np.zeros((1, 2, 4)),
                                q=robot.standing_q[None])
    fast, plain = SuccessTracker(robot, reference), PlainTracker(robot, reference)
    edges = [x for x0, x1, _ in stairs.blocks() for x in (x0, x1, np.nextafter(x1, -np.inf))]
    xs = np.concatenate([np.linspace(-0.5, 3.5, 401), edges])
    ys = [0.2, 0.7, np.nextafter(0.7, np.inf), -0.3, -0.31, 1.5]
    for x in xs.tolist():
        for y in ys:
            assert fast._ground(x, y) == plain._ground(x, y)
    rng = np.random.default_rng(3)
    for _ in range(500):
        soles = [SimpleNamespace(x=rng.uniform(0, 3.5), y=rng.uniform(-0.5, 0.9),
                                 z=rng.choice([0.0, 0.12, 0.24, 0.36]) + rng.normal(0, 0.02)) for _ in range(2)]
        for level in fast.levels:
            assert fast._on(soles, *level) == plain._on(soles, *level)
