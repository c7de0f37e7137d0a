"""The gymnasium environments: registration, checker, observation switches, actions,
pushes, start perturbations, and the LeRobot plugin; info carries only is_success."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from wolfvla.env import ENV_IDS
from wolfvla.ocp import SKILLS
from wolfvla.task.pushes import PushConfig
from wolfvla.task.start import NO_PERTURBATION


def test_import_wolfvla_registers_one_id_per_family():
    import subprocess
    import sys

    code = "import gymnasium as gym, wolfvla; print(sorted(i for i in gym.registry if i.startswith('wolfvla/')))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert set(ENV_IDS) == set(SKILLS) and eval(out) == sorted(ENV_IDS.values())


def test_gymnasium_checker_passes(references):
    env = gym.make("wolfvla/Squat-v0", horizon="S", references=references)
    check_env(env.unwrapped, skip_render_check=True)


def test_observation_and_info(references):
    env = gym.make("wolfvla/WalkForward-v0", horizon="S", distractors=True, references=references)
    observation, info = env.reset(seed=5)
    assert observation["state"].shape == (63,) and observation["image"].shape == (224, 224, 3)
    assert observation["image"].dtype == np.uint8 and observation["image"].max() > 0
    assert "<DIST>" in observation["instruction"]
    assert info == {"is_success": False}  # nothing else: no family, seed or reference
    record = env.unwrapped.episode_record()
    from wolfvla.scene.parameter_split import region_of
    from wolfvla.scene.splits import HELD_OUT

    assert (record.task.scene.target.type, record.task.scene.target.colour) in HELD_OUT
    assert region_of("walk_forward", record.task.params) == "eval" and record.task.scene.distractors
    _, _, _, _, info = env.step(np.zeros(25))
    assert set(info) == {"is_success"}
    again, _ = env.reset(seed=5)
    np.testing.assert_array_equal(again["state"], observation["state"])
    assert again["instruction"] == observation["instruction"]


def test_starts_are_perturbed_per_episode_and_feet_rest_on_the_floor(references, robot):
    import pinocchio as pin

    from wolfvla.robot import rh5_constants as rh5

    env = gym.make("wolfvla/Squat-v0", horizon="S", image="off", references=references).unwrapped
    starts = []
    for seed in (1, 2):
        observation, _ = env.reset(seed=seed)
        starts.append(observation["state"][:32])
    q0 = env.episode_record().reference.q[0]
    assert not np.allclose(starts[0], starts[1]) and not np.allclose(starts[0], q0)
    for q in starts:
        assert np.linalg.norm(q[:2] - q0[:2]) <= np.sqrt(2) * 0.02 + 1e-9
        assert np.max(np.abs(q[7:] - q0[7:])) <= 0.03 + 1e-9
        data = robot.pin_model.createData()
        pin.framesForwardKinematics(robot.pin_model, data, q)
        soles = [data.oMf[robot.pin_model.getFrameId(rh5.FEET_SITES[f])].translation[2] for f in ("left", "right")]
        assert min(soles) == pytest.approx(0.0, abs=1e-9) and max(soles) < 0.01
    exact = gym.make("wolfvla/Squat-v0", horizon="S", image="off", references=references, start=NO_PERTURBATION)
    observation, _ = exact.reset(seed=1)
    np.testing.assert_allclose(observation["state"][:32], exact.unwrapped.episode_record().reference.q[0])


@pytest.mark.parametrize("mode", ["tagged", "stripped", "paraphrased", "empty"])
def test_instruction_switch(references, mode):
    from wolfvla.instructions import find_tags

    env = gym.make("wolfvla/WalkForward-v0", horizon="S", image="off", instruction_mode=mode, references=references)
    text = env.reset(seed=5)[0]["instruction"]
    tagged = gym.make("wolfvla/WalkForward-v0", horizon="S", image="off", references=references).reset(seed=5)[0]
    if mode == "tagged":
        assert text == tagged["instruction"] and find_tags(text)
    elif mode == "stripped":
        assert not find_tags(text) and "<" not in text and text
    elif mode == "paraphrased":
        assert text != tagged["instruction"] and find_tags(text) == find_tags(tagged["instruction"])
    else:
        assert text == ""


def test_image_off_is_a_black_frame_and_proprio_hides_the_world_pose(references, robot):
    from wolfvla.robot.state import proprioceptive_state

    env = gym.make("wolfvla/Turn-v0", horizon="S", image="off", state="proprio", references=references)
    observation, _ = env.reset(seed=4)
    assert observation["image"].shape == (224, 224, 3) and not observation["image"].any()
    assert observation["state"].shape == (59,) == env.observation_space["state"].shape
    q, v = env.unwrapped.world.state()
    np.testing.assert_allclose(observation["state"], proprioceptive_state(q, v))
    np.testing.assert_allclose(observation["state"][50:53], [0, 0, -1], atol=0.01)  # gravity, nearly upright
    moved, turned = q.copy(), q.copy()  # the same posture elsewhere and facing elsewhere: the same observation
    moved[:2] += [3.0, -2.0]
    import pinocchio as pin

    rotation = pin.utils.rpyToMatrix(0, 0, 1.0) @ pin.Quaternion(q[3:7]).toRotationMatrix()
    turned[3:7] = pin.Quaternion(rotation).coeffs()
    np.testing.assert_allclose(proprioceptive_state(moved, v), observation["state"])
    np.testing.assert_allclose(proprioceptive_state(turned, v), observation["state"], atol=1e-12)


def test_pushes_move_the_robot(references):
    def base_after(push):
        env = gym.make("wolfvla/Squat-v0", horizon="S", image="off", references=references, push=push,
                       start=NO_PERTURBATION).unwrapped
        observation, _ = env.reset(seed=9)
        from wolfvla.benchmark.policies import StandPolicy

        policy = StandPolicy()
        policy.reset(observation)
        pushes, velocities = env.episode_record().pushes, []
        for _ in range((pushes[0].step if pushes else 0) + 30):
            observation, *_ = env.step(policy.act(observation))
            velocities.append(np.linalg.norm(observation["state"][32:34]))
        return pushes, max(velocities)

    pushes, pushed = base_after(PushConfig(count=1, force_n=150.0, earliest_s=0.3))
    none, calm = base_after(PushConfig())
    assert len(pushes) == 1 and not none
    assert pushes[0].step >= 10 and np.hypot(*pushes[0].force[:2]) == pytest.approx(150.0)
    assert pushed > 0.1 > calm  # 150 N for 0.09 s: about 0.2 m/s


def test_safety_meter_counts_saturation_and_energy(references, robot):
    """Standing still breaks no limit and spends little; a target far past a joint's range
    saturates its servo (the actuator is clamped, so the count is of demanded torque)."""
    def meter_after(action):
        env = gym.make("wolfvla/Squat-v0", horizon="S", image="off", references=references,
                       start=NO_PERTURBATION).unwrapped
        env.reset(seed=3)
        for _ in range(10):
            env.step(action)
        return env.episode_record().safety.summary()

    still = meter_after(np.zeros(25))
    assert still["steps"] == 10 and still["energy_per_m"] is None  # the base did not travel
    assert still["position_violations"] == still["velocity_violations"] == still["torque_violations"] == 0
    assert 0 < still["torque_worst_ratio"] < 1 and still["energy_j"] < 20
    shove = np.zeros(25)
    shove[robot.actuated_joints.index("ALShoulder1")] = 3.0  # 3 rad past the measured shoulder angle
    pushed = meter_after(shove)
    assert pushed["torque_violations"] > 0 and pushed["torque_worst_ratio"] > 1
    assert pushed["energy_j"] > still["energy_j"]


@pytest.mark.parametrize("action,match", [(np.zeros(24), "25 delta"), (np.full(25, np.nan), "NaN"),
                                          (np.zeros((2, 25)), "25 delta")])
def test_bad_actions_raise(references, action, match):
    env = gym.make("wolfvla/Squat-v0", horizon="S", references=references, image="off")
    env.reset(seed=1)
    with pytest.raises(ValueError, match=match):
        env.step(action)


def test_a_camera_every_third_step_renders_those_frames_and_repeats_them_between(references):
    """camera_every=3: frames 0, 3, 6 are the ones an every-step camera renders on the same
    episode; the frames between repeat the last (a policy reading every third never sees them)."""
    frames = {}
    for every in (1, 3):
        env = gym.make("wolfvla/Turn-v0", horizon="S", references=references, camera_every=every)
        observation, _ = env.reset(seed=2)
        frames[every] = [observation["image"]]
        for _ in range(7):  # the standing pose held: the head moves as the robot settles
            frames[every].append(env.step(np.zeros(25))[0]["image"])
        env.close()
    for step, third in enumerate(frames[3]):
        np.testing.assert_array_equal(third, frames[1][step - step % 3])
    assert any((frames[1][k] != frames[1][0]).any() for k in (1, 2)), "the frames between must differ to test this"


@pytest.mark.parametrize("kwargs,match", [({"image": "dim"}, "image mode"), ({"state": "world"}, "state mode"),
                                          ({"instruction_mode": "loud"}, "instruction mode"),
                                          ({"camera_every": 0}, "camera_every"), ({"camera_every": 1.5}, "camera_every")])
def test_bad_switches_raise(kwargs, match):
    with pytest.raises(ValueError, match=match):
        gym.make("wolfvla/Squat-v0", **kwargs)


def test_lerobot_plugin_makes_the_env_and_tells_only_success(references):
    from lerobot.envs.configs import EnvConfig
    from lerobot.utils.import_utils import register_third_party_plugins

    register_third_party_plugins()
    config = EnvConfig.get_choice_class("wolfvla")(task="Squat-v0", horizon="S", state="proprio")
    assert config.features["agent_pos"].shape == (59,)
    vector = config.create_envs(1)["wolfvla"][0]
    observation, info = vector.reset(seed=[3])
    assert observation["agent_pos"].shape == (1, 59) and observation["pixels"]["ego"].shape == (1, 224, 224, 3)
    assert vector.call("task_description")[0]
    _, _, _, _, info = vector.step(np.zeros((1, 25)))
    assert {k for k in info if not k.startswith("_")} == {"is_success"}
    vector.close()


@pytest.mark.slow
def test_lerobot_eval_runs_a_lerobot_policy(tmp_path):
    """lerobot-eval drives an (untrained) ACT policy through the plugin, offline."""
    import subprocess

    from lerobot.configs.types import FeatureType, PolicyFeature
    from lerobot.policies.act.configuration_act import ACTConfig
    from lerobot.policies.act.modeling_act import ACTPolicy
    from lerobot.policies.factory import make_pre_post_processors

    config = ACTConfig(
        input_features={"observation.state": PolicyFeature(FeatureType.STATE, (63,)),
                        "observation.images.ego": PolicyFeature(FeatureType.VISUAL, (3, 224, 224))},
        output_features={"action": PolicyFeature(FeatureType.ACTION, (25,))},
        chunk_size=16, n_action_steps=16, pretrained_backbone_weights=None, dim_model=64, n_heads=2,
        dim_feedforward=128, n_encoder_layers=1, n_decoder_layers=1, use_vae=False, device="cpu")
    checkpoint = tmp_path / "act"
    ACTPolicy(config).save_pretrained(checkpoint)
    for processor in make_pre_post_processors(config, dataset_stats=None):
        processor.save_pretrained(checkpoint)
    result = subprocess.run(["lerobot-eval", f"--policy.path={checkpoint}", "--env.type=wolfvla",
                             "--env.task=Squat-v0", "--env.horizon=S", "--eval.n_episodes=1",
                             "--eval.batch_size=1", "--policy.device=cpu", f"--output_dir={tmp_path / 'eval'}"],
                            capture_output=True, text=True, timeout=900)
    assert result.returncode == 0, result.stderr[-2000:]
    assert "pc_success" in result.stdout + result.stderr
