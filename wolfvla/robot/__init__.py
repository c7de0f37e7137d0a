"""The robot: one model file read by Pinocchio and MuJoCo, and the names code uses."""

from wolfvla.robot import rh5_constants
from wolfvla.robot.model import RobotModel, load_mujoco, load_pinocchio
from wolfvla.robot.state import mujoco_to_pinocchio, pinocchio_to_mujoco

__all__ = [
    "RobotModel", "load_mujoco", "load_pinocchio", "mujoco_to_pinocchio",
    "pinocchio_to_mujoco", "rh5_constants",
]
