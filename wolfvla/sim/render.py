"""Offscreen rendering: the ego-centric head camera and a third-person chase view.

EGL on the CPU (Mesa llvmpipe) is set in ``wolfvla/__init__``. Scenes keep
shadows off (``shadowsize="0"``), which is what makes CPU rendering fast.
"""

from __future__ import annotations

import mujoco
import numpy as np

from wolfvla.robot import rh5_constants as rh5


def _renderer(model: mujoco.MjModel, height: int, width: int) -> mujoco.Renderer:
    try:
        return mujoco.Renderer(model, height=height, width=width)
    except mujoco.FatalError as exc:
        raise RuntimeError(
            "MuJoCo could not create an OpenGL context. Import wolfvla before mujoco (it sets "
            "MUJOCO_GL=egl for headless rendering) or set MUJOCO_GL=egl yourself; the EGL/Mesa "
            "libraries come with scripts/setup.sh."
        ) from exc


class EgoCamera:
    """The robot's head camera: 224 x 224 RGB, 120 degree field of view."""

    def __init__(self, model: mujoco.MjModel, height: int = rh5.EGO_IMAGE_SIZE[0],
                 width: int = rh5.EGO_IMAGE_SIZE[1], camera: str = rh5.HEAD_CAMERA):
        self.camera = camera
        self.renderer = _renderer(model, height, width)

    def render(self, data: mujoco.MjData) -> np.ndarray:
        self.renderer.update_scene(data, camera=self.camera)
        return self.renderer.render()

    def close(self) -> None:
        self.renderer.close()


class ChaseCamera:
    """A third-person camera that follows the robot's base."""

    def __init__(self, model: mujoco.MjModel, height: int = 240, width: int = 320,
                 distance: float = 4.0, azimuth: float = 135.0, elevation: float = -20.0):
        self.renderer = _renderer(model, height, width)
        self.camera = mujoco.MjvCamera()
        self.camera.type = mujoco.mjtCamera.mjCAMERA_TRACKING
        self.camera.trackbodyid = model.body(rh5.ROOT_BODY).id
        self.camera.distance = distance
        self.camera.azimuth = azimuth
        self.camera.elevation = elevation

    def render(self, data: mujoco.MjData) -> np.ndarray:
        self.renderer.update_scene(data, camera=self.camera)
        return self.renderer.render()

    def close(self) -> None:
        self.renderer.close()


def colour_fraction(image: np.ndarray, rgba) -> float:
    """Share of the image's pixels whose hue and saturation match a (saturated) colour:
    the ego camera sees the target when this is above zero."""
    import matplotlib.colors as mcolors

    hsv = mcolors.rgb_to_hsv(image.astype(float) / 255.0)
    target = mcolors.rgb_to_hsv(np.asarray(rgba[:3], dtype=float))
    dh = np.abs(hsv[..., 0] - target[0])
    dh = np.minimum(dh, 1.0 - dh)
    mask = (dh < 0.035) & (hsv[..., 1] > 0.45) & (hsv[..., 2] > 0.2)
    return float(mask.mean())
