"""LeRobot plugin for the WOLF-VLA benchmark.

LeRobot imports every installed distribution named ``lerobot_env_*``; importing this one
registers the ``wolfvla`` environment type, so that

    lerobot-eval --policy.path=CHECKPOINT --env.type=wolfvla --env.task=WalkForward-v0 ...

evaluates a LeRobot policy on the benchmark. The gymnasium ids live in ``gym_wolfvla``
(``gym_wolfvla/WalkForward-v0``, ...), which LeRobot imports by its naming rule.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from lerobot.configs.types import FeatureType, PolicyFeature
from lerobot.envs.configs import EnvConfig
from lerobot.utils.constants import ACTION, OBS_IMAGES, OBS_STATE


@EnvConfig.register_subclass("wolfvla")
@dataclass
class WolfVLAEnvConfig(EnvConfig):
    task: str | None = "WalkForward-v0"
    fps: int = 33
    horizon: str | None = None
    distractors: bool = False
    instruction_mode: str = "tagged"  # tagged | paraphrased | stripped | empty
    image: str = "on"  # on | off (a black frame)
    state: str = "full"  # full (63: q, v) | proprio (59: no world position or heading)
    features: dict[str, PolicyFeature] = field(default_factory=lambda: {
        ACTION: PolicyFeature(type=FeatureType.ACTION, shape=(25,)),
        "agent_pos": PolicyFeature(type=FeatureType.STATE, shape=(63,)),
        "pixels/ego": PolicyFeature(type=FeatureType.VISUAL, shape=(224, 224, 3)),
    })
    features_map: dict[str, str] = field(default_factory=lambda: {
        ACTION: ACTION,
        "agent_pos": OBS_STATE,
        "pixels/ego": f"{OBS_IMAGES}.ego",
    })

    def __post_init__(self):
        if self.state not in ("full", "proprio"):
            raise ValueError(f"unknown state mode {self.state!r}; use full or proprio")
        self.features["agent_pos"] = PolicyFeature(type=FeatureType.STATE, shape=(63 if self.state == "full" else 59,))

    @property
    def gym_kwargs(self) -> dict:
        return {"horizon": self.horizon, "distractors": self.distractors, "instruction_mode": self.instruction_mode,
                "image": self.image, "state": self.state}
