#!/usr/bin/env python3
"""Writes robot/models/nao.urdf, gaitcoach's Nao H25 V5 model, from the published numbers.

Offsets, joint limits, masses and centres of mass are Aldebaran's published figures (see
docs/robot-model.md). Inertia tensors are the published principal values where they are
published (torso, Head, thigh, tibia, foot, bicep); for the smaller links they are those of a
solid box of the link's mass and a plausible size, said below. Collision geometry is primitive:
boxes for the torso and the feet (the sole is 157 x 88 mm), capsules for limbs, a sphere for
the head. Link and joint names are those of the official ROS nao_description model.

Run it from the repository root: scripts/make-nao-urdf.py > robot/models/nao.urdf
"""
import math

FOOT_HEIGHT = 0.04511  # the V50 value: the FSR positions are published relative to it

# name: lower, upper, effort, velocity (V50 URDF values, nao-facts.md)
LIMITS = {
    "HeadYaw": (-2.08567, 2.08567, 1.547, 8.26797),
    "HeadPitch": (-0.671952, 0.514872, 1.532, 7.19407),
    "LShoulderPitch": (-2.08567, 2.08567, 1.329, 8.26797),
    "LShoulderRoll": (-0.314159, 1.32645, 1.7835, 7.19407),
    "LElbowYaw": (-2.08567, 2.08567, 1.547, 8.26797),
    "LElbowRoll": (-1.54462, -0.0349066, 1.532, 7.19407),
    "LWristYaw": (-1.82387, 1.82387, 0.4075, 24.6229),
    "LHand": (0.0, 1.0, 0.292, 8.33),
    "LHipYawPitch": (-1.14529, 0.740718, 3.348, 4.16174),
    "LHipRoll": (-0.379435, 0.79046, 3.348, 4.16174),
    "LHipPitch": (-1.53589, 0.48398, 3.023, 6.40239),
    "LKneePitch": (-0.0923279, 2.11255, 3.023, 6.40239),
    "LAnklePitch": (-1.18944, 0.922581, 3.023, 6.40239),
    "LAnkleRoll": (-0.397761, 0.768992, 3.348, 4.16174),
    "RHipYawPitch": (-1.14529, 0.740718, 3.348, 4.16174),
    "RHipRoll": (-0.79046, 0.379435, 3.348, 4.16174),
    "RHipPitch": (-1.53589, 0.48398, 3.0226, 6.40239),
    "RKneePitch": (-0.0923279, 2.11255, 3.0226, 6.40239),
    "RAnklePitch": (-1.1863, 0.932006, 3.0226, 6.40239),
    "RAnkleRoll": (-0.768992, 0.397761, 3.348, 4.16174),
    "RShoulderPitch": (-2.08567, 2.08567, 1.329, 8.26797),
    "RShoulderRoll": (-1.32645, 0.314159, 1.783, 7.19407),
    "RElbowYaw": (-2.08567, 2.08567, 1.547, 8.26797),
    "RElbowRoll": (0.0349066, 1.54462, 1.532, 7.19407),
    "RWristYaw": (-1.82387, 1.82387, 0.4075, 24.6229),
    "RHand": (0.0, 1.0, 0.292, 8.33),
}


def box_inertia(mass, sx, sy, sz):
    return (mass * (sy * sy + sz * sz) / 12.0, mass * (sx * sx + sz * sz) / 12.0,
            mass * (sx * sx + sy * sy) / 12.0)


# link: mass, com (left side), principal inertia (ixx, iyy, izz)
LINKS = {
    "torso": (1.04956, (-0.00413, 0.0, 0.04342), (3.08e-3, 2.88e-3, 1.59e-3)),
    "Neck": (0.07842, (-1e-5, 0.0, -0.02742), box_inertia(0.07842, 0.03, 0.03, 0.055)),
    "Head": (0.60533, (-0.00112, 0.0, 0.05258), (9.58e-4, 8.17e-4, 9.85e-4)),
    "LShoulder": (0.09304, (-0.00165, -0.02663, 0.00014), box_inertia(0.09304, 0.04, 0.05, 0.04)),
    "LBicep": (0.15777, (0.02455, 0.00563, 0.0033), (8.72e-5, 2.75e-4, 2.42e-4)),
    "LElbow": (0.06483, (-0.02744, 0.0, -0.00014), box_inertia(0.06483, 0.05, 0.035, 0.035)),
    "LForeArm": (0.07761, (0.02556, 0.00281, 0.00076), box_inertia(0.07761, 0.06, 0.04, 0.035)),
    "l_wrist": (0.18533, (0.03434, -0.00088, 0.00308), box_inertia(0.18533, 0.08, 0.05, 0.04)),
    "LPelvis": (0.06981, (-0.00781, -0.01114, 0.02661), box_inertia(0.06981, 0.04, 0.04, 0.05)),
    "LHip": (0.14053, (-0.01549, 0.00029, -0.00515), box_inertia(0.14053, 0.06, 0.05, 0.04)),
    "LThigh": (0.38968, (0.00138, 0.00221, -0.05373), (5.10e-4, 4.65e-4, 3.01e-4)),
    "LTibia": (0.30142, (0.00453, 0.00225, -0.04936), (4.46e-4, 3.88e-4, 1.86e-4)),
    "LAnklePitch": (0.13416, (0.00045, 0.00029, 0.00685), box_inertia(0.13416, 0.05, 0.05, 0.04)),
    "l_ankle": (0.17184, (0.02542, 0.0033, -0.03239), (8.73e-5, 3.53e-4, 4.13e-4)),
}

out = []
w = out.append


def mirror_name(name):
    if name.startswith("L"):
        return "R" + name[1:]
    if name.startswith("l_"):
        return "r_" + name[2:]
    return name


def fmt(*values):
    return " ".join(f"{v:.6g}" if v != 0 else "0" for v in values)


def inertial(name, side):
    mass, com, inertia = LINKS[name]
    sy = -1.0 if side == "R" else 1.0
    w(f'    <inertial>')
    w(f'      <mass value="{mass}"/>')
    w(f'      <origin xyz="{fmt(com[0], sy * com[1], com[2])}" rpy="0 0 0"/>')
    w(f'      <inertia ixx="{inertia[0]:.6g}" ixy="0" ixz="0" iyy="{inertia[1]:.6g}" iyz="0" '
      f'izz="{inertia[2]:.6g}"/>')
    w(f'    </inertial>')


def collision(kind, xyz=(0, 0, 0), rpy=(0, 0, 0), **size):
    name = ' name="capsule"' if kind == "capsule" else ""
    w(f'    <collision{name}>')
    w(f'      <origin xyz="{fmt(*xyz)}" rpy="{fmt(*rpy)}"/>')
    if kind == "box":
        w(f'      <geometry><box size="{fmt(*size["size"])}"/></geometry>')
    elif kind == "sphere":
        w(f'      <geometry><sphere radius="{size["radius"]}"/></geometry>')
    else:  # capsule: a cylinder whose length is the capsule's total length
        w(f'      <geometry><cylinder radius="{size["radius"]}" length="{size["length"]}"/>'
          f'</geometry>')
    w(f'    </collision>')


def link(name, side="L", shapes=()):
    real = name if side == "L" else mirror_name(name)
    w(f'  <link name="{real}">')
    if name in LINKS:
        inertial(name, side)
    for shape in shapes:
        kind, kw = shape
        kw = dict(kw)
        if side == "R" and "xyz" in kw:
            x, y, z = kw["xyz"]
            kw["xyz"] = (x, -y, z)
        collision(kind, **kw)
    w('  </link>')


def frame(name):
    w(f'  <link name="{name}"/>')


def joint(name, parent, child, xyz, axis=None, kind="revolute", rpy=(0, 0, 0), mimic=None):
    w(f'  <joint name="{name}" type="{kind}">')
    w(f'    <parent link="{parent}"/>')
    w(f'    <child link="{child}"/>')
    w(f'    <origin xyz="{fmt(*xyz)}" rpy="{fmt(*rpy)}"/>')
    if kind != "fixed":
        w(f'    <axis xyz="{fmt(*axis)}"/>')
        lo, hi, effort, vel = LIMITS[name]
        w(f'    <limit lower="{lo}" upper="{hi}" effort="{effort}" velocity="{vel}"/>')
    if mimic:
        w(f'    <mimic joint="{mimic}" multiplier="1" offset="0"/>')
    w('  </joint>')


w('<?xml version="1.0"?>')
w('<!-- gaitcoach: Nao H25 V5. Generated by scripts/make-nao-urdf.py; edit that, not this. -->')
w('<robot name="NaoH25V50">')
frame("base_link")
joint("base_link_fixedjoint", "base_link", "torso", (0, 0, 0), kind="fixed")
link("torso", shapes=[("box", dict(xyz=(-0.01, 0, 0.045), size=(0.09, 0.12, 0.15)))])
frame("ImuTorsoAccelerometer_frame")
joint("Accelerometer_sensor_fixedjoint", "torso", "ImuTorsoAccelerometer_frame",
      (-0.008, 0.00606, 0.027), kind="fixed")
frame("ImuTorsoGyrometer_frame")
joint("Gyrometer_sensor_fixedjoint", "torso", "ImuTorsoGyrometer_frame", (-0.008, 0.006, 0.029),
      kind="fixed")

# Head
link("Neck")
joint("HeadYaw", "torso", "Neck", (0, 0, 0.1265), (0, 0, 1))
link("Head", shapes=[("sphere", dict(xyz=(0, 0, 0.058), radius=0.062))])
joint("HeadPitch", "Neck", "Head", (0, 0, 0), (0, 1, 0))
frame("gaze")
joint("gaze_joint", "Head", "gaze", (0.05871, 0, 0.06364), kind="fixed")
frame("CameraTop_frame")
joint("CameraTop_sensor_fixedjoint", "Head", "CameraTop_frame", (0.05871, 0, 0.06364),
      kind="fixed", rpy=(0, math.radians(1.2), 0))
frame("CameraBottom_frame")
joint("CameraBottom_sensor_fixedjoint", "Head", "CameraBottom_frame", (0.05071, 0, 0.01774),
      kind="fixed", rpy=(0, math.radians(39.7), 0))

HALF_PI = math.pi / 2
for side in ("L", "R"):
    s = 1.0 if side == "L" else -1.0
    n = (lambda x: x) if side == "L" else mirror_name
    # Arm
    link("LShoulder", side)
    joint(n("LShoulderPitch"), "torso", n("LShoulder"), (0, s * 0.098, 0.1), (0, 1, 0))
    link("LBicep", side, [("capsule", dict(xyz=(0.055, 0.0, 0.0), rpy=(0, HALF_PI, 0),
                                            radius=0.025, length=0.09))])
    joint(n("LShoulderRoll"), n("LShoulder"), n("LBicep"), (0, 0, 0), (0, 0, 1))
    link("LElbow", side)
    joint(n("LElbowYaw"), n("LBicep"), n("LElbow"), (0.105, s * 0.015, 0), (1, 0, 0))
    link("LForeArm", side)
    joint(n("LElbowRoll"), n("LElbow"), n("LForeArm"), (0, 0, 0), (0, 0, 1))
    link("l_wrist", side, [("capsule", dict(xyz=(0.035, 0.0, -0.005), rpy=(0, HALF_PI, 0),
                                             radius=0.022, length=0.1))])
    joint(n("LWristYaw"), n("LForeArm"), n("l_wrist"), (0.05595, 0, 0), (1, 0, 0))
    frame(n("l_gripper"))
    joint(n("LHand"), n("l_wrist"), n("l_gripper"), (0.05775, 0, -0.01231), (1, 0, 0))
    # Leg
    link("LPelvis", side)
    joint(n("LHipYawPitch"), "torso", n("LPelvis"), (0, s * 0.05, -0.085),
          (0, 0.707107, -0.707107 * s), mimic=None if side == "L" else "LHipYawPitch")
    link("LHip", side)
    joint(n("LHipRoll"), n("LPelvis"), n("LHip"), (0, 0, 0), (1, 0, 0))
    link("LThigh", side, [("capsule", dict(xyz=(0, 0, -0.05), radius=0.028, length=0.096))])
    joint(n("LHipPitch"), n("LHip"), n("LThigh"), (0, 0, 0), (0, 1, 0))
    link("LTibia", side, [("capsule", dict(xyz=(0, 0, -0.05), radius=0.025, length=0.09))])
    joint(n("LKneePitch"), n("LThigh"), n("LTibia"), (0, 0, -0.1), (0, 1, 0))
    link("LAnklePitch", side)
    joint(n("LAnklePitch"), n("LTibia"), n("LAnklePitch"), (0, 0, -0.1029), (0, 1, 0))
    # The sole: x -0.047..0.11, y -0.038..0.050 on the left foot (157 x 88 mm), 25 mm thick.
    link("l_ankle", side, [("box", dict(xyz=(0.0315, 0.006, -FOOT_HEIGHT + 0.0125),
                                         size=(0.157, 0.088, 0.025)))])
    joint(n("LAnkleRoll"), n("LAnklePitch"), n("l_ankle"), (0, 0, 0), (1, 0, 0))
    frame(n("l_sole"))
    joint(f"{side}Leg_effector_fixedjoint", n("l_ankle"), n("l_sole"), (0, 0, -FOOT_HEIGHT),
          kind="fixed")
    # FSR positions in the ankle frame, as published for each foot.
    fsr = {"L": {"FL": (0.07025, 0.0299), "FR": (0.07025, -0.0231), "RL": (-0.03025, 0.0299),
                 "RR": (-0.02965, -0.0191)},
           "R": {"FL": (0.07025, 0.0231), "FR": (0.07025, -0.0299), "RL": (-0.03025, 0.0191),
                 "RR": (-0.02965, -0.0299)}}[side]
    names = {"FL": "FrontLeft", "FR": "FrontRight", "RL": "RearLeft", "RR": "RearRight"}
    for key in ("FL", "FR", "RL", "RR"):
        x, y = fsr[key]
        frame(f"{side}Fsr{key}_frame")
        joint(f"{side}Foot/FSR/{names[key]}_sensor_fixedjoint", n("l_ankle"),
              f"{side}Fsr{key}_frame", (x, y, -FOOT_HEIGHT), kind="fixed")
w('</robot>')
print("\n".join(out))
