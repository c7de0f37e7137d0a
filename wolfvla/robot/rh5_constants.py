"""Names the rest of wolfvla uses for RH5: files, joint groups, feet, camera, root.

Everything that depends on the robot's naming lives here, so code elsewhere says
``HIP_JOINTS`` or ``FEET_SITES`` and never spells a joint name.
"""

from __future__ import annotations

from pathlib import Path

ROBOT_DIR = Path(__file__).resolve().parents[2] / "robots" / "rh5"
MODEL_XML = ROBOT_DIR / "rh5.xml"
SCENE_XML = ROBOT_DIR / "scene.xml"

ROOT_BODY = "RH5_Root_Link"
ROOT_JOINT = "root_joint"  # Crocoddyl's floating-base actuation needs this name
STANDING_KEYFRAME = "standing"

NQ = 32  # 7 free flyer + 25 hinges
NV = 31  # 6 free flyer + 25 hinges
NU = 25

# --- legs (order in q: hip 1-3, knee, ankle roll, ankle pitch) ------------------
LEFT_LEG_JOINTS = ("LLHip1", "LLHip2", "LLHip3", "LLKnee", "LLAnkleRoll", "LLAnklePitch")
RIGHT_LEG_JOINTS = ("LRHip1", "LRHip2", "LRHip3", "LRKnee", "LRAnkleRoll", "LRAnklePitch")
TORSO_JOINTS = ("BodyPitch", "BodyRoll", "BodyYaw")
LEFT_ARM_JOINTS = ("ALShoulder1", "ALShoulder2", "ALShoulder3", "ALElbow", "ALWristRoll")
RIGHT_ARM_JOINTS = ("ARShoulder1", "ARShoulder2", "ARShoulder3", "ARElbow", "ARWristRoll")

ACTUATED_JOINTS = (
    LEFT_LEG_JOINTS + RIGHT_LEG_JOINTS + TORSO_JOINTS + LEFT_ARM_JOINTS + RIGHT_ARM_JOINTS
)
LEG_JOINTS = LEFT_LEG_JOINTS + RIGHT_LEG_JOINTS
ARM_JOINTS = LEFT_ARM_JOINTS + RIGHT_ARM_JOINTS

# Hip 1 is yaw, hip 2 roll, hip 3 pitch (flexion); ankle roll then pitch.
HIP_JOINTS = {"left": LEFT_LEG_JOINTS[:3], "right": RIGHT_LEG_JOINTS[:3]}
KNEE_JOINTS = {"left": ("LLKnee",), "right": ("LRKnee",)}
ANKLE_JOINTS = {"left": LEFT_LEG_JOINTS[4:], "right": RIGHT_LEG_JOINTS[4:]}
HIP_YAW_JOINTS = {"left": "LLHip1", "right": "LRHip1"}

# The sagittal joints whose range of motion the benchmark's delta-ROM reports
# (paper: hip HR, knee KR, ankle AR).
ROM_JOINTS = {
    "hip": ("LLHip3", "LRHip3"),
    "knee": ("LLKnee", "LRKnee"),
    "ankle": ("LLAnklePitch", "LRAnklePitch"),
}

# Joints of the published model that this model locks at zero (7 of 32): the head,
# so the ego camera moves with the torso, and the two distal wrist joints, which
# play no part in locomotion.
LOCKED_JOINTS = (
    "HeadPitch", "HeadRoll", "HeadYaw",
    "ALWristYaw", "ALWristPitch", "ARWristYaw", "ARWristPitch",
)

# --- feet, camera, bodies -----------------------------------------------------
FEET_SITES = {"left": "left_sole", "right": "right_sole"}
FEET_GEOMS = {"left": "left_foot", "right": "right_foot"}
FEET_BODIES = {"left": "LLAnklePitch_Link", "right": "LRAnklePitch_Link"}
# Foot support rectangle around the sole site (URDF contact spheres): half sizes [m].
FOOT_SUPPORT_HALF = (0.10, 0.04)
TORSO_BODY = "BodyYaw_Link"
HEAD_CAMERA = "head_camera"  # a MuJoCo camera and a site of the same name and pose
HEAD_CAMERA_FOVY_DEG = 120.0
EGO_IMAGE_SIZE = (224, 224)  # height, width

# --- servos ---------------------------------------------------------------------
CONTROL_PERIOD_S = 0.03  # one knot of the OCP and one frame of the 33.33 Hz camera
PHYSICS_TIMESTEP_S = 0.002
