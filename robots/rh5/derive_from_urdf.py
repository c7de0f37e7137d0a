"""Derive ``rh5.xml`` (MJCF) from the published RH5 URDF's figures.

The URDF (ARC-OPT/wbc, BSD-3-Clause) is *not* part of this project; this script
reads its numbers (link origins, joint axes, masses, inertias, limits, the foot
support and camera frames) and writes the project's own primitive-shape model:

* the 7 locked joints (head pitch/roll/yaw, wrist yaw/pitch of both arms) and
  all fixed joints are folded into their parent body: masses, centres of mass
  and inertias are combined exactly (parallel-axis theorem);
* every remaining revolute joint becomes one MJCF body with one hinge, so that
  ``pinocchio.buildModelFromMJCF`` sees one joint per body (no composite joints);
* sites are put on jointed bodies only (pin 4.0 loses offsets of sites in nested
  jointless bodies: a head camera site came out 0.66 m too low; tests/robot/test_model.py
  checks every frame's placement against MuJoCo);
* the standing keyframe is solved so both soles rest flat on the floor.

Run from the repository root::

    python robots/rh5/derive_from_urdf.py ../shared/reference/rh5/rh5.urdf

The result is committed; this script documents how every number was obtained.
"""

from __future__ import annotations

import argparse
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent

LOCKED_JOINTS = (
    "HeadPitch", "HeadRoll", "HeadYaw",
    "ALWristYaw", "ALWristPitch", "ARWristYaw", "ARWristPitch",
)
ROOT_LINK = "RH5_Root_Link"
# Order of the kinematic tree in the file (and so of q in both engines):
# left leg, right leg, torso, left arm, right arm.
CHILD_ORDER = ("LLHip1", "LRHip1", "BodyPitch", "ALShoulder", "ARShoulder")

# Armature (reflected rotor inertia) is not in the URDF; the prototype's values: legs and
# torso 0.05 kg m^2, arms 0.02 kg m^2 (with them Pinocchio and MuJoCo agree on M(q) and
# b(q, dq): tests/robot/test_model.py).
ARMATURE_LEGS_TORSO = 0.05
ARMATURE_ARMS = 0.02

# Sole: the URDF's FL/FR_SupportCenter frame, 0.1034 m below the ankle pitch axis.
# Contact spheres span x -0.07..0.13, y +-0.04 around it: a 0.20 x 0.08 m rectangle.
# The collision box adds 1 cm on every side (the spheres' radius is 1.7 cm).
FOOT_BOX_HALF = (0.11, 0.05, 0.015)

# Standing posture (the prototype's; tests/robot/test_model.py checks the soles rest flat
# and the CoM is over them, test_physics.py that the servos hold it): knees slightly bent; arms a little out,
# upper arms turned so the elbows bend forward (at zero they bend inward).
STANDING = {
    "LLHip3": -0.264, "LLKnee": 0.6, "LLAnklePitch": -0.336,
    "LRHip3": -0.264, "LRKnee": 0.6, "LRAnklePitch": -0.336,
    "ALShoulder2": 0.2, "ALShoulder3": -1.57, "ALElbow": -0.4,
    "ARShoulder2": -0.2, "ARShoulder3": 1.57, "ARElbow": 0.4,
}


# ----------------------------------------------------------------------------
# small SE(3) helpers
# ----------------------------------------------------------------------------
def rpy_matrix(r: float, p: float, y: float) -> np.ndarray:
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def homogeneous(xyz, rpy) -> np.ndarray:
    t = np.eye(4)
    t[:3, :3] = rpy_matrix(*rpy)
    t[:3, 3] = xyz
    return t


def quat_wxyz(r: np.ndarray) -> np.ndarray:
    """Rotation matrix -> unit quaternion (w, x, y, z), MuJoCo's order."""
    w = np.sqrt(max(0.0, 1.0 + r[0, 0] + r[1, 1] + r[2, 2])) / 2.0
    x = np.sqrt(max(0.0, 1.0 + r[0, 0] - r[1, 1] - r[2, 2])) / 2.0
    y = np.sqrt(max(0.0, 1.0 - r[0, 0] + r[1, 1] - r[2, 2])) / 2.0
    z = np.sqrt(max(0.0, 1.0 - r[0, 0] - r[1, 1] + r[2, 2])) / 2.0
    x = np.copysign(x, r[2, 1] - r[1, 2])
    y = np.copysign(y, r[0, 2] - r[2, 0])
    z = np.copysign(z, r[1, 0] - r[0, 1])
    q = np.array([w, x, y, z])
    return q / np.linalg.norm(q)


def fmt(values, digits: int = 9) -> str:
    out = []
    for v in np.atleast_1d(values):
        v = 0.0 if abs(v) < 10 ** (-digits) else float(v)
        out.append(f"{v:.{digits}g}")
    return " ".join(out)


# ----------------------------------------------------------------------------
# URDF reading
# ----------------------------------------------------------------------------
@dataclass
class Part:
    """A rigid mass in a body's frame."""

    mass: float
    com: np.ndarray
    inertia: np.ndarray  # about the com, in the body frame


@dataclass
class Body:
    name: str
    joint: str | None  # hinge name; None for the free-flyer root
    parent: "Body | None"
    placement: np.ndarray  # 4x4 pose in the parent body frame
    axis: np.ndarray | None
    limits: dict = field(default_factory=dict)
    parts: list[Part] = field(default_factory=list)
    frames: dict[str, np.ndarray] = field(default_factory=dict)  # link name -> 4x4 in this body
    children: list["Body"] = field(default_factory=list)

    def combined(self) -> Part:
        mass = sum(p.mass for p in self.parts)
        com = sum(p.mass * p.com for p in self.parts) / mass
        inertia = np.zeros((3, 3))
        for p in self.parts:
            d = p.com - com
            inertia += p.inertia + p.mass * (d @ d * np.eye(3) - np.outer(d, d))
        return Part(mass, com, inertia)


def _floats(text: str | None, n: int = 3) -> np.ndarray:
    return np.zeros(n) if text is None else np.array([float(v) for v in text.split()])


def read_urdf(path: Path) -> Body:
    root = ET.parse(path).getroot()
    links = {link.get("name"): link for link in root.findall("link")}
    joints_of: dict[str, list] = {}
    for joint in root.findall("joint"):
        joints_of.setdefault(joint.find("parent").get("link"), []).append(joint)

    def order(joint):
        name = joint.get("name")
        return CHILD_ORDER.index(name) if name in CHILD_ORDER else len(CHILD_ORDER)

    def walk(link_name: str, body: Body, t_body_link: np.ndarray) -> None:
        link = links[link_name]
        body.frames[link_name] = t_body_link
        inertial = link.find("inertial")
        if inertial is not None:
            origin = inertial.find("origin")
            t_link_inertial = homogeneous(
                _floats(origin.get("xyz") if origin is not None else None),
                _floats(origin.get("rpy") if origin is not None else None),
            )
            t = t_body_link @ t_link_inertial
            a = inertial.find("inertia").attrib
            i_local = np.array([
                [float(a["ixx"]), float(a["ixy"]), float(a["ixz"])],
                [float(a["ixy"]), float(a["iyy"]), float(a["iyz"])],
                [float(a["ixz"]), float(a["iyz"]), float(a["izz"])],
            ])
            r = t[:3, :3]
            body.parts.append(
                Part(float(inertial.find("mass").get("value")), t[:3, 3].copy(), r @ i_local @ r.T)
            )
        for joint in sorted(joints_of.get(link_name, []), key=order):
            origin = joint.find("origin")
            t_link_child = homogeneous(_floats(origin.get("xyz")), _floats(origin.get("rpy")))
            child = joint.find("child").get("link")
            name = joint.get("name")
            if joint.get("type") == "revolute" and name not in LOCKED_JOINTS:
                lim = joint.find("limit").attrib
                new = Body(
                    name=child, joint=name, parent=body, placement=t_body_link @ t_link_child,
                    axis=_floats(joint.find("axis").get("xyz")),
                    limits={k: float(v) for k, v in lim.items()},
                )
                body.children.append(new)
                walk(child, new, np.eye(4))
            else:  # fixed, or locked at zero: fold into this body
                walk(child, body, t_body_link @ t_link_child)

    base = Body(name=ROOT_LINK, joint=None, parent=None, placement=np.eye(4), axis=None)
    walk(ROOT_LINK, base, np.eye(4))
    return base


def all_bodies(body: Body):
    yield body
    for child in body.children:
        yield from all_bodies(child)


# ----------------------------------------------------------------------------
# primitive geometry
# ----------------------------------------------------------------------------
GREY, DARK, ORANGE = "robot_grey", "robot_dark", "robot_accent"  # accent: teal, no target colour


def sole_frame(body: Body) -> np.ndarray:
    """The URDF's foot support-centre frame, in the ankle-pitch body."""
    return body.frames["FL_SupportCenter" if body.name.startswith("LL") else "FR_SupportCenter"]


def wrist_end(body: Body) -> np.ndarray:
    """End of the hand capsule: the wrist force-torque frame pushed 15 cm outward."""
    ft = body.frames["ALWrist_FT" if body.name.startswith("AL") else "ARWrist_FT"]
    return ft[:3, 3] + ft[:3, :3] @ np.array([0.0, 0.0, 0.15])


def geometry(body: Body) -> list[str]:
    """Primitive visual/collision geoms of one body, in its frame."""
    geoms: list[str] = []
    name = body.name

    def bone(a, b, radius, material, collide=True):
        if np.linalg.norm(np.asarray(b) - np.asarray(a)) < 0.02:
            return
        cls = "collision" if collide else "visual"
        geoms.append(
            f'<geom class="{cls}" type="capsule" fromto="{fmt(a, 6)} {fmt(b, 6)}" '
            f'size="{radius}" material="{material}"/>'
        )

    def box(pos, half, material, collide=True, euler=None):
        cls = "collision" if collide else "visual"
        rot = f' euler="{fmt(euler, 6)}"' if euler is not None else ""
        geoms.append(
            f'<geom class="{cls}" type="box" pos="{fmt(pos, 6)}" size="{fmt(half, 6)}"{rot} '
            f'material="{material}"/>'
        )

    if name == ROOT_LINK:  # pelvis between the hips
        box((0.06, 0.0, 0.07), (0.09, 0.15, 0.08), DARK)
    elif name == "BodyYaw_Link":  # chest and head (head joints are locked)
        box((-0.02, 0.0, 0.32), (0.12, 0.17, 0.2), GREY)
        bone((-0.01, 0.0, 0.52), (0.0, 0.0, 0.6), 0.045, DARK)
        box((0.03, 0.0, 0.72), (0.085, 0.09, 0.1), ORANGE)
    elif name.endswith("Knee_Link"):  # shank: knee axis to ankle
        c = [b for b in body.children][0]
        bone((0, 0, 0), c.placement[:3, 3], 0.05, GREY)
    elif name.endswith("Hip3_Link"):  # thigh: hip to knee
        c = body.children[0]
        bone((0, 0, 0), c.placement[:3, 3], 0.065, DARK)
    elif name.endswith("AnklePitch_Link"):
        p = sole_frame(body)[:3, 3] + np.array([0.0, 0.0, FOOT_BOX_HALF[2]])
        geoms.append(
            f'<geom class="foot" type="box" pos="{fmt(p, 6)}" size="{fmt(FOOT_BOX_HALF, 6)}" '
            f'material="{DARK}" name="{"left" if name.startswith("LL") else "right"}_foot"/>'
        )
        bone((0, 0, 0), (0.0, 0.0, -0.06), 0.035, GREY, collide=False)
    elif name.endswith("Shoulder3_Link"):  # upper arm
        c = body.children[0]
        bone((0, 0, 0), c.placement[:3, 3], 0.045, GREY)
    elif name.endswith("Elbow_Link"):  # forearm
        c = body.children[0]
        bone((0, 0, 0), c.placement[:3, 3], 0.04, DARK)
    elif name.endswith("WristRoll_Link"):  # wrist and hand (wrist yaw/pitch locked)
        bone((0, 0, 0), wrist_end(body), 0.035, ORANGE)
    return geoms


# ----------------------------------------------------------------------------
# MJCF writing
# ----------------------------------------------------------------------------
def servo_class(joint: str) -> str:
    return "servo_arm" if joint.startswith("A") else "servo_leg"


def armature(joint: str) -> float:
    return ARMATURE_ARMS if joint.startswith("A") else ARMATURE_LEGS_TORSO


def body_xml(body: Body, indent: str) -> list[str]:
    p = body.combined()
    t = body.placement
    cls = ' childclass="rh5"' if body.parent is None else ""
    lines = [f'{indent}<body name="{body.name}"{cls} pos="{fmt(t[:3, 3])}" '
             f'quat="{fmt(quat_wxyz(t[:3, :3]))}">']
    ind = indent + "  "
    if body.joint is None:
        lines.append(f'{ind}<freejoint name="root_joint"/>')
    else:
        lim = body.limits
        lines.append(
            f'{ind}<joint name="{body.joint}" axis="{fmt(body.axis)}" '
            f'range="{fmt([lim["lower"], lim["upper"]])}" '
            f'actuatorfrcrange="{fmt([-lim["effort"], lim["effort"]])}" '
            f'armature="{armature(body.joint)}"/>'
        )
    i = p.inertia
    lines.append(
        f'{ind}<inertial pos="{fmt(p.com)}" mass="{fmt(p.mass)}" '
        f'fullinertia="{fmt([i[0, 0], i[1, 1], i[2, 2], i[0, 1], i[0, 2], i[1, 2]], 10)}"/>'
    )
    lines += [ind + g for g in geometry(body)]
    lines += sites(body, ind)
    for child in body.children:
        lines += body_xml(child, ind)
    lines.append(f"{indent}</body>")
    return lines


def sites(body: Body, ind: str) -> list[str]:
    out = []
    if body.name == ROOT_LINK:
        out.append(f'{ind}<site name="imu" pos="0 0 0" size="0.01" rgba="1 0 0 0"/>')
    if body.name.endswith("AnklePitch_Link"):
        side = "left" if body.name.startswith("LL") else "right"
        frame = sole_frame(body)
        out.append(
            f'{ind}<site name="{side}_sole" pos="{fmt(frame[:3, 3])}" size="0.01" rgba="1 0 0 0"/>'
        )
    if body.name == "BodyYaw_Link":
        left = body.frames["Camera_Left_Link"][:3, 3]
        right = body.frames["Camera_Right_Link"][:3, 3]
        mid = (left + right) / 2
        # MuJoCo cameras look along -z with +y up: x = -head y (right), y = head z (up).
        axes = "0 -1 0 0 0 1"
        out.append(
            f'{ind}<camera name="head_camera" pos="{fmt(mid)}" xyaxes="{axes}" fovy="120"/>'
        )
        out.append(
            f'{ind}<site name="head_camera" pos="{fmt(mid)}" xyaxes="{axes}" size="0.01" '
            f'rgba="0 1 0 0"/>'
        )
    return out


def model_xml(base: Body, keyframe_qpos: np.ndarray | None) -> str:
    bodies = list(all_bodies(base))[1:]
    actuators = [
        f'    <position name="{b.joint}" joint="{b.joint}" class="{servo_class(b.joint)}" '
        f'forcerange="{fmt([-b.limits["effort"], b.limits["effort"]])}"/>'
        for b in bodies
    ]
    velocity = [f'    <numeric name="velocity_limit/{b.joint}" data="{fmt(b.limits["velocity"])}"/>'
                for b in bodies]
    key = ""
    if keyframe_qpos is not None:
        ctrl = keyframe_qpos[7:]
        key = (
            "  <keyframe>\n"
            f'    <key name="standing" qpos="{fmt(keyframe_qpos, 12)}" ctrl="{fmt(ctrl, 12)}"/>\n'
            "  </keyframe>\n"
        )
    return f"""<!-- RH5 humanoid, 25 actuated joints + free flyer (nq=32, nv=31).
     Generated by robots/rh5/derive_from_urdf.py from the published RH5 figures
     (ARC-OPT/wbc, BSD-3-Clause); see README.md. Do not edit by hand. -->
<mujoco model="rh5">
  <compiler angle="radian" autolimits="true" inertiafromgeom="false"/>
  <option timestep="0.002" integrator="implicitfast"/>

  <default>
    <default class="rh5">
      <joint damping="0" frictionloss="0"/>
      <geom contype="0" conaffinity="0" group="2" density="0"/>
      <default class="visual">
        <geom contype="0" conaffinity="0" group="2"/>
      </default>
      <!-- robot geoms collide with the world (bit 1) but never with each other -->
      <default class="collision">
        <geom contype="2" conaffinity="1" group="1" condim="3" friction="1 0.005 0.0001"/>
      </default>
      <default class="foot">
        <geom contype="2" conaffinity="1" group="1" condim="3" friction="1 0.005 0.0001"
              solref="0.005 1" solimp="0.95 0.99 0.001"/>
      </default>
      <!-- joint position servos, kv = 2 sqrt(kp); ctrl limited to the joint range.
           Legs and torso need kp above about 500 to hold the 65 kg robot upright
           with gravity feed-forward alone (kp 300 tips over within 5 s). -->
      <default class="servo_leg">
        <position kp="600" kv="48.99" inheritrange="1"/>
      </default>
      <default class="servo_arm">
        <position kp="300" kv="34.64" inheritrange="1"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="{GREY}" rgba="0.72 0.74 0.78 1"/>
    <material name="{DARK}" rgba="0.22 0.24 0.28 1"/>
    <material name="{ORANGE}" rgba="0.25 0.55 0.58 1"/>
  </asset>

  <worldbody>
{chr(10).join(body_xml(base, "    "))}
  </worldbody>

  <actuator>
{chr(10).join(actuators)}
  </actuator>

  <custom>
    <!-- joint velocity limits [rad/s]: MJCF has no field Pinocchio reads for them -->
{chr(10).join(velocity)}
  </custom>
{key}</mujoco>
"""


def solve_standing(xml: str) -> np.ndarray:
    """Standing qpos: the STANDING posture, with hip and ankle pitch shifted by the
    same angle (feet stay flat) until the CoM is above the sole midpoint, and the
    base placed so both soles rest on z=0 with their midpoint at the origin."""
    import mujoco

    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)

    def pose(shift: float) -> tuple[np.ndarray, float]:
        qpos = model.qpos0.copy()
        for joint, value in STANDING.items():
            qpos[model.joint(joint).qposadr[0]] = value
        for side in ("LL", "LR"):
            qpos[model.joint(side + "Hip3").qposadr[0]] += shift
            qpos[model.joint(side + "AnklePitch").qposadr[0]] -= shift
        qpos[:7] = (0, 0, 0, 1, 0, 0, 0)
        data.qpos[:] = qpos
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        soles = np.array([data.site(s).xpos for s in ("left_sole", "right_sole")])
        mid = soles.mean(axis=0)
        qpos[0], qpos[1], qpos[2] = -mid[0], -mid[1], -mid[2]
        return qpos, data.subtree_com[1][0] - mid[0]

    lo, hi = -0.2, 0.2  # bisection on the CoM offset, monotonic in the shift
    sign_lo = np.sign(pose(lo)[1])
    assert sign_lo != np.sign(pose(hi)[1]), "CoM cannot be centred by the pitch shift"
    for _ in range(60):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if np.sign(pose(mid)[1]) == sign_lo else (lo, mid)
    return pose((lo + hi) / 2)[0]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("urdf", type=Path, nargs="?",
                        default=HERE.parents[1] / ".." / "shared" / "reference" / "rh5" / "rh5.urdf")
    parser.add_argument("--out", type=Path, default=HERE / "rh5.xml")
    args = parser.parse_args()
    base = read_urdf(args.urdf)
    xml = model_xml(base, None)
    qpos = solve_standing(xml)
    args.out.write_text(model_xml(base, qpos))
    n = len(list(all_bodies(base))) - 1
    mass = sum(b.combined().mass for b in all_bodies(base))
    print(f"wrote {args.out}: {n} hinges, {mass:.3f} kg, base height {qpos[2]:.4f} m")


if __name__ == "__main__":
    main()
