"""LeRobot discovers installed ``lerobot_policy_*`` distributions and imports them
(``register_third_party_plugins``): importing this registers policy type ``wolfvla``.
LeRobot then finds ``modeling_wolfvla.WolfVLAPolicy`` and
``processor_wolfvla.make_wolfvla_pre_post_processors`` beside the config by name."""

from wolfvla.policy.vla.configuration_wolfvla import WolfVLAConfig

__all__ = ["WolfVLAConfig"]
