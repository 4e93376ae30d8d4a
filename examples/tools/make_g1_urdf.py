#!/usr/bin/env python3
"""Write examples/models/g1/g1_29dof.urdf from the G1 figures JSON.

Usage: make_g1_urdf.py FIGURES_JSON OUT_URDF

Kinematics, limits, masses, COMs and inertias are copied from the figures (Unitree's URDF values).
Fixed children with mass (pelvis_contour, logo, head, rubber hands) are merged into their parents
the way the MJCF does; the sensor frames are dropped. The collision geometry is ours: primitives
sized from the mesh bounding boxes in the figures (see examples/models/g1/README.md). Support sites
are zero-mass links named site_<name> attached by fixed joints.
"""
import json
import math
import sys



# --- tiny 3-vector / 3x3 helpers (no numpy on the build machine) ---------------------------
def mm(A, B):
    return [[sum(A[i][k] * B[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def mv(A, v):
    return [sum(A[i][k] * v[k] for k in range(3)) for i in range(3)]


def tr(A):
    return [[A[j][i] for j in range(3)] for i in range(3)]


def add(a, b):
    return [x + y for x, y in zip(a, b)]


def sub(a, b):
    return [x - y for x, y in zip(a, b)]


def scale(a, s):
    return [x * s for x in a]


def dot(a, b):
    return sum(x * y for x, y in zip(a, b))


def rpy_to_R(rpy):
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    rx = [[1, 0, 0], [0, cr, -sr], [0, sr, cr]]
    ry = [[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]]
    rz = [[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]]
    return mm(rz, mm(ry, rx))


def inertia_matrix(i):
    return [[i["ixx"], i["ixy"], i["ixz"]], [i["ixy"], i["iyy"], i["iyz"]], [i["ixz"], i["iyz"], i["izz"]]]


def merge(parent, child, xyz, rpy):
    """Merge child's inertial (given in the child frame at pose xyz/rpy in the parent) into parent."""
    R = rpy_to_R(rpy)
    m1, c1, I1 = parent["mass"], list(parent["com_xyz"]), inertia_matrix(parent["inertia"])
    m2 = child["mass"]
    c2 = add(mv(R, child["com_xyz"]), xyz)
    I2 = mm(R, mm(inertia_matrix(child["inertia"]), tr(R)))
    m = m1 + m2
    c = scale(add(scale(c1, m1), scale(c2, m2)), 1.0 / m)

    def shift(I, mi, ci):
        d = sub(ci, c)
        return [[I[a][b] + mi * ((dot(d, d) if a == b else 0.0) - d[a] * d[b]) for b in range(3)] for a in range(3)]

    S1, S2 = shift(I1, m1, c1), shift(I2, m2, c2)
    I = [[S1[a][b] + S2[a][b] for b in range(3)] for a in range(3)]
    parent["mass"] = m
    parent["com_xyz"] = c
    parent["inertia"] = {"ixx": I[0][0], "ixy": I[0][1], "ixz": I[0][2], "iyy": I[1][1], "iyz": I[1][2], "izz": I[2][2]}


def f(x):
    return "%.9g" % x


def vec(v):
    return " ".join(f(x) for x in v)


# --- our collision primitives (link frame). cylinder = capsule in g1sim: `length` is the straight part.
def capsule_between(a, b, r):
    """Capsule whose segment (the cylinder axis) runs from point a to point b."""
    d = sub(b, a)
    L = math.sqrt(dot(d, d))
    z = scale(d, 1.0 / L)
    # rpy that rotates the local z axis onto z: pitch then yaw.
    pitch = math.atan2(math.hypot(z[0], z[1]), z[2])
    yaw = math.atan2(z[1], z[0])
    return ("cylinder", scale(add(a, b), 0.5), [0.0, pitch, yaw], {"radius": r, "length": L})


def box_from_aabb(lo, hi, shrink=0.0):
    size = [max(h - l - 2 * shrink, 0.01) for l, h in zip(lo, hi)]
    return ("box", scale(add(lo, hi), 0.5), [0.0, 0.0, 0.0], {"size": size})


def collisions_for(name, links, joints_by_child):
    L = links

    def aabb(link):
        c = L[link]["collision_urdf"][0]["mesh_aabb_in_mesh_frame_m"]
        return c["min"], c["max"]

    side = 1.0 if name.startswith("left") else -1.0
    if name == "pelvis":
        lo, hi = L["pelvis_contour_link"]["collision_urdf"][0]["mesh_aabb_in_mesh_frame_m"]["min"], \
            L["pelvis_contour_link"]["collision_urdf"][0]["mesh_aabb_in_mesh_frame_m"]["max"]
        return [box_from_aabb(lo, hi, 0.005)]
    if name.endswith("hip_roll_link"):
        lo, hi = aabb(name)
        r = 0.045
        x = (lo[0] + hi[0]) / 2
        return [capsule_between([x, 0, hi[2] - r], [x, 0, lo[2] + r], r)]
    if name.endswith("hip_yaw_link"):  # thigh: from below the hip to the knee joint
        knee = joints_by_child[name.replace("hip_yaw", "knee")]["origin_xyz"]
        return [capsule_between([0.0, 0.0, -0.04], [knee[0] * 0.85, knee[1], knee[2] * 0.85], 0.05)]
    if name.endswith("knee_link"):  # shin: knee to just above the ankle
        ankle = joints_by_child[name.replace("knee", "ankle_pitch")]["origin_xyz"]
        return [capsule_between([0.01, 0.0, -0.02], [0.0, ankle[1], ankle[2] + 0.06], 0.04)]
    if name.endswith("ankle_roll_link"):  # 4 sole spheres at the source positions + an upper foot box
        # The source spheres (r 5 mm) tunnel through heightfield triangles under load (their contact
        # normals flip once penetration exceeds the radius). We enlarge them to SOLE_RADIUS, raising
        # the centres so the sphere bottoms -- the sole corner points -- stay exactly where the
        # source's are.
        out = []
        for s in L[name]["collision_urdf"]:
            x, y, z = s["origin_xyz"]
            bottom = z - s["radius"]
            out.append(("sphere", [x, y, bottom + SOLE_RADIUS], [0.0, 0.0, 0.0], {"radius": SOLE_RADIUS}))
        out.append(("box", [0.035, 0.0, -0.005], [0.0, 0.0, 0.0], {"size": [0.19, 0.07, 0.04]}))
        return out
    if name == "torso_link":  # torso box + head box (head merged into torso)
        lo, hi = aabb("torso_link")
        hlo, hhi = L["head_link"]["collision_urdf"][0]["mesh_aabb_in_mesh_frame_m"]["min"], \
            L["head_link"]["collision_urdf"][0]["mesh_aabb_in_mesh_frame_m"]["max"]
        hj = joints_by_child["head_link"]["origin_xyz"]
        hlo = [hlo[i] + hj[i] for i in range(3)]
        hhi = [hhi[i] + hj[i] for i in range(3)]
        return [box_from_aabb(lo, hi, 0.01), box_from_aabb(hlo, hhi, 0.01)]
    if name.endswith("shoulder_roll_link"):  # source cylinder, kept
        c = L[name]["collision_urdf"][0]
        return [("cylinder", c["origin_xyz"], c["origin_rpy"], {"radius": c["radius"], "length": c["length"]})]
    if name.endswith("shoulder_yaw_link"):  # upper arm, along -z to the elbow
        lo, hi = aabb(name)
        return [capsule_between([0.0, 0.0, -0.01], [0.01, 0.0, -0.075], 0.035)]
    if name.endswith("elbow_link"):  # forearm, along +x
        return [capsule_between([0.0, 0.0, 0.0], [0.09, side * 0.002, -0.01], 0.03)]
    if name.endswith("wrist_pitch_link"):
        return [capsule_between([0.0, 0.0, 0.0], [0.05, 0.0, 0.0], 0.028)]
    if name.endswith("wrist_yaw_link"):  # wrist + rubber hand (no collision in the source)
        return [capsule_between([0.0, 0.0, 0.0], [0.10, 0.0, 0.0], 0.03)]
    return []


SITES = [  # name, parent link (after merging), position in the parent link frame
    ("site_left_foot", "left_ankle_roll_link", [0.035, 0.0, -0.035]),
    ("site_right_foot", "right_ankle_roll_link", [0.035, 0.0, -0.035]),
    ("site_left_knee", "left_knee_link", [0.0, 0.0, 0.0]),
    ("site_right_knee", "right_knee_link", [0.0, 0.0, 0.0]),
    ("site_left_hand", "left_wrist_yaw_link", [0.095, 0.0, 0.0]),
    ("site_right_hand", "right_wrist_yaw_link", [0.095, 0.0, 0.0]),
    ("site_left_elbow", "left_elbow_link", [0.0, 0.0, 0.0]),
    ("site_right_elbow", "right_elbow_link", [0.0, 0.0, 0.0]),
    ("site_pelvis", "pelvis", [0.0, 0.0, -0.1]),
    ("site_torso", "torso_link", [0.0, 0.0, 0.15]),
    ("site_head", "torso_link", [0.0092, 0.0003, 0.406]),
]
CORNER_NAMES = ["heel_left", "heel_right", "toe_left", "toe_right"]
SOLE_RADIUS = 0.015


def main():
    if len(sys.argv) != 3:
        sys.exit("usage: make_g1_urdf.py FIGURES_JSON OUT_URDF")
    d = json.load(open(sys.argv[1]))
    links = {l["name"]: dict(l) for l in d["links"]}
    joints = d["joints"]
    joints_by_child = {j["child"]: j for j in joints}
    merged_into = {}
    for j in joints:
        if j["type"] == "fixed" and links[j["child"]]["mass"] > 0:
            merge(links[j["parent"]], links[j["child"]], j["origin_xyz"], j["origin_rpy"])
            merged_into[j["child"]] = j["parent"]
    fixed_children = {j["child"] for j in joints if j["type"] == "fixed"}
    revolute = [j for j in joints if j["type"] == "revolute"]
    order = d["actuated_joint_order"]
    assert [j["name"] for j in revolute] == order, "revolute order != motor order"
    total = sum(l["mass"] for n, l in links.items() if n not in fixed_children)
    out = []
    w = out.append
    w('<?xml version="1.0"?>')
    w("<!-- Unitree G1 29-DoF (rev 1.0) for g1sim. Generated by examples/tools/make_g1_urdf.py from the")
    w("     G1 figures (unitreerobotics/unitree_ros %s, BSD-3-Clause, see NOTICE)." % d["source"]["repo_head_commit"][:7])
    w("     Kinematics/inertials: Unitree's. Collision primitives and sites: ours (README.md).")
    w("     <cylinder> collisions are simulated as capsules: `length` is the straight part. Total mass %.6f kg. -->" % total)
    w('<robot name="g1_29dof">')
    for name, l in links.items():
        if name in fixed_children:
            continue
        w('  <link name="%s">' % name)
        I = l["inertia"]
        w('    <inertial><origin xyz="%s" rpy="0 0 0"/><mass value="%s"/>' % (vec(l["com_xyz"]), f(l["mass"])))
        w('      <inertia ixx="%s" ixy="%s" ixz="%s" iyy="%s" iyz="%s" izz="%s"/></inertial>'
          % tuple(f(I[k]) for k in ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"]))
        for kind, xyz, rpy, p in collisions_for(name, links, joints_by_child):
            if kind == "sphere":
                g = '<sphere radius="%s"/>' % f(p["radius"])
            elif kind == "box":
                g = '<box size="%s"/>' % vec(p["size"])
            else:
                g = '<cylinder radius="%s" length="%s"/>' % (f(p["radius"]), f(p["length"]))
            w('    <collision><origin xyz="%s" rpy="%s"/><geometry>%s</geometry></collision>' % (vec(xyz), vec(rpy), g))
        w("  </link>")
    for j in revolute:
        w('  <joint name="%s" type="revolute">' % j["name"])
        w('    <parent link="%s"/><child link="%s"/>' % (j["parent"], j["child"]))
        w('    <origin xyz="%s" rpy="%s"/><axis xyz="%s"/>' % (vec(j["origin_xyz"]), vec(j["origin_rpy"]), vec(j["axis"])))
        w('    <limit lower="%s" upper="%s" effort="%s" velocity="%s"/>'
          % (f(j["lower"]), f(j["upper"]), f(j["effort"]), f(j["velocity"])))
        w("  </joint>")
    for name, parent, xyz in SITES:
        w('  <link name="%s"/>' % name)
        w('  <joint name="%s_joint" type="fixed"><parent link="%s"/><child link="%s"/><origin xyz="%s" rpy="0 0 0"/></joint>'
          % (name, parent, name, vec(xyz)))
    for side in ["left", "right"]:
        foot = "%s_ankle_roll_link" % side
        for k, s in enumerate(links[foot]["collision_urdf"]):
            cname = "site_%s_sole_%s" % (side, CORNER_NAMES[k])
            pos = list(s["origin_xyz"])
            pos[2] -= s["radius"]  # the sole point is the sphere bottom
            w('  <link name="%s"/>' % cname)
            w('  <joint name="%s_joint" type="fixed"><parent link="%s"/><child link="%s"/><origin xyz="%s" rpy="0 0 0"/></joint>'
              % (cname, foot, cname, vec(pos)))
    w("</robot>")
    with open(sys.argv[2], "w") as fh:
        fh.write("\n".join(out) + "\n")
    print("wrote %s: %d links, total mass %.6f kg" % (sys.argv[2], len(links) - len(fixed_children), total))


if __name__ == "__main__":
    main()
