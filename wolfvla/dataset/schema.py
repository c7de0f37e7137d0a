"""The WOLF-VLA dataset's LeRobot features (format v3.0, LeRobot 0.6.1).

fps: LeRobot needs an integer fps for video features (``fps=33.33`` fails at
``save_episode``). The control period and camera frame stay 30 ms (33.33 Hz, one OCP
knot per frame); the dataset is labelled ``fps = 33``, so LeRobot's timestamps
(frame_index / 33) run 1% slow against the physics. ``meta/wolfvla_info.json`` keeps
the true period (``control_period_s = 0.03``). Frame offsets, which is what action
chunks use, are exact.
"""

from __future__ import annotations

from wolfvla.robot import rh5_constants as rh5

FPS = 33
CONTROL_PERIOD_S = rh5.CONTROL_PERIOD_S
IMAGE_KEY = "observation.images.ego"
STATE_KEY = "observation.state"
ACTION_KEY = "action"
ROBOT_TYPE = "rh5"

STATE_NAMES = (
    ["base_x", "base_y", "base_z", "base_qx", "base_qy", "base_qz", "base_qw"]
    + [f"{j}.pos" for j in rh5.ACTUATED_JOINTS]
    + ["base_vx", "base_vy", "base_vz", "base_wx", "base_wy", "base_wz"]
    + [f"{j}.vel" for j in rh5.ACTUATED_JOINTS]
)
ACTION_NAMES = [f"{j}.delta_target" for j in rh5.ACTUATED_JOINTS]
assert len(STATE_NAMES) == rh5.NQ + rh5.NV and len(ACTION_NAMES) == rh5.NU


def features() -> dict:
    return {
        STATE_KEY: {"dtype": "float32", "shape": (len(STATE_NAMES),), "names": list(STATE_NAMES)},
        ACTION_KEY: {"dtype": "float32", "shape": (len(ACTION_NAMES),), "names": list(ACTION_NAMES)},
        IMAGE_KEY: {"dtype": "video", "shape": (*rh5.EGO_IMAGE_SIZE, 3), "names": ["height", "width", "channels"]},
    }
