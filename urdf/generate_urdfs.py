#!/usr/bin/env python3
"""Generate the arm and robot URDFs of this repository (plain Python, no dependencies).

    python3 urdf/generate_urdfs.py        # rewrites urdf/{lwr4plus,iiwa7,robot1,robot2,object}.urdf

Kinematics are the public standard-DH parameters (ARCHITECTURE.md, Arm models) written the usual way into URDF:
joint i+1 sits at Tz(d_i) Rx(alpha_i) in link i's frame and rotates about its own z axis, so that
FK(q) = prod_i Rz(q_i) Tz(d_i) Rx(alpha_i) is exactly the DH product. Masses are the public ones; centres of
mass and inertia tensors are plausible estimates (solid cylinders/boxes with slightly tilted principal axes),
not identified values. The last link carries link 7 + a JR3-like F/T sensor + a Schunk PG70-like gripper.
"""
import math
import os

HERE = os.path.dirname(os.path.abspath(__file__))
PI = math.pi


def deg(x):
    return x * PI / 180.0


def fmt(x):
    if abs(x) < 1e-15:
        x = 0.0
    return repr(float(x))


def v3(v):
    return " ".join(fmt(c) for c in v)


# ---- small 3x3 helpers --------------------------------------------------------------------------------
def matmul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def transpose(a):
    return [[a[j][i] for j in range(3)] for i in range(3)]


def rpy_matrix(r, p, y):
    """URDF convention R = Rz(y) Ry(p) Rx(r)."""
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    rx = [[1, 0, 0], [0, cr, -sr], [0, sr, cr]]
    ry = [[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]]
    rz = [[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]]
    return matmul(rz, matmul(ry, rx))


def cylinder(m, r, length, axis):
    """Principal inertia (about the COM) of a solid cylinder; axis 'x', 'y' or 'z'."""
    ax = 0.5 * m * r * r
    tr = m * (3 * r * r + length * length) / 12.0
    d = {"x": [ax, tr, tr], "y": [tr, ax, tr], "z": [tr, tr, ax]}[axis]
    return [[d[0], 0, 0], [0, d[1], 0], [0, 0, d[2]]]


def box(m, sx, sy, sz):
    return [[m * (sy * sy + sz * sz) / 12, 0, 0], [0, m * (sx * sx + sz * sz) / 12, 0],
            [0, 0, m * (sx * sx + sy * sy) / 12]]


def combine(parts):
    """parts: (mass, com, inertia about own com, link-aligned). Returns (mass, com, inertia about the COM)."""
    m = sum(p[0] for p in parts)
    c = [sum(p[0] * p[1][i] for p in parts) / m for i in range(3)]
    inertia = [[0.0] * 3 for _ in range(3)]
    for mi, ci, ii in parts:
        d = [ci[k] - c[k] for k in range(3)]
        dd = sum(x * x for x in d)
        for a in range(3):
            for b in range(3):
                inertia[a][b] += ii[a][b] + mi * ((dd if a == b else 0.0) - d[a] * d[b])
    return m, c, inertia


# ---- visual geometry ----------------------------------------------------------------------------------
# Primitives, so that RViz, Foxglove and Lichtblick draw the robots without meshes. Sizes: the links are the
# cylinders of the inertia estimates below (the arms' radii, the DH offsets as lengths), the platform, torso,
# sensor and gripper the boxes and disks of their inertias; these are the generator's estimates from the
# manufacturers' published outer dimensions (LWR 4+ and iiwa 7 R800 link diameters about 0.12-0.15 m, JR3
# disk 0.08 m x 0.03 m, PG70 about 0.09 x 0.09 x 0.10 m), not CAD. Collision geometry: the same primitives.
MATERIALS = {
    "kuka_orange": "1.0 0.4 0.0 1.0",
    "light_grey": "0.8 0.8 0.82 1.0",
    "dark_grey": "0.25 0.25 0.28 1.0",
    "black": "0.05 0.05 0.05 1.0",
    "aluminium": "0.75 0.77 0.8 1.0",
}


def geom_cylinder(r, length):
    return f'<cylinder radius="{fmt(r)}" length="{fmt(length)}"/>'


def geom_box(sx, sy, sz):
    return f'<box size="{v3((sx, sy, sz))}"/>'


def geom_sphere(r):
    return f'<sphere radius="{fmt(r)}"/>'


def visual(geometry, xyz=(0, 0, 0), rpy=(0, 0, 0), material="light_grey", collision=True):
    """One <visual> (and the same <collision> unless collision=False) of a link."""
    origin = f'<origin xyz="{v3(xyz)}" rpy="{v3(rpy)}"/>'
    s = (f'    <visual>\n      {origin}\n      <geometry>{geometry}</geometry>\n'
         f'      <material name="{material}"><color rgba="{MATERIALS[material]}"/></material>\n    </visual>\n')
    if collision:
        s += f'    <collision>\n      {origin}\n      <geometry>{geometry}</geometry>\n    </collision>\n'
    return s


# ---- XML writers --------------------------------------------------------------------------------------
def link_xml(name, mass=None, com=(0, 0, 0), inertia=None, rpy=(0, 0, 0), visuals=()):
    vis = "".join(visuals)
    if mass is None:
        if not vis:
            return f'  <link name="{name}"/>\n'
        return f'  <link name="{name}">\n{vis}  </link>\n'
    i = inertia
    return (
        f'  <link name="{name}">\n'
        f'    <inertial>\n'
        f'      <origin xyz="{v3(com)}" rpy="{v3(rpy)}"/>\n'
        f'      <mass value="{fmt(mass)}"/>\n'
        f'      <inertia ixx="{fmt(i[0][0])}" ixy="{fmt(i[0][1])}" ixz="{fmt(i[0][2])}" '
        f'iyy="{fmt(i[1][1])}" iyz="{fmt(i[1][2])}" izz="{fmt(i[2][2])}"/>\n'
        f'    </inertial>\n'
        f'{vis}'
        f'  </link>\n'
    )


def joint_xml(name, jtype, parent, child, xyz=(0, 0, 0), rpy=(0, 0, 0), axis=None, limit=None, damping=None):
    s = f'  <joint name="{name}" type="{jtype}">\n'
    s += f'    <origin xyz="{v3(xyz)}" rpy="{v3(rpy)}"/>\n'
    s += f'    <parent link="{parent}"/>\n    <child link="{child}"/>\n'
    if axis is not None:
        s += f'    <axis xyz="{v3(axis)}"/>\n'
    if limit is not None:
        lo, hi, eff, vel = limit
        s += f'    <limit lower="{fmt(lo)}" upper="{fmt(hi)}" effort="{fmt(eff)}" velocity="{fmt(vel)}"/>\n'
    if damping is not None:
        s += f'    <dynamics damping="{fmt(damping)}" friction="0.0"/>\n'
    s += '  </joint>\n'
    return s


# ---- arm descriptions ---------------------------------------------------------------------------------
def tool_parts(flange_z):
    """JR3-like sensor (0.30 kg disk, 30 mm) + PG70-like gripper (1.40 kg, 90x90x100 mm box) on the flange."""
    sensor = (0.30, [0.0, 0.0, flange_z + 0.015], cylinder(0.30, 0.04, 0.03, "z"))
    gripper = (1.40, [0.002, 0.0, flange_z + 0.03 + 0.05], box(1.40, 0.09, 0.09, 0.10))
    return [sensor, gripper]


ARMS = {
    "lwr": dict(
        title="KUKA LWR 4+ (standard DH, public parameters), JR3-like F/T sensor and Schunk PG70-like gripper",
        alpha=[PI / 2, -PI / 2, -PI / 2, PI / 2, PI / 2, -PI / 2, 0.0],
        d=[0.3105, 0.0, 0.4, 0.0, 0.39, 0.0, 0.078],
        limits=[170, 120, 170, 120, 170, 120, 170],
        effort=[176, 176, 100, 100, 100, 38, 38],
        speed=[110, 110, 128, 128, 204, 184, 184],
        masses=[2.35, 2.35, 2.35, 2.35, 2.35, 1.1, 0.25],
        base_mass=2.0,
        radius=[0.07, 0.07, 0.065, 0.065, 0.06, 0.05, 0.04],
    ),
    "iiwa": dict(
        title="KUKA iiwa 7 R800 geometry (standard DH, public offsets), JR3-like F/T sensor, PG70-like gripper",
        alpha=[-PI / 2, PI / 2, PI / 2, -PI / 2, -PI / 2, PI / 2, 0.0],
        d=[0.34, 0.0, 0.40, 0.0, 0.40, 0.0, 0.126],
        limits=[170, 120, 170, 120, 170, 120, 175],
        effort=[176, 176, 110, 110, 110, 40, 40],
        speed=[98, 98, 100, 130, 140, 180, 180],
        masses=[3.45, 3.48, 4.06, 3.48, 2.16, 2.35, 3.13],
        base_mass=5.0,
        radius=[0.075, 0.075, 0.07, 0.07, 0.065, 0.06, 0.05],
    ),
}

# Small tilts of the principal axes (rad), so that the inertial rpy path is exercised.
TILTS = [(0.03, -0.02, 0.05), (-0.04, 0.02, 0.01), (0.02, 0.03, -0.03), (0.05, 0.0, 0.02),
         (-0.02, -0.04, 0.03), (0.01, 0.02, -0.05), (0.0, 0.0, 0.0)]


def arm_body(kind, prefix=""):
    """Links and joints of one arm; returns (base link name, xml text)."""
    a = ARMS[kind]
    p = f"{prefix}{kind}_"
    out = []
    base = f"{p}base_link"
    out.append(link_xml(base, a["base_mass"], (0, 0, 0.05),
                        cylinder(a["base_mass"], 0.08, 0.10, "z"),
                        visuals=[visual(geom_cylinder(0.08, 0.10), (0, 0, 0.05), material="dark_grey")]))
    prev = base
    prev_xyz, prev_rpy = (0, 0, 0), (0, 0, 0)
    for i in range(7):
        m, r = a["masses"][i], a["radius"][i]
        name = f"{p}link_{i + 1}"
        dz, al = a["d"][i], a["alpha"][i]
        colour = "kuka_orange" if i % 2 == 0 else "light_grey"
        # every link: a sphere at its joint, and its body (below)
        vis = [visual(geom_sphere(r), material=colour)]
        if i == 6:
            flange = dz
            parts = [(m, [0.0, 0.0, 0.6 * flange], cylinder(m, r, flange, "z"))] + tool_parts(flange)
            mass, com, inertia = combine(parts)
            rpy = (0, 0, 0)
            vis.append(visual(geom_cylinder(r, flange), (0, 0, 0.5 * flange), material="dark_grey"))
        elif dz > 0:
            # link along its own z axis up to the next joint
            mass, com = m, [0.0, 0.008 * (1 if i % 4 == 0 else -1), 0.62 * dz]
            inertia, rpy = cylinder(m, r, 0.55 * dz, "z"), TILTS[i]
            vis.append(visual(geom_cylinder(r, dz), (0, 0, 0.5 * dz), material=colour))
        else:
            # d = 0: the link bends toward the next joint's z axis, which is (0, -sin(alpha), 0) here
            s = -math.sin(al)
            reach = 0.12 if i < 5 else 0.03
            mass, com = m, [0.004, s * reach, -0.01]
            inertia, rpy = cylinder(m, r, 2 * reach + 0.05, "y"), TILTS[i]
            vis.append(visual(geom_cylinder(r, reach + 0.05), (0, s * 0.5 * reach, 0), (PI / 2, 0, 0),
                              material=colour))
        out.append(link_xml(name, mass, com, inertia, rpy, visuals=vis))
        lim = deg(a["limits"][i])
        out.append(joint_xml(f"{p}joint_{i + 1}", "revolute", prev, name, prev_xyz, prev_rpy, (0, 0, 1),
                             (-lim, lim, a["effort"][i], deg(a["speed"][i]))))
        prev = name
        prev_xyz, prev_rpy = (0, 0, dz), (al, 0, 0)
    # flange (DH frame 7), sensor frame, grasp / tool centre point
    # the tool's mass is link 7's (tool_parts); its shape is drawn on the frames: the flange plate, the JR3
    # disk about the sensor frame, the PG70 body and its two fingers, a small sphere at the grasp point
    out.append(link_xml(f"{p}flange", visuals=[
        visual(geom_cylinder(0.045, 0.006), (0, 0, 0.003), material="dark_grey")]))
    out.append(joint_xml(f"{p}flange_joint", "fixed", prev, f"{p}flange", prev_xyz, prev_rpy))
    out.append(link_xml(f"{p}ft_sensor", visuals=[
        visual(geom_cylinder(0.04, 0.03), material="black"),
        visual(geom_box(0.09, 0.09, 0.10), (0, 0, 0.065), material="light_grey"),
        visual(geom_box(0.02, 0.015, 0.05), (0, 0.03, 0.14), material="dark_grey"),
        visual(geom_box(0.02, 0.015, 0.05), (0, -0.03, 0.14), material="dark_grey"),
    ]))
    out.append(joint_xml(f"{p}ft_sensor_joint", "fixed", f"{p}flange", f"{p}ft_sensor", (0, 0, 0.015)))
    out.append(link_xml(f"{p}ee", visuals=[visual(geom_sphere(0.012), material="kuka_orange", collision=False)]))
    # ee x axis = flange z axis (x points out of the gripper): R = Ry(-pi/2)
    out.append(joint_xml(f"{p}ee_joint", "fixed", f"{p}flange", f"{p}ee", (0, 0, 0.15), (0, -PI / 2, 0)))
    return base, "".join(out)


def arm_urdf(kind):
    _, body = arm_body(kind)
    name = {"lwr": "lwr4plus", "iiwa": "iiwa7"}[kind]
    return (f'<?xml version="1.0"?>\n<!-- {ARMS[kind]["title"]}. Generated by urdf/generate_urdfs.py. -->\n'
            f'<robot name="{name}">\n{body}</robot>\n')


# Arm base x on the platform. The grasp points sit 0.80 m in front of the platform centre at z = 0.90 m with
# the gripper pointing forward (ee x = platform x). With the arm base z axis forward, the wrist centre is
# then 0.80 - tool - flange = 0.57 m (LWR) / 0.52 m (iiwa) in front of the platform centre, so the shoulder
# must sit well behind it for the elbow to bend within the +-120 deg joint-4 limit: at x = 0.05 the pose is out
# of reach (joint 4 would need about 146 deg). These mounts give a comfortable elbow (joint 4 about 75 deg at the
# nominal grasp, every grasp x in 0.70..0.90 reachable; checked by damped least-squares IK with Pinocchio).
MOUNT_X = {"lwr": -0.35, "iiwa": -0.45}


def robot_urdf(name, kind, title):
    s = f'<?xml version="1.0"?>\n<!-- {title}. Generated by urdf/generate_urdfs.py. -->\n<robot name="{name}">\n'
    # omnidirectional platform: origin on the floor at the platform centre, x forward, z up
    # the platform's body and its four omni wheels (0.15 m diameter) at the corners
    wheels = [visual(geom_cylinder(0.075, 0.06), (x, y, 0.075), (PI / 2, 0, 0), material="black")
              for x in (0.30, -0.30) for y in (0.27, -0.27)]
    s += link_xml("base_link", 60.0, (0, 0, 0.15), box(60.0, 0.80, 0.60, 0.30),
                  visuals=[visual(geom_box(0.80, 0.60, 0.22), (0, 0, 0.19), material="dark_grey")] + wheels)
    s += link_xml("torso_link", 15.0, (-0.35, 0, 0.65), box(15.0, 0.30, 0.40, 0.70),
                  visuals=[visual(geom_box(0.30, 0.40, 0.70), (-0.35, 0, 0.65), material="light_grey"),
                           visual(geom_box(0.12, 0.70, 0.10), (-0.35 + 0.0, 0, 1.00), material="dark_grey")])
    s += joint_xml("torso_joint", "fixed", "base_link", "torso_link", (0, 0, 0.0))
    for side, y in (("left", 0.26), ("right", -0.26)):
        base, body = arm_body(kind, f"{side}_")
        s += body
        # arm base on a bracket beside the torso, z axis pointing forward (+x): R = Ry(pi/2)
        s += joint_xml(f"{side}_{kind}_mount_joint", "fixed", "torso_link", base, (MOUNT_X[kind], y, 1.00), (0, PI / 2, 0))
    return s + "</robot>\n"


# The paper's object, to look at (its dynamics are the world file's: object.mass, object.inertia): an aluminium
# frame of 1.20 m along x by 0.80 m along y (coop_world::object::rectangular_frame_inertia's geometry), of
# 40 x 40 mm profile (assumed). The four handholds sit at the nominal grasp points (rho_i of
# params/paper_unbiased.yaml: x = +-0.39 m, y = +-0.24 m (robot 1's side, x > 0) and +-0.28 m (robot 2's)),
# on two cross bars at x = +-0.39 m (assumed: the paper's text does not say how they are mounted), 30 mm bars
# 0.12 m long. One link, `object`, the frame the sim bridge publishes in /tf; no inertial (a description to
# draw, not the model).
OBJECT = dict(sx=1.20, sy=0.80, profile=0.04,
              handholds=[(0.39, -0.24), (0.39, 0.24), (-0.39, -0.28), (-0.39, 0.28)])


def object_urdf():
    o = OBJECT
    p = o["profile"]
    hx, hy = o["sx"] / 2 - p / 2, o["sy"] / 2 - p / 2
    vis = [visual(geom_box(o["sx"], p, p), (0, y, 0), material="aluminium") for y in (hy, -hy)]
    vis += [visual(geom_box(p, o["sy"] - 2 * p, p), (x, 0, 0), material="aluminium") for x in (hx, -hx)]
    vis += [visual(geom_box(p, o["sy"] - 2 * p, p), (x, 0, 0), material="aluminium")
            for x in sorted({abs(h[0]) for h in o["handholds"]} | {-abs(h[0]) for h in o["handholds"]})]
    vis += [visual(geom_cylinder(0.015, 0.12), (x, y, 0), material="dark_grey")
            for x, y in o["handholds"]]
    s = ('<?xml version="1.0"?>\n<!-- The paper\'s object: a 1.20 m x 0.80 m aluminium frame with four handholds, '
         'to draw (its dynamics are the world file\'s). Generated by urdf/generate_urdfs.py. -->\n'
         '<robot name="object">\n')
    s += link_xml("object", visuals=vis)
    return s + "</robot>\n"


def main():
    files = {
        "object.urdf": object_urdf(),
        "lwr4plus.urdf": arm_urdf("lwr"),
        "iiwa7.urdf": arm_urdf("iiwa"),
        "robot1.urdf": robot_urdf("robot1", "iiwa", "Robot 1: omnidirectional platform, torso, two iiwa 7 arms"),
        "robot2.urdf": robot_urdf("robot2", "lwr", "Robot 2: omnidirectional platform, torso, two LWR 4+ arms"),
    }
    for fname, text in files.items():
        with open(os.path.join(HERE, fname), "w") as f:
            f.write(text)
        print("wrote", os.path.join(HERE, fname))


if __name__ == "__main__":
    main()
