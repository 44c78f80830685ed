#!/usr/bin/python3
"""Generate the URDF robot models in configs/robots/ from docs/models.md.

    /usr/bin/python3 tools/gen_robots.py           write every file, then run every check
    /usr/bin/python3 tools/gen_robots.py --check   write nothing; check the files on disk and that
                                                   they are byte-identical to what this script makes

The numbers are copied from docs/models.md (section and status next to each one below); angles that
docs/models.md writes as multiples of pi are computed with numpy.pi, never typed as rounded decimals.

Frame convention for every standard DH chain (T_i = Rz(theta_i + offset_i) Tz(d_i) Tx(a_i) Rx(alpha_i)):
URDF link <prefix>link{i} is the frame F_{i-1} Rz(theta_i + offset_i); joint i has axis (0 0 1) and its
origin, relative to the parent link, is D_{i-1} Rz(offset_i) with D_k = Tz(d_k) Tx(a_k) Rx(alpha_k) and
D_0 the chain's base placement.  So DH frame i = link{i} D_i, and data given in DH frame i is written
into link{i} through D_i.  Where D_last is not identity a fixed child link is the last DH frame.
"""
import argparse
import copy
import math
import os
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET

import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OUT_DIR = os.path.join(REPO, "configs", "robots")
PI = float(np.pi)
DEG = PI / 180.0

# ----------------------------------------------------------------------------------------------------
# Homogeneous transforms and the URDF rpy convention
# ----------------------------------------------------------------------------------------------------


def rotx(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1]], dtype=float)


def roty(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s, 0], [0, 1, 0, 0], [-s, 0, c, 0], [0, 0, 0, 1]], dtype=float)


def rotz(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]], dtype=float)


def trans(x, y, z):
    T = np.eye(4)
    T[:3, 3] = (x, y, z)
    return T


def dh_D(d, a, alpha):
    """Constant part of a standard DH transform: Tz(d) Tx(a) Rx(alpha)."""
    return trans(0.0, 0.0, d) @ trans(a, 0.0, 0.0) @ rotx(alpha)


def rot_axis(axis, angle):
    """4x4 rotation about a unit axis (Rodrigues)."""
    k = np.asarray(axis, dtype=float)
    k = k / np.linalg.norm(k)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    T = np.eye(4)
    T[:3, :3] = np.eye(3) + math.sin(angle) * K + (1.0 - math.cos(angle)) * (K @ K)
    return T


def rpy_to_mat(rpy):
    """URDF convention: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    r, p, y = rpy
    return (rotz(y) @ roty(p) @ rotx(r))[:3, :3]


def mat_to_rpy(R):
    """Inverse of rpy_to_mat, robust at the pitch = +-pi/2 singularity (yaw is then set to 0)."""
    R = np.asarray(R, dtype=float)
    cp = math.hypot(R[0, 0], R[1, 0])
    pitch = math.atan2(-R[2, 0], cp)
    if cp > 1e-10:
        roll = math.atan2(R[2, 1], R[2, 2])
        yaw = math.atan2(R[1, 0], R[0, 0])
    else:
        yaw = 0.0
        if R[2, 0] < 0.0:  # pitch = +pi/2: R = [[0, s, c], [0, c, -s], [-1, 0, 0]] with yaw = 0
            roll = math.atan2(R[0, 1], R[1, 1])
        else:  # pitch = -pi/2: R = [[0, -s, -c], [0, c, -s], [1, 0, 0]]
            roll = math.atan2(-R[0, 1], R[1, 1])
    rpy = (roll, pitch, yaw)
    err = np.abs(rpy_to_mat(rpy) - R).max()
    if err > 1e-13:
        raise ValueError("mat_to_rpy round trip error %g" % err)
    return rpy


def rot_z_to(v):
    """4x4 rotation taking +z onto the direction v (for URDF cylinders, whose axis is local z)."""
    v = np.asarray(v, dtype=float)
    v = v / np.linalg.norm(v)
    c = float(v[2])
    if c > 1.0 - 1e-15:
        return np.eye(4)
    if c < -1.0 + 1e-15:
        return rotx(PI)
    axis = np.cross([0.0, 0.0, 1.0], v)
    return rot_axis(axis, math.atan2(np.linalg.norm(axis), c))


def fmt(x):
    """Full double precision (repr of a Python float); -0.0 is printed as 0.0."""
    x = float(x)
    if not math.isfinite(x):
        raise ValueError("non-finite number in a URDF")
    if x == 0.0:
        x = 0.0
    return repr(x)


def fmt_vec(v):
    return " ".join(fmt(x) for x in v)


# ----------------------------------------------------------------------------------------------------
# Bodies (inertia + geometry) and the URDF model being written
# ----------------------------------------------------------------------------------------------------


def cylinder_inertia(m, r, length, axis):
    """Diagonal inertia about the COM of a solid cylinder whose axis is 0 (x), 1 (y) or 2 (z)."""
    transverse = m * (3.0 * r * r + length * length) / 12.0
    diag = [transverse] * 3
    diag[axis] = 0.5 * m * r * r
    return diag


def box_inertia(m, sx, sy, sz):
    return [m * (sy * sy + sz * sz) / 12.0, m * (sx * sx + sz * sz) / 12.0, m * (sx * sx + sy * sy) / 12.0]


def sphere_inertia(m, r):
    return [0.4 * m * r * r] * 3


def geom_cylinder(p0, p1, r, material):
    """Cylinder from point p0 to point p1 (coordinates of the frame the geometry is given in)."""
    p0, p1 = np.asarray(p0, dtype=float), np.asarray(p1, dtype=float)
    T = trans(*((p0 + p1) / 2.0)) @ rot_z_to(p1 - p0)
    return {"kind": "cylinder", "size": (r, float(np.linalg.norm(p1 - p0))), "T": T, "material": material}


def geom_box(centre, size, material):
    return {"kind": "box", "size": tuple(size), "T": trans(*centre), "material": material}


def geom_sphere(centre, r, material):
    return {"kind": "sphere", "size": (r,), "T": trans(*centre), "material": material}


class Body:
    """Mass, COM and diagonal inertia (axes of the frame `in`), plus geometry.

    `com`/`diag` are given in DH frame i (frame "dh") or in the URDF link frame (frame "link");
    `geoms_dh` / `geoms_link` likewise.  For a link that is itself a DH frame the two coincide."""

    def __init__(self, mass, com, diag, geoms_dh=(), geoms_link=(), note=""):
        self.mass, self.com, self.diag = float(mass), tuple(float(c) for c in com), [float(x) for x in diag]
        self.geoms_dh, self.geoms_link, self.note = list(geoms_dh), list(geoms_link), note


class Model:
    def __init__(self, name):
        self.name = name
        self.items = []  # ("link", dict) / ("joint", dict) / ("comment", str), in file order
        self.materials = {}

    def add_link(self, name, body=None, D=None, comment=None):
        """Add a link.  D (4x4) maps DH-frame data of `body` into the link frame (None: identity)."""
        D = np.eye(4) if D is None else D
        link = {"name": name, "comment": comment, "inertial": None, "geoms": []}
        if body is not None:
            link["inertial"] = {"mass": body.mass, "T": D @ trans(*body.com), "diag": body.diag}
            link["geoms"] = [dict(g, T=D @ g["T"]) for g in body.geoms_dh] + list(body.geoms_link)
        self.items.append(("link", link))

    def add_joint(self, name, jtype, parent, child, T, limit=None, dynamics=None, comment=None):
        self.items.append(("joint", {"name": name, "type": jtype, "parent": parent, "child": child, "T": T,
                                     "limit": limit, "dynamics": dynamics, "comment": comment}))

    def add_comment(self, text):
        self.items.append(("comment", text))

    def to_xml(self, header):
        out = [xml_comment(header, indent=""), '<robot name="%s">' % self.name]
        for name, rgba in MATERIALS.items():
            out.append('  <material name="%s"><color rgba="%s"/></material>' % (name, fmt_vec(rgba)))
        for kind, it in self.items:
            if kind == "comment":
                out.append(xml_comment(it, indent="  "))
            elif kind == "link":
                out.extend(link_xml(it))
            else:
                out.extend(joint_xml(it))
        out.append("</robot>")
        return "\n".join(out) + "\n"


MATERIALS = {"grey": (0.6, 0.6, 0.6, 1.0), "dark": (0.25, 0.25, 0.25, 1.0), "orange": (0.9, 0.5, 0.1, 1.0),
             "blue": (0.2, 0.3, 0.8, 1.0), "red": (0.8, 0.15, 0.15, 1.0)}


def xml_comment(text, indent):
    if "--" in text or text.endswith("-"):
        raise ValueError("text not allowed inside an XML comment: %r" % text)
    lines = text.split("\n")
    if len(lines) == 1:
        return "%s<!-- %s -->" % (indent, text)
    return "\n".join([indent + "<!--"] + [(indent + "  " + l).rstrip() for l in lines] + [indent + "-->"])


def origin_xml(T):
    return '<origin xyz="%s" rpy="%s"/>' % (fmt_vec(T[:3, 3]), fmt_vec(mat_to_rpy(T[:3, :3])))


def geometry_xml(g):
    if g["kind"] == "cylinder":
        return '<cylinder radius="%s" length="%s"/>' % (fmt(g["size"][0]), fmt(g["size"][1]))
    if g["kind"] == "box":
        return '<box size="%s"/>' % fmt_vec(g["size"])
    return '<sphere radius="%s"/>' % fmt(g["size"][0])


def link_xml(link):
    out = []
    if link["comment"]:
        out.append(xml_comment(link["comment"], "  "))
    out.append('  <link name="%s">' % link["name"])
    ine = link["inertial"]
    if ine is not None:
        d = ine["diag"]
        out += ["    <inertial>", "      " + origin_xml(ine["T"]), '      <mass value="%s"/>' % fmt(ine["mass"]),
                '      <inertia ixx="%s" ixy="0.0" ixz="0.0" iyy="%s" iyz="0.0" izz="%s"/>'
                % (fmt(d[0]), fmt(d[1]), fmt(d[2])), "    </inertial>"]
    for g in link["geoms"]:
        out += ["    <visual>", "      " + origin_xml(g["T"]), "      <geometry>" + geometry_xml(g) + "</geometry>",
                '      <material name="%s"/>' % g["material"], "    </visual>"]
    for g in link["geoms"]:
        out += ["    <collision>", "      " + origin_xml(g["T"]),
                "      <geometry>" + geometry_xml(g) + "</geometry>", "    </collision>"]
    out.append("  </link>")
    return out


def joint_xml(j):
    out = []
    if j["comment"]:
        out.append(xml_comment(j["comment"], "  "))
    out += ['  <joint name="%s" type="%s">' % (j["name"], j["type"]), '    <parent link="%s"/>' % j["parent"],
            '    <child link="%s"/>' % j["child"], "    " + origin_xml(j["T"])]
    if j["type"] != "fixed":
        lo, hi, eff, vel = j["limit"]
        out.append('    <axis xyz="0.0 0.0 1.0"/>')
        if j["type"] == "continuous":  # no position limits
            out.append('    <limit effort="%s" velocity="%s"/>' % (fmt(eff), fmt(vel)))
        else:
            out.append('    <limit lower="%s" upper="%s" effort="%s" velocity="%s"/>' % (fmt(lo), fmt(hi), fmt(eff), fmt(vel)))
        if j["dynamics"] is not None:
            attrs = " ".join('%s="%s"' % (k, fmt(v)) for k, v in j["dynamics"].items())
            out.append("    <dynamics %s/>" % attrs)
    out.append("  </joint>")
    return out


# ----------------------------------------------------------------------------------------------------
# Standard DH chain -> URDF (the one place where the frame convention is implemented)
# ----------------------------------------------------------------------------------------------------


class DHChain:
    """dh rows are (d, a, alpha, offset); q_i = theta_i, the offset is added by the URDF origin."""

    def __init__(self, D0, dh, joint_names, link_names, end_name=None):
        self.D0, self.dh = np.asarray(D0, dtype=float), [tuple(float(x) for x in row) for row in dh]
        self.joint_names, self.link_names, self.end_name = list(joint_names), list(link_names), end_name

    def D(self, i):
        """D_i for i = 1..n (D_0 is the base placement)."""
        if i == 0:
            return self.D0
        d, a, alpha, _ = self.dh[i - 1]
        return dh_D(d, a, alpha)

    def fk(self, q):
        """DH frames 1..n in the chain's parent frame, computed directly from the DH table."""
        T, frames = self.D0.copy(), []
        for (d, a, alpha, off), qi in zip(self.dh, q):
            T = T @ rotz(qi + off) @ dh_D(d, a, alpha)
            frames.append(T)
        return frames


def add_dh_chain(m, parent, chain, bodies, limits, dynamics=None, end_body=None, joint_comments=None,
                 joint_type="revolute"):
    """Append the chain to model m.  bodies[i] is in DH frame i+1; limits[i] = (lower, upper, effort,
    velocity); dynamics[i] = dict or None; end_body (in the last DH frame) for the fixed end link;
    joint_type "continuous" drops the position limits."""
    n = len(chain.dh)
    prev = parent
    for i in range(n):
        off = chain.dh[i][3]
        m.add_joint(chain.joint_names[i], joint_type, prev, chain.link_names[i], chain.D(i) @ rotz(off),
                    limit=limits[i], dynamics=None if dynamics is None else dynamics[i],
                    comment=None if joint_comments is None else joint_comments[i])
        m.add_link(chain.link_names[i], bodies[i], D=chain.D(i + 1),
                   comment=bodies[i].note or None)
        prev = chain.link_names[i]
    Dn = chain.D(n)
    if chain.end_name is not None:
        m.add_joint(chain.end_name + "_joint", "fixed", prev, chain.end_name, Dn,
                    comment="%s = DH frame %d = %s D_%d" % (chain.end_name, n, prev, n))
        m.add_link(chain.end_name, end_body, comment=end_body.note or None)
    elif not np.allclose(Dn, np.eye(4), atol=0.0, rtol=0.0):
        raise ValueError("D_last is not identity: the chain needs an end frame link")


# ----------------------------------------------------------------------------------------------------
# 1. Puma 560 (docs/models.md section 1)
# ----------------------------------------------------------------------------------------------------

PUMA_DH = [  # (d, a, alpha, offset), docs/models.md 1.1 (S); d1 = 0.67183 pedestal (1.1 Base height, S)
    (0.67183, 0.0, PI / 2, 0.0),
    (0.0, 0.4318, 0.0, 0.0),
    (0.15005, 0.0203, -PI / 2, 0.0),
    (0.4318, 0.0, PI / 2, 0.0),
    (0.0, 0.0, -PI / 2, 0.0),
    (0.0, 0.0, 0.0, 0.0),
]
PUMA_FLANGE_D6 = 0.05625  # 1.1 Flange (Q)
PUMA_LIMITS_DEG = [(-160, 160), (-45, 225), (-225, 45), (-110, 170), (-100, 100), (-266, 266)]  # 1.3 RTB-MATLAB / Wang & Chen (S)
PUMA_EFFORT = [97.6, 186.4, 89.4, 24.2, 20.1, 21.3]  # 1.5 AKB86 Table 7 (Q)
PUMA_VELOCITY = [1.917, 1.512, 2.402, 5.340, 5.089, 5.738]  # 1.5 Corke 1996 (Q/D)
# 1.4 consensus dynamics, standard-DH frames (S); link 1 replaced below (C)
PUMA_MASS = [13.0, 17.4, 4.8, 0.82, 0.34, 0.09]
PUMA_COM = [(0.0, 0.0, 0.0), (-0.3638, 0.006, 0.2275), (-0.0203, -0.0141, 0.070), (0.0, 0.019, 0.0),
            (0.0, 0.0, 0.0), (0.0, 0.0, 0.032)]
PUMA_INERTIA = [(0.2, 0.35, 0.2), (0.13, 0.524, 0.539), (0.066, 0.086, 0.0125), (1.8e-3, 1.3e-3, 1.8e-3),
                (0.3e-3, 0.4e-3, 0.3e-3), (0.15e-3, 0.15e-3, 0.04e-3)]
PUMA_G = [-62.6111, 107.815, -53.7063, 76.0364, 71.923, 76.686]  # 1.4 (S)
PUMA_B = [1.48e-3, 0.817e-3, 1.38e-3, 71.2e-6, 82.6e-6, 36.7e-6]  # 1.4 motor side (S)
PUMA_TC = [(0.395, -0.435), (0.126, -0.071), (0.132, -0.105), (11.2e-3, -16.9e-3), (9.26e-3, -14.5e-3),
           (3.96e-3, -10.5e-3)]  # 1.4 motor side (S)
PUMA_DAMPING = [b * g * g for b, g in zip(PUMA_B, PUMA_G)]  # D: B G^2 = 5.80, 9.50, 3.98, 0.412, 0.427, 0.216
PUMA_FRICTION = [0.5 * (abs(tp) + abs(tn)) * abs(g) for (tp, tn), g in zip(PUMA_TC, PUMA_G)]  # D: mean |Tc G|
PUMA_NAMED_Q = {"qz": [0, 0, 0, 0, 0, 0], "qr": [0, PI / 2, -PI / 2, 0, 0, 0], "qs": [0, 0, -PI / 2, 0, 0, 0],
                "qn": [0, PI / 4, PI, 0, PI / 4, 0]}
PUMA_KNOWN = {"qz": (0.4521, -0.15005, 1.10363), "qr": (0.0203, -0.15005, 1.53543),
              "qs": (0.8636, -0.15005, 0.65153), "qn": (0.59630, -0.15005, 0.65748)}  # 1.1 known answers (D)


def puma_chain():
    return DHChain(np.eye(4), PUMA_DH, ["joint%d" % i for i in range(1, 7)], ["link%d" % i for i in range(1, 7)])


def puma_bodies():
    """Bodies in DH frame i (link 1 and 4 geometry in link frame).  Geometry is our choice (C)."""
    g = []
    g.append(dict(geoms_link=[geom_cylinder((0, 0, 0.50), (0, 0, 0.74), 0.09, "grey")]))  # column / shoulder
    g.append(dict(geoms_dh=[geom_cylinder((-0.4318, 0, 0), (0, 0, 0), 0.06, "grey"),  # upper arm along x2
                            geom_cylinder((0, 0, 0), (0, 0, 0.15005), 0.06, "grey")]))  # elbow, z2 offset d3
    g.append(dict(geoms_dh=[geom_cylinder((0, 0, -0.05), (0, 0, 0.37), 0.045, "grey")]))  # forearm along z3
    g.append(dict(geoms_link=[geom_cylinder((0, 0, 0.37), (0, 0, 0.41), 0.04, "dark")]))  # wrist roll
    g.append(dict(geoms_dh=[geom_sphere((0, 0, 0), 0.04, "dark")]))  # wrist centre
    g.append(dict(geoms_dh=[geom_cylinder((0, 0, 0.02), (0, 0, 0.054), 0.025, "dark")]))  # to the flange
    bodies = []
    for i in range(6):
        note = ""
        if i == 0:
            note = ("link1: m = 13.0 kg (C; 1.4 gives 0), COM on the joint-1 axis at DH frame 1 (C), "
                    "I = (0.2 C, 0.35 S, 0.2 C) in DH-frame-1 axes (y1 = joint-1 axis)")
        bodies.append(Body(PUMA_MASS[i], PUMA_COM[i], PUMA_INERTIA[i], note=note, **g[i]))
    return bodies


def puma_limits():
    return [(lo * DEG, hi * DEG, e, v) for (lo, hi), e, v in zip(PUMA_LIMITS_DEG, PUMA_EFFORT, PUMA_VELOCITY)]


def add_puma(m):
    """Puma 560 arm: base_link, joint1..6, link1..6, fixed flange.  Returns the DH chain."""
    sx, sy, sz = 0.20, 0.20, 0.50
    m.add_link("base_link", Body(20.0, (0, 0, sz / 2), box_inertia(20.0, sx, sy, sz),
                                 geoms_link=[geom_box((0, 0, sz / 2), (sx, sy, sz), "grey")]),
               comment="base_link = mounting surface = DH frame 0 (static; 20 kg box inertia, C)")
    chain = puma_chain()
    comments = ["joint%d: limits 1.3 (S), effort 1.5 (Q), velocity 1.5 (Q/D), damping B G^2 and friction "
                "mean |Tc G| from 1.4 (D)" % (i + 1) for i in range(6)]
    add_dh_chain(m, "base_link", chain, puma_bodies(), puma_limits(),
                 dynamics=[{"damping": d, "friction": f} for d, f in zip(PUMA_DAMPING, PUMA_FRICTION)],
                 joint_comments=comments)
    m.add_joint("link6_to_flange", "fixed", "link6", "flange", trans(0, 0, PUMA_FLANGE_D6),
                comment="flange = link6 (= DH frame 6, wrist centre) Tz(0.05625), 1.1 Flange (Q)")
    m.add_link("flange", Body(0.01, (0, 0, -0.001), cylinder_inertia(0.01, 0.032, 0.002, 2),
                              geoms_link=[geom_cylinder((0, 0, -0.002), (0, 0, 0), 0.032, "dark")]),
               comment="flange: tool mounting frame; thin 0.01 kg plate below the face (C)")
    return chain


def puma_header():
    dmp = ", ".join("%.4g" % x for x in PUMA_DAMPING)
    fr = ", ".join("%.4g" % x for x in PUMA_FRICTION)
    return "\n".join([
        "Unimation Puma 560 (docs/models.md section 1).",
        "  joints joint1..joint6 (revolute); links base_link, link1..link6, flange (fixed).",
        "  Frames of interest: link6 = DH frame 6 = wrist centre (D_6 = I); flange = link6 Tz(0.05625).",
        "  Numbers (docs/models.md section, status):",
        "    DH d = (0.67183, 0, 0.15005, 0.4318, 0, 0), a = (0, 0.4318, 0.0203, 0, 0, 0),",
        "       alpha = (pi/2, 0, -pi/2, pi/2, -pi/2, 0), offsets 0: 1.1 (S); d1 = 0.67183 pedestal: 1.1 (S).",
        "    Flange d6 = 0.05625: 1.1 Flange (Q).",
        "    Limits (deg) +-160, -45..225, -225..45, -110..170, +-100, +-266: 1.3 RTB-MATLAB / Wang & Chen row (S).",
        "    Effort 97.6, 186.4, 89.4, 24.2, 20.1, 21.3 N m: 1.5 AKB86 (Q).",
        "    Velocity 1.917, 1.512, 2.402, 5.340, 5.089, 5.738 rad/s: 1.5 Corke 1996 (Q/D).",
        "    Masses, COMs, inertias of links 2..6: 1.4 consensus RTB (S), given in DH frame i and",
        "       written into link{i} through D_i (D).",
        "    link1: 1.4 has m = 0 and I = (0, 0.35, 0). A simulator (ODE) needs m > 0 and a positive",
        "       definite inertia, so m1 = 13.0 kg (C), COM on the joint-1 axis (C), Ixx = Izz = 0.2 (C,",
        "       chosen so that Ixx + Izz >= Iyy holds), Iyy = 0.35 (S; y1 is the joint-1 axis). The",
        "       consensus link-3 inertia (0.066, 0.086, 0.0125) violates that triangle inequality (S, kept).",
        "    <dynamics damping> = joint-side viscous B G^2 = %s N m s/rad: 1.4 (D)." % dmp,
        "    <dynamics friction> = mean(|Tc+|, |Tc-|) |G| = %s N m: 1.4 (D)." % fr,
        "    Not representable / not modelled: rotor inertia Jm G^2 (1.4, D), asymmetric Coulomb",
        "       friction, wrist motor coupling (1.4).",
        "    base_link 20 kg box inertia, flange plate 0.01 kg, all visual/collision geometry: C.",
    ])


# ----------------------------------------------------------------------------------------------------
# 2. Salisbury hand (docs/models.md section 2, proposed finger model, all C)
# ----------------------------------------------------------------------------------------------------

HAND_DH = [(0.0, 0.0, PI / 2, 0.0), (0.0, 0.0508, 0.0, PI / 2), (0.0, 0.0359, 0.0, 0.0)]  # (d, a, alpha, offset)
HAND_LIMITS_DEG = [(-90, 90), (-90, 90), (-135, 135)]
HAND_EFFORT = [0.5, 0.5, 0.3]
HAND_VELOCITY = [3.0, 3.0, 3.0]
HAND_MASS = [0.02, 0.03, 0.02]
HAND_ROD_R = 0.006
HAND_KNUCKLE_LEN = 0.012  # short cylinder for the zero-length link 1 (along the joint-2 pin, z1)
HAND_TIP_R, HAND_TIP_MASS = 0.0095, 0.005
HAND_PALM = {"size": (0.09, 0.09, 0.02), "mass": 0.3}
HAND_MOUNT = 0.10  # frame H = flange Tz(0.10), section 2 Palm layout (C)
# Finger base DH frame 0 in H: position (section 2 Palm layout) and yaw about z_H (our choice, see header).
FINGER_YAW = PI / 2
HAND_FINGERS = [("f1_", (0.025, 0.030, 0.0), FINGER_YAW), ("f2_", (-0.025, 0.030, 0.0), FINGER_YAW),
                ("thumb_", (0.0, -0.030, 0.0), FINGER_YAW + PI)]


def finger_chain(prefix, pos, yaw):
    D0 = trans(*pos) @ rotz(yaw)
    return DHChain(D0, HAND_DH, ["%sjoint%d" % (prefix, i) for i in (1, 2, 3)],
                   ["%slink%d" % (prefix, i) for i in (1, 2, 3)], end_name=prefix + "tip")


def finger_bodies():
    bodies = []
    for i, ((d, a, alpha, off), m) in enumerate(zip(HAND_DH, HAND_MASS)):
        if a == 0.0:  # link 1: zero length -> short cylinder along the joint-2 pin (z1), centred at frame 1
            L = HAND_KNUCKLE_LEN
            bodies.append(Body(m, (0, 0, 0), cylinder_inertia(m, HAND_ROD_R, L, 2),
                               geoms_dh=[geom_cylinder((0, 0, -L / 2), (0, 0, L / 2), HAND_ROD_R, "blue")]))
        else:  # uniform rod along x_i from joint i (x = -a) to DH frame i
            bodies.append(Body(m, (-a / 2, 0, 0), cylinder_inertia(m, HAND_ROD_R, a, 0),
                               geoms_dh=[geom_cylinder((-a, 0, 0), (0, 0, 0), HAND_ROD_R, "blue")]))
    return bodies


def add_hand(m, parent=None, T_mount=None, fingers=None):
    """Salisbury hand: palm (frame H) and its fingers (all three, or those whose prefixes `fingers`
    names).  Returns the finger chains."""
    if parent is not None:
        m.add_joint("flange_to_palm", "fixed", parent, "palm", T_mount,
                    comment="palm = frame H = flange Tz(0.10): section 2 Palm layout (C)")
    sx, sy, sz = HAND_PALM["size"]
    mass = HAND_PALM["mass"]
    m.add_link("palm", Body(mass, (0, 0, -sz / 2), box_inertia(mass, sx, sy, sz),
                            geoms_link=[geom_box((0, 0, -sz / 2), (sx, sy, sz), "orange")]),
               comment="palm = frame H; 0.3 kg box 0.09 x 0.09 x 0.02 below H, fingers on its +z face (C)")
    limits = [(lo * DEG, hi * DEG, e, v) for (lo, hi), e, v in zip(HAND_LIMITS_DEG, HAND_EFFORT, HAND_VELOCITY)]
    chains = []
    for prefix, pos, yaw in HAND_FINGERS:
        if fingers is not None and prefix not in fingers:
            continue
        chain = finger_chain(prefix, pos, yaw)
        m.add_comment("finger %s: DH frame 0 = H Tr(%s) Rz(%s deg); joint-1 axis = z_H"
                      % (prefix.rstrip("_"), ", ".join("%g" % p for p in pos), "%g" % round(yaw / DEG, 9)))
        tip = Body(HAND_TIP_MASS, (0, 0, 0), sphere_inertia(HAND_TIP_MASS, HAND_TIP_R),
                   geoms_link=[geom_sphere((0, 0, 0), HAND_TIP_R, "red")],
                   note="%stip = DH frame 3 = fingertip / force-sensor frame; sphere r 0.0095 (C)" % prefix)
        add_dh_chain(m, "palm", chain, finger_bodies(), limits, end_body=tip)
        chains.append(chain)
    return chains


def hand_header():
    return "\n".join([
        "Salisbury (Stanford/JPL) hand (docs/models.md section 2, 'Proposed finger model'; every number is C,",
        "  no dimensioned public model exists).",
        "  joints f1_joint1..3, f2_joint1..3, thumb_joint1..3 (revolute); fixed fingertip links f1_tip,",
        "  f2_tip, thumb_tip = DH frame 3 of each finger (fingertip / force-sensor frame).",
        "  Numbers (docs/models.md section, status):",
        "    Per finger standard DH a = (0, 0.0508, 0.0359), d = 0, alpha = (pi/2, 0, 0),",
        "       theta offset = (0, pi/2, 0): section 2 Proposed finger model (C). Zero angles: finger straight",
        "       along +z_H, tip 0.0867 m from its base (D, checked by the generator).",
        "    Palm frame H, finger bases in H at (0.025, 0.030, 0), (-0.025, 0.030, 0), thumb (0, -0.030, 0),",
        "       every joint-1 axis along z_H: section 2 Palm layout (C).",
        "    Finger base DH frame 0 orientation (our choice, C): f1/f2 Rz(+90 deg), thumb Rz(+90 + 180 deg),",
        "       i.e. x0 = +y_H for f1/f2 and x0 = -y_H for the thumb (thumb rotated by pi about z_H).",
        "       Positive joint 2/3 angles then curl f1/f2 towards -y_H and the thumb towards +y_H, so the",
        "       digits oppose each other at joint-1 = 0 (mid-range). FINGER_YAW = 0 in the generator gives",
        "       x0 = x_H instead.",
        "    Limits (+-90, +-90, +-135) deg, velocity 3 rad/s, effort (0.5, 0.5, 0.3) N m: section 2 (C).",
        "    Masses (0.02, 0.03, 0.02) kg: section 2 (C); uniform solid rods of radius 0.006 m along the link",
        "       (C); zero-length link 1 is a 0.012 m long cylinder along the joint-2 pin (C).",
        "    Fingertip hemisphere r = 0.0095: section 2 (C), modelled as a sphere centred on the tip frame,",
        "       mass 0.005 kg (C). Palm: 0.3 kg box 0.09 x 0.09 x 0.02 m centred at z_H = -0.01 (C).",
        "    Tendons, pulley radii and tendon law (section 2) are not modelled in URDF.",
    ])


# ----------------------------------------------------------------------------------------------------
# 4. Shadow index finger (docs/models.md section 3)
# ----------------------------------------------------------------------------------------------------

SHADOW_DH = [(0.0, 0.0, -PI / 2, 0.0), (0.0, 0.045, 0.0, 0.0), (0.0, 0.025, 0.0, 0.0), (0.0, 0.024, 0.0, 0.0)]
SHADOW_A4_URDF = 0.026  # sr_common J1 -> fftip (section 3, S)
SHADOW_LIMITS = [(-0.349066, 0.349066), (-PI / 2, 15 * DEG), (-PI / 2, 0.0), (-PI / 2, 0.0)]  # DH angles
SHADOW_EFFORT, SHADOW_VELOCITY = 2.0, 2.0  # sr_common placeholders (section 3)
SHADOW_DAMPING_J1 = 0.1  # sr_common FFJ1 damping (section 3, S) -> ffj_dh4
SHADOW_R = 0.007
# sr_common links (section 3, S): mass, COM in the sr link frame, inertia diag in sr link axes
SHADOW_SR_LINKS = [("knuckle", 0.008, (0, 0, 0), (2.6e-7, 2.6e-7, 3.2e-7)),
                   ("proximal", 0.030, (0, 0, 0.0225), (9.8e-6, 1.0e-5, 1.8e-6)),
                   ("middle", 0.017, (0, 0, 0.0125), (2.6e-6, 2.7e-6, 8.7e-7)),
                   ("distal", 0.012, (0, 0, 0.012), (9.4e-7, 1.1e-6, 5.3e-7))]
SHADOW_TIP_MASS = 0.001  # section 3 (S)
# Axes of DH frame i (i >= 1) in the sr link-i frame: x_dh = z_sr, y_dh = y_sr, z_dh = -x_sr (section 3, D).
# Row k of M = DH axis k in sr coordinates, so v_dh = M v_sr.
SHADOW_M = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])
# DH frame 0 in the sr knuckle-origin frame (palm axes): x0 = +z_palm, y0 = -x_palm, z0 = -y_palm (section 3, D)
SHADOW_B = np.eye(4)
SHADOW_B[:3, :3] = np.array([[0.0, -1.0, 0.0], [0.0, 0.0, -1.0], [1.0, 0.0, 0.0]])  # columns x0, y0, z0


def shadow_chain(a4=0.024):
    dh = list(SHADOW_DH)
    dh[3] = (0.0, a4, 0.0, 0.0)
    return DHChain(np.eye(4), dh, ["ffj_dh%d" % i for i in (1, 2, 3, 4)], ["ff_link%d" % i for i in (1, 2, 3, 4)],
                   end_name="fftip")


def shadow_bodies(chain):
    bodies = []
    for i, (name, mass, com_sr, diag_sr) in enumerate(SHADOW_SR_LINKS):
        # sr link frame origin = link{i} origin = joint i; in DH frame i it is D_i^-1 * 0.
        origin_in_dh = np.linalg.inv(chain.D(i + 1))[:3, 3]
        com = SHADOW_M @ np.asarray(com_sr, dtype=float) + origin_in_dh
        Idh = SHADOW_M @ np.diag(diag_sr) @ SHADOW_M.T
        assert np.count_nonzero(Idh - np.diag(np.diag(Idh))) == 0
        a = chain.dh[i][1]
        if a == 0.0:
            geoms = [geom_sphere((0, 0, 0), SHADOW_R, "blue")]
        else:
            geoms = [geom_cylinder((-a, 0, 0), (0, 0, 0), SHADOW_R, "blue")]
        bodies.append(Body(mass, com, np.diag(Idh), geoms_dh=geoms,
                           note="ff_link%d = sr %s: mass, COM, inertia from sr_common (section 3, S), "
                                "mapped into DH axes (D)" % (i + 1, name)))
    return bodies


def build_shadow(joint_type="revolute"):
    m = Model("shadow_index" if joint_type == "revolute" else "shadow_index_unlimited")
    m.add_link("knuckle_base", Body(0.001, (0, 0, 0), sphere_inertia(0.001, 0.005)),
               comment="knuckle_base = DH frame 0 (static root; token 0.001 kg inertial, C)")
    chain = shadow_chain()
    limits = [(lo, hi, SHADOW_EFFORT, SHADOW_VELOCITY) for lo, hi in SHADOW_LIMITS]
    dyn = [None, None, None, {"damping": SHADOW_DAMPING_J1}]
    names = ["FFJ4", "-FFJ3", "-FFJ2", "-FFJ1"]
    comments = ["ffj_dh%d = theta%d = %s" % (i + 1, i + 1, names[i]) for i in range(4)]
    tip = Body(SHADOW_TIP_MASS, (0, 0, 0), sphere_inertia(SHADOW_TIP_MASS, SHADOW_R),
               geoms_link=[geom_sphere((0, 0, 0), SHADOW_R, "red")],
               note="fftip = DH frame 4 (paper a4 = 0.024 m); mass 0.001 (S), inertia sphere r 0.007 (C)")
    add_dh_chain(m, "knuckle_base", chain, shadow_bodies(chain), limits, dynamics=dyn, end_body=tip,
                 joint_comments=comments, joint_type=joint_type)
    return m, chain


def shadow_header():
    return "\n".join([
        "Shadow Hand index finger FF (docs/models.md section 3; Bensalah et al. Table I).",
        "  joints ffj_dh1..ffj_dh4 (revolute) whose values ARE the paper's DH angles theta1..theta4, so the",
        "  paper's configurations (e.g. q = (-3, 0, 0, 0)) can be used directly. Links knuckle_base = DH frame 0,",
        "  ff_link1..4; fixed fftip = DH frame 4 (D_4 = Tx(0.024) is not identity).",
        "  Numbers (docs/models.md section, status):",
        "    DH a = (0, 0.045, 0.025, 0.024), d = 0, alpha = (-pi/2, 0, 0, 0), offsets 0: section 3 Table I (S).",
        "    The paper's last link is 24 mm; the Shadow URDF (sr_common) puts fftip 26 mm from FFJ1 (S).",
        "       This file follows the paper (a4 = 0.024).",
        "    Mapping to the Shadow joints (section 3, D): theta1 = FFJ4, theta2 = -FFJ3, theta3 = -FFJ2,",
        "       theta4 = -FFJ1; DH frame 0 sits at the knuckle origin with x0 = +z_palm, y0 = -x_palm,",
        "       z0 = -y_palm.",
        "    Limits in DH angles: theta1 in [-0.349066, 0.349066] (FFJ4 +-20 deg), theta2 in [-pi/2, 15 deg],",
        "       theta3 in [-pi/2, 0], theta4 in [-pi/2, 0]: section 3 sr_common / md_ranges (S), sign flipped (D).",
        "    The J1/J2 coupling (J1 <= J2 loopback tendon, J0 = J1 + J2; section 3) is NOT modelled.",
        "    The paper's start configuration q1 = -3 rad lies outside the knuckle limit [-0.349, 0.349].",
        "    Effort 2 N m and velocity 2 rad/s: sr_common simulation placeholders (section 3), not real limits.",
        "    Damping 0.1 on ffj_dh4 = sr_common FFJ1 damping (section 3, S).",
        "    Masses knuckle 0.008, proximal 0.030, middle 0.017, distal 0.012, tip 0.001 kg, COMs along the",
        "       link, inertia diagonals: section 3 sr_common (S), mapped exactly into DH-frame axes (D;",
        "       x_dh = z_sr, y_dh = y_sr, z_dh = -x_sr). The distal COM (12 mm) refers to the 26 mm sr link.",
        "    Collision cylinders r = 0.007 (section 3 capsules; URDF has no capsule); knuckle and fftip are",
        "       spheres r = 0.007; tip inertia and root inertial (C).",
    ])


# ----------------------------------------------------------------------------------------------------
# 5. Planar 4-DOF (docs/models.md section 4, proposed model, C)
# ----------------------------------------------------------------------------------------------------

PLANAR_L = [0.5, 0.5, 0.1, 0.1]
PLANAR_MASS = [2.0, 2.0, 0.05, 0.05]
PLANAR_R = [0.03, 0.03, 0.01, 0.01]  # rod radii for collision and the (small) axial inertia, C
PLANAR_LIMITS_DEG = [(-170, 170), (-170, 170), (-90, 90), (0, 120)]
PLANAR_VELOCITY = [1.0, 1.0, 5.0, 5.0]
PLANAR_EFFORT = [100.0, 60.0, 2.0, 2.0]
PLANAR_Q0_DEG = [45.0, -90.0, 60.0, 60.0]
PLANAR_Q0_TIP = (0.8296, 0.1225)  # section 4 (D)
PLANAR_TIP_R, PLANAR_TIP_MASS = 0.005, 0.001


def planar_chain():
    return DHChain(np.eye(4), [(0.0, l, 0.0, 0.0) for l in PLANAR_L], ["joint%d" % i for i in (1, 2, 3, 4)],
                   ["link%d" % i for i in (1, 2, 3, 4)], end_name="tip")


def build_planar():
    m = Model("planar4")
    m.add_link("base_link", Body(1.0, (0, 0, -0.04), cylinder_inertia(1.0, 0.05, 0.04, 2),
                                 geoms_link=[geom_cylinder((0, 0, -0.06), (0, 0, -0.02), 0.05, "grey")]),
               comment="base_link: static root; joint axes along z (horizontal plane); token 1 kg (C)")
    chain = planar_chain()
    bodies = []
    for l, mass, r in zip(PLANAR_L, PLANAR_MASS, PLANAR_R):
        izz = mass * l * l / 12.0
        bodies.append(Body(mass, (-l / 2, 0, 0), (0.5 * mass * r * r, izz, izz),
                           geoms_dh=[geom_cylinder((-l, 0, 0), (0, 0, 0), r, "orange" if l > 0.2 else "blue")]))
    limits = [(lo * DEG, hi * DEG, e, v) for (lo, hi), e, v in zip(PLANAR_LIMITS_DEG, PLANAR_EFFORT, PLANAR_VELOCITY)]
    tip = Body(PLANAR_TIP_MASS, (0, 0, 0), sphere_inertia(PLANAR_TIP_MASS, PLANAR_TIP_R),
               geoms_link=[geom_sphere((0, 0, 0), PLANAR_TIP_R, "red")], note="tip = end of link4 (C)")
    add_dh_chain(m, "base_link", chain, bodies, limits, end_body=tip)
    return m, chain


def planar_header():
    return "\n".join([
        "Planar 4-DOF arm + finger of memo Fig. 5 (docs/models.md section 4, proposed model: every number C).",
        "  joints joint1..joint4 (revolute about z; horizontal plane, gravity along -z does no work);",
        "  links base_link, link1..link4; fixed tip = end of link4 (x = 0.1 in link4 frame).",
        "  As a DH chain: a = (0.5, 0.5, 0.1, 0.1), d = 0, alpha = 0, offsets 0, so link{i} sits at joint i",
        "  with x along the link and tip = DH frame 4.",
        "  Numbers (docs/models.md section 4, all C): lengths 0.5, 0.5, 0.1, 0.1 m; limits q1, q2 +-170 deg,",
        "    q3 -90..90 deg, q4 0..120 deg; velocity 1, 1, 5, 5 rad/s; effort 100, 60, 2, 2 N m; masses 2, 2,",
        "    0.05, 0.05 kg as uniform rods, Izz = Iyy = m l^2/12 about the COM at the link midpoint, Ixx = m r^2/2",
        "    with rod radius r = 0.03, 0.03, 0.01, 0.01 m (C). Tip sphere r 0.005, 0.001 kg (C).",
        "    Check: q0 = (45, -90, 60, 60) deg puts tip at (0.8296, 0.1225) (section 4, D).",
    ])


# ----------------------------------------------------------------------------------------------------
# Synthetic N-joint chains for the scaling benchmarks (bench/bench_scaling.cpp; not in configs/robots/)
# ----------------------------------------------------------------------------------------------------


def build_chain(n):
    """A spatial serial chain of n revolute joints, 1 m long in all: a = 1/n, alpha alternating +-pi/2
    (every joint axis at right angles to the last), limits +-160 deg, uniform 1/n kg rods."""
    length = 1.0 / n
    chain = DHChain(np.eye(4), [(0.0, length, PI / 2 if i % 2 == 0 else -PI / 2, 0.0) for i in range(n)],
                    ["joint%d" % i for i in range(1, n + 1)], ["link%d" % i for i in range(1, n + 1)], end_name="tip")
    m = Model("chain%d" % n)
    m.add_link("base_link", Body(1.0, (0, 0, 0), sphere_inertia(1.0, 0.05)))
    mass, r = 1.0 / n, 0.01
    bodies = [Body(mass, (-length / 2, 0, 0), cylinder_inertia(mass, r, length, 0)) for _ in range(n)]
    limits = [(-160 * DEG, 160 * DEG, 10.0, 2.0)] * n
    add_dh_chain(m, "base_link", chain, bodies, limits, end_body=Body(1e-3, (0, 0, 0), sphere_inertia(1e-3, r)))
    return m.to_xml("GENERATED by tools/gen_robots.py, option chain %d: a synthetic %d-joint chain for the scaling "
                    "benchmarks (no real robot)." % (n, n)) 


# ----------------------------------------------------------------------------------------------------
# Files
# ----------------------------------------------------------------------------------------------------

CONVENTION = "\n".join([
    "Frame conventions:",
    "  Standard DH chains, T_i = Rz(theta_i + offset_i) Tz(d_i) Tx(a_i) Rx(alpha_i); joint value q_i = theta_i.",
    "  URDF link <prefix>link{i} is the frame F_{i-1} Rz(theta_i + offset_i): joint i has axis (0 0 1) and",
    "  its origin (relative to the parent link) is D_{i-1} Rz(offset_i), where D_k = Tz(d_k) Tx(a_k) Rx(alpha_k)",
    "  and D_0 is the chain's base placement. Hence DH frame i = link{i} D_i. Where D_last is not identity a",
    "  fixed child link IS the last DH frame. Inertial data given in DH frame i (COM, diagonal inertia in",
    "  DH-frame axes) is written with inertial origin xyz = D_i com, rpy = rotation of D_i.",
    "  rpy follows URDF, R = Rz(yaw) Ry(pitch) Rx(roll), computed by numpy from rotation matrices; numbers",
    "  are printed with full double precision (repr). SI units, angles in rad.",
])


def header(*parts):
    top = "\n".join([
        "GENERATED by tools/gen_robots.py; do not edit by hand, regenerate with",
        "  /usr/bin/python3 tools/gen_robots.py",
        "Numbers from docs/models.md (section per number below). Status codes: S well sourced,",
        "Q quoted by a third party, A approximate, C our choice, D derived here.",
    ])
    return "\n\n".join([top] + list(parts) + [CONVENTION])


def build_puma():
    m = Model("puma560")
    chain = add_puma(m)
    return m, chain


def build_hand():
    m = Model("salisbury_hand")
    return m, add_hand(m)


def build_puma_hand(name="puma560_salisbury", fingers=None):
    m = Model(name)
    chain = add_puma(m)
    chains = add_hand(m, parent="flange", T_mount=trans(0, 0, HAND_MOUNT), fingers=fingers)
    return m, chain, chains


def generate():
    """Return {filename: text}."""
    files = {}
    m, _ = build_puma()
    files["puma560.urdf"] = m.to_xml(header(puma_header()))
    m, _ = build_hand()
    files["salisbury_hand.urdf"] = m.to_xml(header(hand_header()))
    m, _, _ = build_puma_hand()
    files["puma560_salisbury.urdf"] = m.to_xml(header(
        "Puma 560 + Salisbury hand, 15 movable joints in this order: joint1..6, f1_joint1..3, f2_joint1..3,\n"
        "  thumb_joint1..3. The hand is attached by the fixed joint flange_to_palm: palm (frame H) =\n"
        "  flange Tz(0.10), docs/models.md section 2 Palm layout (C). Arm and hand are identical to\n"
        "  puma560.urdf and salisbury_hand.urdf (same generator functions).",
        puma_header(), hand_header()))
    m, _, _ = build_puma_hand("puma560_finger", fingers=("f1_",))
    files["puma560_finger.urdf"] = m.to_xml(header(
        "Puma 560 + the palm and first finger of the Salisbury hand: the 9 joints (joint1..6, f1_joint1..3)\n"
        "  that took part in the memo's experiment (section 6, Figs. 11-13). Everything else is as in\n"
        "  puma560_salisbury.urdf (same generator functions).",
        puma_header(), hand_header()))
    m, _ = build_shadow()
    files["shadow_index.urdf"] = m.to_xml(header(shadow_header()))
    m, _ = build_shadow("continuous")
    files["shadow_index_unlimited.urdf"] = m.to_xml(header(
        "The Shadow index finger of shadow_index.urdf with continuous joints: no position limits, as the\n"
        "  finger paper's simulations (Figs. 2-3 start at q1 = -3 rad, outside the knuckle's range).\n"
        "  Effort and velocity limits, masses and geometry as in shadow_index.urdf (same generator functions).",
        shadow_header()))
    m, _ = build_planar()
    files["planar4.urdf"] = m.to_xml(header(planar_header()))
    return files


# ----------------------------------------------------------------------------------------------------
# Checks (always run)
# ----------------------------------------------------------------------------------------------------


class UrdfFK:
    """Forward kinematics computed only from what the written file says."""

    def __init__(self, path):
        self.root_el = ET.parse(path).getroot()
        self.links = {l.get("name"): l for l in self.root_el.findall("link")}
        self.by_child = {}
        self.movable = []
        for j in self.root_el.findall("joint"):
            o = j.find("origin")
            T = trans(*[float(x) for x in o.get("xyz").split()])
            T[:3, :3] = rpy_to_mat([float(x) for x in o.get("rpy").split()])
            ax = j.find("axis")
            axis = [float(x) for x in ax.get("xyz").split()] if ax is not None else [1.0, 0.0, 0.0]
            info = {"name": j.get("name"), "type": j.get("type"), "parent": j.find("parent").get("link"), "T": T,
                    "axis": axis, "el": j}
            self.by_child[j.find("child").get("link")] = info
            if info["type"] != "fixed":
                self.movable.append(info["name"])
        roots = [n for n in self.links if n not in self.by_child]
        assert len(roots) == 1, roots
        self.root = roots[0]

    def pose(self, link, q):
        if link == self.root:
            return np.eye(4)
        j = self.by_child[link]
        T = self.pose(j["parent"], q) @ j["T"]
        if j["type"] != "fixed":
            T = T @ rot_axis(j["axis"], q[j["name"]])
        return T

    def moves(self, link):
        while link != self.root:
            j = self.by_child[link]
            if j["type"] != "fixed":
                return True
            link = j["parent"]
        return False

    def inertial(self, link):
        """(mass, 4x4 COM frame in the link, 3x3 inertia in the COM frame) or None."""
        ine = self.links[link].find("inertial")
        if ine is None:
            return None
        o = ine.find("origin")
        T = trans(*[float(x) for x in o.get("xyz").split()])
        T[:3, :3] = rpy_to_mat([float(x) for x in o.get("rpy").split()])
        a = {k: float(v) for k, v in ine.find("inertia").attrib.items()}
        I = np.array([[a["ixx"], a["ixy"], a["ixz"]], [a["ixy"], a["iyy"], a["iyz"]], [a["ixz"], a["iyz"], a["izz"]]])
        return float(ine.find("mass").get("value")), T, I


class Checker:
    def __init__(self):
        self.results = []

    def check(self, name, ok, detail=""):
        self.results.append((name, bool(ok), detail))
        print("  [%s] %s%s" % ("ok" if ok else "FAIL", name, (": " + detail) if detail else ""))

    def warn(self, name, detail):
        print("  [warn] %s: %s" % (name, detail))

    @property
    def failed(self):
        return [r for r in self.results if not r[1]]


def pose_err(A, B):
    return float(np.abs(A[:3, 3] - B[:3, 3]).max()), float(np.abs(A[:3, :3] - B[:3, :3]).max())


def structural_checks(c, path, fk, expected_movable):
    name = os.path.basename(path)
    text = open(path).read()
    c.check(name + " starts with the generated-by comment",
            text.startswith("<!--") and "GENERATED by tools/gen_robots.py" in text.split("-->")[0])
    c.check(name + " movable joints in order", fk.movable == expected_movable, " ".join(fk.movable))
    bad = []
    for j in fk.root_el.findall("joint"):
        if j.get("type") == "fixed":
            continue
        lim = j.find("limit")
        bounds = ("effort", "velocity") if j.get("type") == "continuous" else ("lower", "upper", "effort", "velocity")
        ok = lim is not None and all(lim.get(k) is not None for k in bounds)
        ok = ok and float(lim.get("lower", 0)) <= float(lim.get("upper", 0)) and float(lim.get("effort")) > 0 \
            and float(lim.get("velocity")) > 0 and j.find("axis").get("xyz") == "0.0 0.0 1.0"
        ok = ok and (j.get("type") == "continuous" or float(lim.get("lower")) < float(lim.get("upper")))
        if not ok:
            bad.append(j.get("name"))
    c.check(name + " every movable joint has axis z and limit lower<upper (none if continuous), effort>0, velocity>0", not bad,
            " ".join(bad))
    bad, tri = [], []
    for ln, el in fk.links.items():
        moving = fk.moves(ln)
        ine = fk.inertial(ln)
        if ine is None:
            if moving:
                bad.append(ln + " (no inertial)")
            continue
        mass, _, I = ine
        ev = np.linalg.eigvalsh(I)
        if not (mass > 0 and ev.min() > 0):
            bad.append(ln + " (mass/inertia)")
        d = sorted(ev)
        if d[0] + d[1] < d[2] * (1 - 1e-12):
            tri.append("%s (%s)" % (ln, ", ".join("%.4g" % x for x in np.diag(I))))
        if moving:
            for tag in ("visual", "collision"):
                geoms = el.findall(tag)
                if not geoms or not all(g.find("geometry")[0].tag in ("box", "cylinder", "sphere") for g in geoms):
                    bad.append("%s (%s)" % (ln, tag))
            if len(el.findall("visual")) != len(el.findall("collision")):
                bad.append(ln + " (visual/collision count)")
    c.check(name + " every link: mass > 0, PD inertia; every moving link: primitive collision + visual", not bad,
            " ".join(bad))
    if tri:
        c.warn(name + " inertia violates the triangle inequality (PD, but not a physical rigid body)", "; ".join(tri))


def random_qs(fk, n, seed):
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        q = {}
        for j in fk.root_el.findall("joint"):
            if j.get("type") != "fixed":
                lim = j.find("limit")
                lower, upper = float(lim.get("lower", -np.pi)), float(lim.get("upper", np.pi))  # continuous: a turn
                q[j.get("name")] = rng.uniform(lower, upper)
        out.append(q)
    return out


def chain_vs_urdf(c, label, fk, chain, base_T, qs, tol=1e-12):
    """URDF FK (composed from the file) == DH FK, for every DH frame and the end frame."""
    ep = eo = 0.0
    for q in qs:
        qv = [q[n] for n in chain.joint_names]
        frames = chain.fk(qv)
        for i, ln in enumerate(chain.link_names):
            got = fk.pose(ln, q) @ chain.D(i + 1)  # DH frame i = link{i} D_i
            p, o = pose_err(got, base_T(q) @ frames[i])
            ep, eo = max(ep, p), max(eo, o)
        if chain.end_name:
            p, o = pose_err(fk.pose(chain.end_name, q), base_T(q) @ frames[-1])
            ep, eo = max(ep, p), max(eo, o)
    c.check("%s: URDF FK == DH FK (all DH frames%s, %d random q within limits)"
            % (label, ", " + chain.end_name if chain.end_name else "", len(qs)), ep < tol and eo < tol,
            "max pos err %.2e m, rot err %.2e" % (ep, eo))


def inertial_vs_dh(c, label, fk, chain, bodies, base_T, qs, tol=1e-12):
    """COM position and inertia tensor in the parent frame: URDF vs DH frame i * (com, diag)."""
    ec = ei = 0.0
    for q in qs:
        frames = chain.fk([q[n] for n in chain.joint_names])
        for i, ln in enumerate(chain.link_names):
            mass, Tc, I = fk.inertial(ln)
            W = fk.pose(ln, q) @ Tc
            F = base_T(q) @ frames[i]
            com_ref = F @ np.r_[bodies[i].com, 1.0]
            I_ref = F[:3, :3] @ np.diag(bodies[i].diag) @ F[:3, :3].T
            ec = max(ec, float(np.abs(W[:3, 3] - com_ref[:3]).max()))
            ei = max(ei, float(np.abs(W[:3, :3] @ I @ W[:3, :3].T - I_ref).max() / max(bodies[i].diag)))
    c.check("%s: inertial COM and inertia == DH-frame data mapped through the FK" % label,
            ec < tol and ei < tol, "max COM err %.2e m, rel inertia err %.2e" % (ec, ei))


def check_puma(c, path, rng_seed=1):
    fk = UrdfFK(path)
    chain = puma_chain()
    structural_checks(c, path, fk, chain.joint_names)
    I4 = lambda q: np.eye(4)
    for name, qv in PUMA_NAMED_Q.items():
        q = dict(zip(chain.joint_names, qv))
        p = fk.pose("link6", q)[:3, 3]
        p_dh = chain.fk(qv)[-1][:3, 3]
        exact = name != "qn"
        tol = 1e-9 if exact else 1e-4
        err = float(np.abs(p - np.array(PUMA_KNOWN[name])).max())
        c.check("puma %s: link6 == docs/models.md known answer %s to %g m" % (name, PUMA_KNOWN[name], tol),
                err < tol and float(np.abs(p - p_dh).max()) < 1e-12,
                "link6 = (%.6f, %.6f, %.6f), err %.1e, |URDF - DH| %.1e"
                % (p[0], p[1], p[2], err, float(np.abs(p - p_dh).max())))
    qs = random_qs(fk, 500, rng_seed)
    chain_vs_urdf(c, "puma", fk, chain, I4, qs)
    e = max(max(pose_err(fk.pose("flange", q), chain.fk([q[n] for n in chain.joint_names])[-1]
                         @ trans(0, 0, PUMA_FLANGE_D6))) for q in qs)
    c.check("puma: flange == DH frame 6 Tz(0.05625)", e < 1e-12, "max err %.2e" % e)
    inertial_vs_dh(c, "puma", fk, chain, puma_bodies(), I4, qs)
    # dynamics attributes
    ok = True
    for j, d, f in zip(chain.joint_names, PUMA_DAMPING, PUMA_FRICTION):
        dyn = [x for x in fk.root_el.findall("joint") if x.get("name") == j][0].find("dynamics")
        ok = ok and float(dyn.get("damping")) == d and float(dyn.get("friction")) == f
    c.check("puma: <dynamics> damping = B G^2, friction = mean |Tc G|", ok,
            "damping %s; friction %s" % (", ".join("%.4g" % x for x in PUMA_DAMPING),
                                         ", ".join("%.4g" % x for x in PUMA_FRICTION)))
    return fk


def check_hand_fingers(c, label, fk, chains, base_T, qs):
    bodies = finger_bodies()
    for chain in chains:
        chain_vs_urdf(c, "%s %s" % (label, chain.end_name), fk, chain, base_T, qs)
        inertial_vs_dh(c, "%s %s" % (label, chain.end_name), fk, chain, bodies, base_T, qs)


def check_hand(c, path):
    fk = UrdfFK(path)
    chains = [finger_chain(*f) for f in HAND_FINGERS]
    structural_checks(c, path, fk, sum((ch.joint_names for ch in chains), []))
    zero = {n: 0.0 for n in fk.movable}
    for (prefix, pos, _), ch in zip(HAND_FINGERS, chains):
        T = fk.pose(prefix + "tip", zero)
        rel = T[:3, 3] - np.array(pos)
        c.check("hand %stip at zero angles = base + 0.0867 z_H" % prefix,
                float(np.abs(rel - [0, 0, 0.0867]).max()) < 1e-12 and abs(np.linalg.norm(rel) - 0.0867) < 1e-12,
                "tip - base = (%.3g, %.3g, %.12g)" % tuple(rel))
    # opposition: small positive flexion of joints 2 and 3 moves f1/f2 towards -y_H, the thumb towards +y_H
    q = dict(zero)
    for n in fk.movable:
        if n.endswith(("joint2", "joint3")):
            q[n] = 0.3
    dy = {p: fk.pose(p + "tip", q)[1, 3] - fk.pose(p + "tip", zero)[1, 3] for p, _, _ in HAND_FINGERS}
    c.check("hand: positive joint-2/3 flexion curls f1, f2 towards -y_H and the thumb towards +y_H",
            dy["f1_"] < 0 and dy["f2_"] < 0 and dy["thumb_"] > 0,
            "tip dy at q2 = q3 = 0.3: " + ", ".join("%s %.4f" % (k, v) for k, v in dy.items()))
    check_hand_fingers(c, "hand", fk, chains, lambda q: np.eye(4), random_qs(fk, 300, 2))


def canonical(el):
    el = copy.deepcopy(el)
    for e in el.iter():
        e.tail = None
        if e.text is not None and not e.text.strip():
            e.text = None
    return ET.tostring(el)


def check_puma_hand(c, path):
    fk = UrdfFK(path)
    arm = puma_chain()
    chains = [finger_chain(*f) for f in HAND_FINGERS]
    expected = arm.joint_names + sum((ch.joint_names for ch in chains), [])
    structural_checks(c, path, fk, expected)
    c.check("puma+hand: 15 movable joints", len(fk.movable) == 15, str(len(fk.movable)))
    qs = random_qs(fk, 300, 3)
    chain_vs_urdf(c, "puma+hand arm", fk, arm, lambda q: np.eye(4), qs)

    def palm_T(q):
        return arm.fk([q[n] for n in arm.joint_names])[-1] @ trans(0, 0, PUMA_FLANGE_D6) @ trans(0, 0, HAND_MOUNT)

    e = max(max(pose_err(fk.pose("palm", q), palm_T(q))) for q in qs)
    c.check("puma+hand: palm == DH frame 6 Tz(0.05625) Tz(0.10)", e < 1e-12, "max err %.2e" % e)
    check_hand_fingers(c, "puma+hand", fk, chains, palm_T, qs)
    # identical content: every link/joint element of the two stand-alone files appears unchanged here
    parts = {}
    for f in ("puma560.urdf", "salisbury_hand.urdf"):
        r = ET.parse(os.path.join(os.path.dirname(path), f)).getroot()
        for el in list(r.findall("link")) + list(r.findall("joint")):
            parts[(el.tag, el.get("name"))] = canonical(el)
    here = {(el.tag, el.get("name")): canonical(el) for el in
            list(fk.root_el.findall("link")) + list(fk.root_el.findall("joint"))}
    extra = set(here) - set(parts)
    same = all(here.get(k) == v for k, v in parts.items())
    c.check("puma+hand: = puma560.urdf + salisbury_hand.urdf + joint flange_to_palm", same and
            extra == {("joint", "flange_to_palm")}, "extra elements: %s" % sorted(extra))


def check_puma_finger(c, path):
    fk = UrdfFK(path)
    arm = puma_chain()
    chain = finger_chain(*HAND_FINGERS[0])
    structural_checks(c, path, fk, arm.joint_names + chain.joint_names)
    full = UrdfFK(os.path.join(os.path.dirname(path), "puma560_salisbury.urdf"))
    qs = random_qs(fk, 200, 5)
    e = max(max(pose_err(fk.pose("f1_tip", q), full.pose("f1_tip", dict(q, **{n: 0.0 for n in full.movable if n not in q}))))
            for q in qs)
    c.check("puma+finger: f1_tip as in puma560_salisbury.urdf", e < 1e-12, "max err %.2e" % e)


def check_shadow(c, path):
    fk = UrdfFK(path)
    chain = shadow_chain()
    structural_checks(c, path, fk, chain.joint_names)
    qs = random_qs(fk, 300, 4)
    chain_vs_urdf(c, "shadow", fk, chain, lambda q: np.eye(4), qs)
    inertial_vs_dh(c, "shadow", fk, chain, shadow_bodies(chain), lambda q: np.eye(4), qs)
    zero = {n: 0.0 for n in fk.movable}
    p = fk.pose("fftip", zero)[:3, 3]
    c.check("shadow: fftip at zero = (0.094, 0, 0) in DH frame 0", float(np.abs(p - [0.094, 0, 0]).max()) < 1e-12,
            "(%.12g, %.3g, %.3g)" % tuple(p))
    # Re-verify the DH <-> sr_common mapping of docs/models.md section 3 with an independent sr chain.
    Bi = np.linalg.inv(SHADOW_B)
    ch26 = shadow_chain(SHADOW_A4_URDF)
    ep = eo = ec = 0.0
    for q in qs:
        t = [q[n] for n in chain.joint_names]
        j4, j3, j2, j1 = t[0], -t[1], -t[2], -t[3]
        Tk = rot_axis((0, -1, 0), j4)
        Tp = Tk @ rot_axis((1, 0, 0), j3)
        Tm = Tp @ trans(0, 0, 0.045) @ rot_axis((1, 0, 0), j2)
        Td = Tm @ trans(0, 0, 0.025) @ rot_axis((1, 0, 0), j1)
        Ttip = Td @ trans(0, 0, SHADOW_A4_URDF)
        F = ch26.fk(t)
        Mh = np.eye(4)
        Mh[:3, :3] = SHADOW_M.T  # columns = DH axes in sr coordinates
        for Tsr, Fi in zip((Tk, Tp, Tm, Ttip), F):
            if Tsr is Ttip:
                p, o = pose_err(Bi @ Tsr @ Mh, Fi)
                ep, eo = max(ep, p), max(eo, o)
            else:
                eo = max(eo, float(np.abs((Bi @ Tsr @ Mh)[:3, :3] - Fi[:3, :3]).max()))
        for Tsr, ln, (_, _, com_sr, _) in zip((Tk, Tp, Tm, Td), chain.link_names, SHADOW_SR_LINKS):
            mass, Tc, _ = fk.inertial(ln)
            ec = max(ec, float(np.abs((fk.pose(ln, q) @ Tc)[:3, 3] - (Bi @ Tsr @ np.r_[com_sr, 1.0])[:3]).max()))
    c.check("shadow: DH with a4 = 0.026 == independent sr_common chain (theta1 = FFJ4, theta2..4 = -FFJ3..1)",
            ep < 1e-12 and eo < 1e-12, "max tip pos err %.2e m, frame rot err %.2e" % (ep, eo))
    c.check("shadow: URDF COMs == sr_common COMs through the sr chain", ec < 1e-12, "max err %.2e m" % ec)
    joints = [j for j in fk.root_el.findall("joint") if j.get("type") != "fixed"]
    if all(j.get("type") == "continuous" for j in joints):
        c.check("shadow (unlimited): every joint continuous, no position limit, start q1 = -3 rad allowed",
                all(j.find("limit").get("lower") is None and j.find("limit").get("upper") is None for j in joints))
        return
    lims = [(float(j.find("limit").get("lower")), float(j.find("limit").get("upper"))) for j in joints]
    sr = [(-0.349066, 0.349066), (-0.261799, 1.570796), (0.0, 1.570796), (0.0, 1.570796)]  # FFJ4, FFJ3, FFJ2, FFJ1
    mapped = [sr[0]] + [(-hi, -lo) for lo, hi in sr[1:]]
    e = max(abs(a - b) for l, mp in zip(lims, mapped) for a, b in zip(l, mp))
    c.check("shadow: limits == sr_common limits mapped to DH angles (to the 1e-6 rounding of sr_common)",
            e < 1e-6, "max diff %.1e rad" % e)
    c.check("shadow: paper start q1 = -3 rad is outside the ffj_dh1 limit", not (lims[0][0] <= -3.0 <= lims[0][1]))


def check_planar(c, path):
    fk = UrdfFK(path)
    chain = planar_chain()
    structural_checks(c, path, fk, chain.joint_names)
    q0 = dict(zip(chain.joint_names, [x * DEG for x in PLANAR_Q0_DEG]))
    p = fk.pose("tip", q0)[:3, 3]
    c.check("planar: tip at q0 = (45, -90, 60, 60) deg == (0.8296, 0.1225) to 1e-4",
            float(np.abs(p[:2] - PLANAR_Q0_TIP).max()) < 1e-4 and abs(p[2]) < 1e-15,
            "(%.6f, %.6f, %.1g)" % tuple(p))
    qs = random_qs(fk, 300, 5)
    e = 0.0
    for q in qs:
        th = np.cumsum([q[n] for n in chain.joint_names])
        ref = np.array([np.sum(np.multiply(PLANAR_L, np.cos(th))), np.sum(np.multiply(PLANAR_L, np.sin(th))), 0.0])
        e = max(e, float(np.abs(fk.pose("tip", q)[:3, 3] - ref).max()))
    c.check("planar: tip == sum l_i (cos, sin)(q1 + .. + qi)", e < 1e-12, "max err %.2e" % e)
    chain_vs_urdf(c, "planar", fk, chain, lambda q: np.eye(4), qs)


def run_check_urdf(c, paths):
    exe = shutil.which("check_urdf")
    if exe is None:
        c.warn("check_urdf", "not installed; skipped")
        return
    for p in paths:
        r = subprocess.run([exe, p], capture_output=True, text=True)
        c.check("check_urdf %s" % os.path.basename(p), r.returncode == 0 and "Successfully Parsed" in r.stdout,
                "rc %d" % r.returncode)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--check", action="store_true", help="write nothing; check the files on disk")
    ap.add_argument("--chain", type=int, metavar="N", help="write only a synthetic N-joint chain to --out")
    ap.add_argument("--out", help="the file of --chain")
    args = ap.parse_args()
    if args.chain:
        with open(args.out, "w") as f:
            f.write(build_chain(args.chain))
        return 0
    files = generate()
    c = Checker()
    if args.check:
        for name, text in files.items():
            p = os.path.join(OUT_DIR, name)
            c.check("%s is up to date" % name, os.path.exists(p) and open(p).read() == text)
    else:
        os.makedirs(OUT_DIR, exist_ok=True)
        for name, text in files.items():
            with open(os.path.join(OUT_DIR, name), "w") as f:
                f.write(text)
            print("wrote %s" % os.path.relpath(os.path.join(OUT_DIR, name), REPO))
    paths = {n: os.path.join(OUT_DIR, n) for n in files}
    check_puma(c, paths["puma560.urdf"])
    check_hand(c, paths["salisbury_hand.urdf"])
    check_puma_hand(c, paths["puma560_salisbury.urdf"])
    check_puma_finger(c, paths["puma560_finger.urdf"])
    check_shadow(c, paths["shadow_index.urdf"])
    check_shadow(c, paths["shadow_index_unlimited.urdf"])
    check_planar(c, paths["planar4.urdf"])
    run_check_urdf(c, list(paths.values()))
    print("%d checks, %d failed" % (len(c.results), len(c.failed)))
    return 1 if c.failed else 0


if __name__ == "__main__":
    sys.exit(main())
