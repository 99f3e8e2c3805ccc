#!/usr/bin/env python3
"""Generates bigrasp's default robot (armar3.urdf, armar3.srdf, armar3.json) from the published
ARMAR-III kinematic parameters (docs: /work/shared/reference/armar3-kinematics.md, restated in the
tables below). Written for bigrasp; no third-party robot file is used.

Conventions (docs/kinematics.md):
  - Base frame Armar3_Base: +z up, +y forward, +x to the robot's right.
  - Every kinematic link frame is aligned with the base frame at the zero configuration, so every
    joint <origin> has rpy = 0 and xyz = (own origin - parent's origin); axes are the table's axes.
  - Only the end frames TCP / GCP / TCP Precision / TCP Power carry rotations (frame-orientation
    table; GCP z = approach direction into the object).
  - The published "Hand Palm 2" joint is never moved: it is a fixed joint here.
  - Platform x, y are not joints: they are the free planar placement X_WB of the base.
  - Collision shapes: boxes, cylinders and spheres sized after the reference's suggestion.

Run: python3 data/robots/armar3/generate_armar3.py   (writes next to this script)
"""
import json
import math
import os

DEG = math.pi / 180.0
S15 = math.sin(15 * DEG)
C15 = math.cos(15 * DEG)

# name, parent, type, origin in base at zero (m), axis in base, limits (deg)
ROWS = [
    ("Armar3_Base", None, "root", (0, 0, 0), None, None),
    ("Yaw_Platform", "Armar3_Base", "revolute", (0, 0, 0), (0, 0, 1), (-360, 360)),
    ("Platform", "Yaw_Platform", "fixed", (0, 0, 0), None, None),
    ("Hip_Pitch", "Platform", "revolute", (0, 0.158, 0.89), (1, 0, 0), (-45, 45)),
    ("Hip_Roll", "Hip_Pitch", "revolute", (0, 0.158, 0.89), (0, 1, 0), (-45, 45)),
    ("Hip_Yaw", "Hip_Roll", "revolute", (0, 0.158, 0.89), (0, 0, 1), (-45, 45)),
    ("Center_of_Arms", "Hip_Yaw", "fixed", (0, 0.123, 1.375), None, None),
    # Left arm
    ("Left_Arm_Base", "Center_of_Arms", "fixed", (-0.232, 0.123, 1.375), None, None),
    ("Shoulder_1_L", "Left_Arm_Base", "revolute", (-0.232, 0.123, 1.375), (-1, 0, 0), (-106.91, 80)),
    ("Shoulder_2_L", "Shoulder_1_L", "revolute", (-0.232, 0.123, 1.375), (0, -1, 0), (-94.62, 13.85)),
    ("Upperarm_L", "Shoulder_2_L", "revolute", (-0.232, 0.123, 1.375), (0.259, 0, 0.966), (-69.65, 108.25)),
    ("Elbow_L", "Upperarm_L", "revolute", (-0.3122, 0.143, 1.0756), (0.966, 0, -0.259), (-122.96, 55)),
    ("Underarm_L", "Elbow_L", "revolute", (-0.3195, 0.143, 1.0775), (0, -1, 0), (-108.25, 69.65)),
    ("Wrist_1_L", "Underarm_L", "revolute", (-0.3195, 0.383, 1.0775), (-0.259, 0, -0.966), (-29.36, 24.11)),
    ("Wrist_2_L", "Wrist_1_L", "revolute", (-0.3195, 0.383, 1.0775), (-0.966, 0, 0.259), (-38.4, 44.32)),
    ("EndArmL", "Wrist_2_L", "fixed", (-0.3195, 0.383, 1.0775), None, None),
    # Right arm
    ("Right_Arm_Base", "Center_of_Arms", "fixed", (0.232, 0.123, 1.375), None, None),
    ("Shoulder_1_R", "Right_Arm_Base", "revolute", (0.232, 0.123, 1.375), (-1, 0, 0), (-106.94, 80)),
    ("Shoulder_2_R", "Shoulder_1_R", "revolute", (0.232, 0.123, 1.375), (0, -1, 0), (-13.85, 94.62)),
    ("Upperarm_R", "Shoulder_2_R", "revolute", (0.232, 0.123, 1.375), (-0.259, 0, 0.966), (-108.11, 73.94)),
    ("Elbow_R", "Upperarm_R", "revolute", (0.3122, 0.143, 1.0756), (0.966, 0, 0.259), (-114.58, 55)),
    ("Underarm_R", "Elbow_R", "revolute", (0.3195, 0.143, 1.0775), (0, -1, 0), (-69.65, 108.25)),
    ("Wrist_1_R", "Underarm_R", "revolute", (0.3195, 0.383, 1.0775), (0.259, 0, -0.966), (-29.18, 29.88)),
    ("Wrist_2_R", "Wrist_1_R", "revolute", (0.3195, 0.383, 1.0775), (-0.966, 0, -0.259), (-30.9, 50.87)),
    ("EndArmR", "Wrist_2_R", "fixed", (0.3195, 0.383, 1.0775), None, None),
]

# Hands: (side sign sx: -1 left, +1 right). Table values for the left hand; the right hand mirrors x.
HAND_L = [
    ("Hand_L_Base", "EndArmL", "fixed", (-0.3195, 0.383, 1.0775), None, None),
    ("TCP_L", "Hand_L_Base", "fixed", (-0.3195, 0.513, 1.0775), None, None),
    ("GCP_L", "Hand_L_Base", "fixed", (-0.2898, 0.473, 1.111), None, None),
    ("TCP_L_Precision", "Hand_L_Base", "fixed", (-0.2977, 0.527, 1.1586), None, None),
    ("TCP_L_Power", "Hand_L_Base", "fixed", (-0.2911, 0.498, 1.1217), None, None),
    ("Hand_Palm_1_L", "Hand_L_Base", "fixed", (-0.3195, 0.419, 1.0775), None, None),
    # Published as revolute (-90..90 deg) but never moved: fixed at 0.
    ("Hand_Palm_2_L", "Hand_Palm_1_L", "fixed", (-0.3303, 0.4482, 1.0894), None, None),
    ("Pinky_L", "Hand_Palm_2_L", "fixed", (-0.2598, 0.4886, 1.0705), None, None),
    ("Pinky_L_J0", "Pinky_L", "revolute", (-0.2598, 0.4886, 1.0705), (0.966, 0, -0.259), (0, 180)),
    ("Pinky_L_J1", "Pinky_L_J0", "revolute", (-0.2598, 0.5289, 1.0705), (0.966, 0, -0.259), (0, 180)),
    ("Ring_L", "Hand_Palm_2_L", "fixed", (-0.281, 0.4886, 1.0762), None, None),
    ("Ring_L_J0", "Ring_L", "revolute", (-0.281, 0.4886, 1.0762), (0.966, 0, -0.259), (0, 180)),
    ("Ring_L_J1", "Ring_L_J0", "revolute", (-0.281, 0.5289, 1.0762), (0.966, 0, -0.259), (0, 180)),
    ("Middle_L", "Hand_Palm_2_L", "fixed", (-0.3042, 0.4886, 1.0824), None, None),
    ("Middle_L_J0", "Middle_L", "revolute", (-0.3042, 0.4886, 1.0824), (0.966, 0, -0.259), (0, 180)),
    ("Middle_L_J1", "Middle_L_J0", "revolute", (-0.3042, 0.5289, 1.0824), (0.966, 0, -0.259), (0, 180)),
    ("Index_L", "Hand_Palm_2_L", "fixed", (-0.3303, 0.4884, 1.0894), None, None),
    ("Index_L_J0", "Index_L", "revolute", (-0.3303, 0.4884, 1.0894), (0.966, 0, -0.259), (0, 180)),
    ("Index_L_J1", "Index_L_J0", "revolute", (-0.3303, 0.5286, 1.0894), (0.966, 0, -0.259), (0, 180)),
    ("Thumb_L", "Hand_Palm_1_L", "fixed", (-0.3068, 0.4482, 1.1247), None, None),
    ("Thumb_L_J0", "Thumb_L", "revolute", (-0.3068, 0.4482, 1.1247), (-0.966, 0, 0.259), (0, 180)),
    ("Thumb_L_J1", "Thumb_L_J0", "revolute", (-0.2964, 0.4482, 1.1636), (-0.966, 0, 0.259), (0, 180)),
]
# Right hand from the table (axes are not a pure mirror of the left hand's: written out).
HAND_R = [
    ("Hand_R_Base", "EndArmR", "fixed", (0.3195, 0.383, 1.0775), None, None),
    ("TCP_R", "Hand_R_Base", "fixed", (0.3195, 0.513, 1.0775), None, None),
    ("GCP_R", "Hand_R_Base", "fixed", (0.2898, 0.473, 1.111), None, None),
    ("TCP_R_Precision", "Hand_R_Base", "fixed", (0.2977, 0.527, 1.1586), None, None),
    ("TCP_R_Power", "Hand_R_Base", "fixed", (0.2911, 0.498, 1.1217), None, None),
    ("Hand_Palm_1_R", "Hand_R_Base", "fixed", (0.3195, 0.419, 1.0775), None, None),
    ("Hand_Palm_2_R", "Hand_Palm_1_R", "fixed", (0.3303, 0.4482, 1.0894), None, None),
    ("Pinky_R", "Hand_Palm_2_R", "fixed", (0.2598, 0.4886, 1.0705), None, None),
    ("Pinky_R_J0", "Pinky_R", "revolute", (0.2598, 0.4886, 1.0705), (0.966, 0, 0.259), (0, 180)),
    ("Pinky_R_J1", "Pinky_R_J0", "revolute", (0.2598, 0.5289, 1.0705), (0.966, 0, 0.259), (0, 180)),
    ("Ring_R", "Hand_Palm_2_R", "fixed", (0.281, 0.4886, 1.0762), None, None),
    ("Ring_R_J0", "Ring_R", "revolute", (0.281, 0.4886, 1.0762), (0.966, 0, 0.259), (0, 180)),
    ("Ring_R_J1", "Ring_R_J0", "revolute", (0.281, 0.5289, 1.0762), (0.966, 0, 0.259), (0, 180)),
    ("Middle_R", "Hand_Palm_2_R", "fixed", (0.3042, 0.4886, 1.0824), None, None),
    ("Middle_R_J0", "Middle_R", "revolute", (0.3042, 0.4886, 1.0824), (0.966, 0, 0.259), (0, 180)),
    ("Middle_R_J1", "Middle_R_J0", "revolute", (0.3042, 0.5289, 1.0824), (0.966, 0, 0.259), (0, 180)),
    ("Index_R", "Hand_Palm_2_R", "fixed", (0.3303, 0.4884, 1.0894), None, None),
    ("Index_R_J0", "Index_R", "revolute", (0.3303, 0.4884, 1.0894), (0.966, 0, 0.259), (0, 180)),
    ("Index_R_J1", "Index_R_J0", "revolute", (0.3303, 0.5286, 1.0894), (0.966, 0, 0.259), (0, 180)),
    ("Thumb_R", "Hand_Palm_1_R", "fixed", (0.3068, 0.4482, 1.1247), None, None),
    ("Thumb_R_J0", "Thumb_R", "revolute", (0.3068, 0.4482, 1.1247), (-0.966, 0, -0.259), (0, 180)),
    ("Thumb_R_J1", "Thumb_R_J0", "revolute", (0.2964, 0.4482, 1.1636), (-0.966, 0, -0.259), (0, 180)),
]
ALL = ROWS + HAND_L + HAND_R
ORIGIN = {r[0]: r[3] for r in ALL}

# ---- small vector helpers (no numpy) --------------------------------------------------------
def sub(a, b):
    return tuple(x - y for x, y in zip(a, b))


def add(a, b):
    return tuple(x + y for x, y in zip(a, b))


def scale(a, s):
    return tuple(x * s for x in a)


def norm(a):
    return math.sqrt(sum(x * x for x in a))


def unit(a):
    n = norm(a)
    return tuple(x / n for x in a)


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def dot(a, b):
    return sum(x * y for x, y in zip(a, b))


def rpy_from_columns(x, y, z):
    """URDF rpy of the rotation whose columns are x, y, z (R = Rz(yaw) Ry(pitch) Rx(roll))."""
    r20, r21, r22 = x[2], y[2], z[2]
    r10, r00 = x[1], x[0]
    pitch = math.asin(max(-1.0, min(1.0, -r20)))
    if abs(math.cos(pitch)) > 1e-9:
        roll = math.atan2(r21, r22)
        yaw = math.atan2(r10, r00)
    else:
        roll = 0.0
        yaw = math.atan2(-y[0], y[1])
    return (roll, pitch, yaw)


def rpy_z_to(d):
    """rpy of a rotation taking +z to direction d (for cylinders along d)."""
    z = unit(d)
    helper = (1.0, 0.0, 0.0) if abs(z[0]) < 0.9 else (0.0, 1.0, 0.0)
    x = unit(cross(helper, z))
    y = cross(z, x)
    return rpy_from_columns(x, y, z)


def hand_axes(sx):
    """Hand X Base axes in the base frame at zero (table): sx = -1 left, +1 right."""
    x = (sx * S15, 0.0, -C15)
    y = (-C15, 0.0, -sx * S15)
    z = (0.0, 1.0, 0.0)
    return x, y, z


def gcp_axes(sx):
    """GCP = Hand Base rotated by -45 deg about its y axis (matches the table to 3 decimals)."""
    hx, hy, hz = hand_axes(sx)
    c = s = math.sqrt(0.5)
    x = add(scale(hx, c), scale(hz, s))
    z = add(scale(hx, -s), scale(hz, c))
    return x, hy, z


FRAME_ROT = {}
for side, sx in (("L", -1), ("R", 1)):
    FRAME_ROT["TCP_" + side] = rpy_from_columns(*hand_axes(sx))
    for f in ("GCP_", "TCP_%s_Precision", "TCP_%s_Power"):
        name = f % side if "%s" in f else f + side
        FRAME_ROT[name] = rpy_from_columns(*gcp_axes(sx))

# ---- collision geometry: link -> list of (kind, params, xyz in link frame, rpy) --------------
FINGER_R = 0.009
FINGER_LEN = 0.040
GEOM = {}


def add_geom(link, kind, params, xyz=(0, 0, 0), rpy=(0, 0, 0)):
    GEOM.setdefault(link, []).append((kind, params, xyz, rpy))


def cylinder_between(link, a, b, radius):
    """Cylinder from base-frame point a to b, on `link` (whose frame is base-aligned at zero)."""
    d = sub(b, a)
    mid = scale(add(a, b), 0.5)
    add_geom(link, "cylinder", {"radius": radius, "length": norm(d)}, sub(mid, ORIGIN[link]), rpy_z_to(d))


# Platform: cylinder r 0.40, h 0.80 standing on the floor.
add_geom("Platform", "cylinder", {"radius": 0.40, "length": 0.80}, (0, 0, 0.40))
# Torso: box 0.30 (x) x 0.25 (y) x 0.45 (z) below the shoulders, on the last hip link.
add_geom("Hip_Yaw", "box", {"size": (0.30, 0.25, 0.45)}, sub((0.0, 0.12, 1.14), ORIGIN["Hip_Yaw"]))
for side, sx in (("L", -1), ("R", 1)):
    shoulder = ORIGIN["Shoulder_1_" + side]
    elbow = ORIGIN["Elbow_" + side]
    under = ORIGIN["Underarm_" + side]
    wrist = ORIGIN["Wrist_1_" + side]
    add_geom("Shoulder_2_" + side, "sphere", {"radius": 0.07})
    cylinder_between("Upperarm_" + side, shoulder, elbow, 0.05)
    add_geom("Elbow_" + side, "sphere", {"radius": 0.05})
    cylinder_between("Underarm_" + side, under, wrist, 0.045)
    # Palm: 0.03 thick (hand x), 0.09 wide (hand y, across the fingers), 0.10 long (hand z).
    hx, hy, hz = hand_axes(sx)
    palm_centre = (sx * 0.295, 0.436, 1.080)
    add_geom("Hand_Palm_1_" + side, "box", {"size": (0.03, 0.09, 0.10)},
             sub(palm_centre, ORIGIN["Hand_Palm_1_" + side]), rpy_from_columns(hx, hy, hz))
    # Fingers: proximal link J0 -> J1 (table), distal link 0.040 further, fingertip sphere.
    for finger in ("Pinky", "Ring", "Middle", "Index", "Thumb"):
        j0 = "%s_%s_J0" % (finger, side)
        j1 = "%s_%s_J1" % (finger, side)
        d = unit(sub(ORIGIN[j1], ORIGIN[j0]))
        cylinder_between(j0, ORIGIN[j0], ORIGIN[j1], FINGER_R)
        tip = add(ORIGIN[j1], scale(d, FINGER_LEN))
        cylinder_between(j1, ORIGIN[j1], tip, FINGER_R)
        add_geom(j1, "sphere", {"radius": FINGER_R}, sub(tip, ORIGIN[j1]))
    # Thumb base: from the palm's inner face to the thumb's first joint.
    thumb0 = ORIGIN["Thumb_%s_J0" % side]
    # inner face of the palm along -hand x
    face = add(palm_centre, scale(hx, -0.015))
    depth = dot(sub(thumb0, face), scale(hx, -1.0))
    start = add(thumb0, scale(hx, depth - 0.002))  # 2 mm above the palm face
    end = add(thumb0, scale(hx, FINGER_R))  # stops short of the thumb's first link
    cylinder_between("Thumb_" + side, start, end, FINGER_R)

# Pairs that overlap or touch at zero or whenever a joint between them moves (beyond parent/child):
IGNORE = []
for side in ("L", "R"):
    IGNORE.append(("Upperarm_" + side, "Underarm_" + side))   # meet at the elbow sphere
    IGNORE.append(("Underarm_" + side, "Hand_Palm_1_" + side))  # meet at the wrist
    for finger in ("Pinky", "Ring", "Middle", "Index"):
        IGNORE.append(("Hand_Palm_1_" + side, "%s_%s_J0" % (finger, side)))  # knuckle on the palm edge

# ---- writers ---------------------------------------------------------------------------------
def f(v):
    return " ".join("%.15g" % (0.0 if abs(x) < 1e-15 else x) for x in v)


def geometry_xml(kind, params):
    if kind == "box":
        return '<box size="%s"/>' % f(params["size"])
    if kind == "cylinder":
        return '<cylinder radius="%r" length="%r"/>' % (params["radius"], params["length"])
    return '<sphere radius="%r"/>' % params["radius"]


def write_urdf(path):
    out = ['<?xml version="1.0"?>',
           "<!-- Generated by generate_armar3.py (bigrasp) from the published ARMAR-III kinematics.",
           "     Link frames are base-aligned at zero; see docs/kinematics.md. Do not edit by hand. -->",
           '<robot name="armar3">']
    for name, parent, jtype, origin, axis, lim in ALL:
        out.append('  <link name="%s">' % name)
        for kind, params, xyz, rpy in GEOM.get(name, []):
            for tag in ("visual", "collision"):
                out.append('    <%s><origin xyz="%s" rpy="%s"/><geometry>%s</geometry></%s>'
                           % (tag, f(xyz), f(rpy), geometry_xml(kind, params), tag))
        out.append("  </link>")
    for name, parent, jtype, origin, axis, lim in ALL:
        if parent is None:
            continue
        rpy = FRAME_ROT.get(name, (0.0, 0.0, 0.0))
        out.append('  <joint name="%s" type="%s">' % (name, jtype))
        out.append('    <parent link="%s"/><child link="%s"/>' % (parent, name))
        out.append('    <origin xyz="%s" rpy="%s"/>' % (f(sub(origin, ORIGIN[parent])), f(rpy)))
        if jtype != "fixed":
            out.append('    <axis xyz="%s"/>' % f(unit(axis)))
            out.append('    <limit lower="%r" upper="%r" effort="100" velocity="1"/>'
                       % (lim[0] * DEG, lim[1] * DEG))
        out.append("  </joint>")
    out.append("</robot>")
    with open(path, "w") as fh:
        fh.write("\n".join(out) + "\n")


def write_srdf(path):
    out = ['<?xml version="1.0"?>',
           "<!-- Generated by generate_armar3.py: link pairs that touch by design (besides parent/child). -->",
           '<robot name="armar3">']
    for a, b in IGNORE:
        out.append('  <disable_collisions link1="%s" link2="%s" reason="Adjacent"/>' % (a, b))
    out.append("</robot>")
    with open(path, "w") as fh:
        fh.write("\n".join(out) + "\n")


CLOSED = 1.6  # rad (about 92 deg) per finger joint; open = 0 (docs/kinematics.md)


def hand_profile(side):
    subtree = []
    # every link below Hand_X_Base except the marker frames (TCP / GCP)
    for name, parent, jtype, origin, axis, lim in (HAND_L if side == "L" else HAND_R):
        if name.startswith("TCP_") or name.startswith("GCP_"):
            continue
        subtree.append(name)
    fingers = []
    for finger in ("Thumb", "Index", "Middle", "Ring", "Pinky"):
        joints = ["%s_%s_J0" % (finger, side), "%s_%s_J1" % (finger, side)]
        fingers.append({"name": finger.lower(), "joints": joints, "open": [0.0, 0.0],
                        "closed": [CLOSED, CLOSED]})
    return {
        "grasp_frame": {"link": "GCP_" + side, "xyz": [0, 0, 0], "rpy": [0, 0, 0]},
        "fingers": fingers,
        "links": subtree,
        "max_grasp_radius": 0.05,
    }


def write_profile(path):
    prof = {
        "name": "armar3",
        "urdf": "armar3.urdf",
        "srdf": "armar3.srdf",
        "base_link": "Armar3_Base",
        "center_of_arms_link": "Center_of_Arms",
        "arms": {
            "left": {"root_link": "Left_Arm_Base", "tip_link": "Hand_L_Base"},
            "right": {"root_link": "Right_Arm_Base", "tip_link": "Hand_R_Base"},
        },
        "hands": {"left": hand_profile("L"), "right": hand_profile("R")},
        "collision": {"ignore_adjacent": True, "ignore_pairs": []},
    }
    with open(path, "w") as fh:
        json.dump(prof, fh, indent=2)
        fh.write("\n")


if __name__ == "__main__":
    here = os.path.dirname(os.path.abspath(__file__))
    write_urdf(os.path.join(here, "armar3.urdf"))
    write_srdf(os.path.join(here, "armar3.srdf"))
    write_profile(os.path.join(here, "armar3.json"))
