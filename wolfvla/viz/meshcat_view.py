"""Meshcat previews of RH5 configurations and trajectories.

The viewer uses the primitive geometry of the model file itself (Pinocchio's MJCF
geometry parser), so what you see is what MuJoCo simulates. Opening a viewer starts
a local meshcat server; nothing is fetched from the network.
"""

from __future__ import annotations

import time

import meshcat
import numpy as np
import pinocchio as pin
from pinocchio.visualize import MeshcatVisualizer

from wolfvla.robot import rh5_constants as rh5
from wolfvla.robot.model import RobotModel


def open_viewer(robot: RobotModel | None = None, zmq_url: str | None = None,
                open_browser: bool = False) -> MeshcatVisualizer:
    """A meshcat viewer showing RH5 in its standing posture.

    ``zmq_url`` connects to a running ``meshcat-server``; by default a new one is started.
    """
    robot = RobotModel.load() if robot is None else robot
    model = robot.pin_model
    visual = pin.buildGeomFromMJCF(model, str(rh5.MODEL_XML), pin.GeometryType.VISUAL)
    collision = pin.buildGeomFromMJCF(model, str(rh5.MODEL_XML), pin.GeometryType.COLLISION)
    viz = MeshcatVisualizer(model, collision, visual)
    viz.initViewer(viewer=meshcat.Visualizer(zmq_url=zmq_url), open=open_browser)
    viz.loadViewerModel(rootNodeName="rh5")
    viz.display(robot.standing_q)
    return viz


def show_terrain(viz: MeshcatVisualizer, terrain: dict) -> None:
    """Stairs as boxes (a trajectory's ``terrain`` dict; empty for flat ground)."""
    from wolfvla.ocp.feasibility import terrain_from_dict

    stairs = terrain_from_dict(terrain)
    if not terrain:
        return
    for i, (x0, x1, z) in enumerate(stairs.blocks()):
        node = viz.viewer[f"terrain/step_{i}"]
        node.set_object(meshcat.geometry.Box([x1 - x0, stairs.width, z]),
                        meshcat.geometry.MeshLambertMaterial(color=0xB05040))
        node.set_transform(meshcat.transformations.translation_matrix([(x0 + x1) / 2, stairs.center_y, z / 2]))


def animate(viz: MeshcatVisualizer, qs: np.ndarray, dt: float) -> None:
    """Load the motion into the viewer as an animation (its play controls, and the
    static HTML export, then hold the whole motion)."""
    from meshcat.animation import Animation

    model, data = viz.model, viz.data
    geometry, geometry_data = viz.visual_model, viz.visual_data
    animation = Animation(default_framerate=int(round(1 / dt)))
    for k, q in enumerate(qs):
        pin.forwardKinematics(model, data, q)
        pin.updateGeometryPlacements(model, data, geometry, geometry_data)
        with animation.at_frame(viz.viewer, k) as frame:
            for i, obj in enumerate(geometry.geometryObjects):
                name = viz.getViewerNodeName(obj, pin.GeometryType.VISUAL)
                frame[name].set_transform(geometry_data.oMg[i].homogeneous)
    viz.viewer.set_animation(animation, play=False)


def play(viz: MeshcatVisualizer, qs: np.ndarray, dt: float, speed: float = 1.0) -> None:
    """Replay configurations (T x nq) at ``speed`` times real time."""
    for q in qs:
        start = time.perf_counter()
        viz.display(q)
        time.sleep(max(0.0, dt / speed - (time.perf_counter() - start)))


def static_html(viz: MeshcatVisualizer) -> str:
    """A self-contained HTML page of the current scene (to save or embed)."""
    return viz.viewer.static_html()
