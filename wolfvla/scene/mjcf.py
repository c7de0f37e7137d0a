"""SceneSpec -> MuJoCo model: the robot's scene.xml plus the scene's objects and stairs.

Objects are static world geoms (the robot's qpos stays 32 long). They collide with the
robot (contype/conaffinity 1), except ground markers, which are painted on the floor.
Stairs are built from the same ``Staircase`` the OCP planned on.
"""

from __future__ import annotations

import mujoco

from wolfvla.ocp.terrain import Staircase
from wolfvla.robot import rh5_constants as rh5
from wolfvla.robot.model import RobotModel
from wolfvla.scene import objects as obj
from wolfvla.scene.spec import SceneSpec


def _geom(spec: mujoco.MjSpec, name: str, kind, size, pos, rgba, collide: bool = True):
    g = spec.worldbody.add_geom()
    g.name = name
    g.type = kind
    g.size = list(size) + [0.0] * (3 - len(size))
    g.pos = list(pos)
    g.rgba = list(rgba)
    g.contype = 1 if collide else 0
    g.conaffinity = 1 if collide else 0
    g.friction = [1.0, 0.005, 0.0001]
    return g


def add_staircase(spec: mujoco.MjSpec, stairs: Staircase, rgba, prefix: str) -> None:
    """One box per level, from the floor up to its tread."""
    for i, (x0, x1, z) in enumerate(stairs.blocks()):
        _geom(spec, f"{prefix}_step{i}", mujoco.mjtGeom.mjGEOM_BOX, ((x1 - x0) / 2, stairs.width / 2, z / 2),
              ((x0 + x1) / 2, stairs.center_y, z / 2), rgba)


def add_object(spec: mujoco.MjSpec, thing: obj.SceneObject, name: str) -> None:
    rgba = obj.COLOURS[thing.colour]
    if thing.type == "box":
        _geom(spec, name, mujoco.mjtGeom.mjGEOM_BOX, (obj.BOX_HALF,) * 3, (thing.x, thing.y, obj.BOX_HALF), rgba)
    elif thing.type == "cylinder":
        _geom(spec, name, mujoco.mjtGeom.mjGEOM_CYLINDER, (obj.CYLINDER_RADIUS, obj.CYLINDER_HALF_HEIGHT),
              (thing.x, thing.y, obj.CYLINDER_HALF_HEIGHT), rgba)
    elif thing.type == "sphere":
        _geom(spec, name, mujoco.mjtGeom.mjGEOM_SPHERE, (obj.SPHERE_RADIUS,),
              (thing.x, thing.y, obj.SPHERE_RADIUS), rgba)
    elif thing.type == "ground_marker":
        _geom(spec, name, mujoco.mjtGeom.mjGEOM_CYLINDER, (obj.MARKER_RADIUS, obj.MARKER_HALF_HEIGHT),
              (thing.x, thing.y, obj.MARKER_HALF_HEIGHT), rgba, collide=False)
    else:
        raise ValueError(f"{thing.type} is not a free-standing object")


def build_model(scene: SceneSpec | None) -> mujoco.MjModel:
    """The compiled MuJoCo model of the robot in the scene (the bare floor if None)."""
    spec = mujoco.MjSpec.from_file(str(rh5.SCENE_XML))
    if scene is not None:
        if scene.staircase is not None:
            add_staircase(spec, scene.staircase, obj.COLOURS[scene.target.colour], "target")
        else:
            add_object(spec, scene.target, "target")
        for k, thing in enumerate(scene.distractors):
            add_object(spec, thing, f"distractor{k}")
    return spec.compile()


def build_robot(scene: SceneSpec | None) -> RobotModel:
    return RobotModel.from_mujoco(build_model(scene))
