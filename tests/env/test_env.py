"""The gymnasium environments: registration, checker, actions, the LeRobot plugin."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import wolfvla.env  # noqa: F401  (registers the ids)
from wolfvla.env import ENV_IDS
from wolfvla.ocp import SKILLS


def test_one_id_per_family():
    assert set(ENV_IDS) == set(SKILLS)
    for env_id in ENV_IDS.values():
        assert env_id in gym.registry


def test_gymnasium_checker_passes(references):
    env = gym.make("wolfvla/Squat-v0", horizon="S", references=references)
    check_env(env.unwrapped, skip_render_check=True)


def test_observation_and_info(references):
    env = gym.make("wolfvla/WalkForward-v0", horizon="S", distractors=True, references=references)
    observation, info = env.reset(seed=5)
    assert observation["state"].shape == (63,) and observation["image"].shape == (224, 224, 3)
    assert observation["image"].dtype == np.uint8 and "<DIST>" in observation["instruction"]
    assert info["reference_id"].startswith("walk_forward-") and info["distractors"] > 0
    assert info["is_success"] is False and info["soft_success"] is None
    from wolfvla.scene.splits import HELD_OUT

    assert (env.unwrapped.task.scene.target.type, env.unwrapped.task.scene.target.colour) in HELD_OUT
    again, _ = env.reset(seed=5)
    np.testing.assert_array_equal(again["state"], observation["state"])
    assert again["instruction"] == observation["instruction"]


@pytest.mark.parametrize("action,match", [(np.zeros(24), "25 delta"), (np.full(25, np.nan), "NaN"),
                                          (np.zeros((2, 25)), "25 delta")])
def test_bad_actions_raise(references, action, match):
    env = gym.make("wolfvla/Squat-v0", horizon="S", references=references, render_images=False)
    env.reset(seed=1)
    with pytest.raises(ValueError, match=match):
        env.step(action)


def test_lerobot_plugin_makes_the_env(references):
    from lerobot.envs.configs import EnvConfig
    from lerobot.utils.import_utils import register_third_party_plugins

    register_third_party_plugins()
    config = EnvConfig.get_choice_class("wolfvla")(task="Squat-v0", horizon="S")
    vector = config.create_envs(1)["wolfvla"][0]
    observation, _ = vector.reset(seed=[3])
    assert observation["agent_pos"].shape == (1, 63) and observation["pixels"]["ego"].shape == (1, 224, 224, 3)
    assert vector.call("task_description")[0]
    _, _, _, _, info = vector.step(np.zeros((1, 25)))
    assert "is_success" in info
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
