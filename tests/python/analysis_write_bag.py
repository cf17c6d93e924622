#!/usr/bin/env python3
"""Writes a small rosbag2 bag (MCAP storage) with the topics of the node protocol using the
independent `rosbags` writer (its own CDR serializer and the Jazzy type store), for
coop-analyze to read.

  analysis_write_bag.py OUT_DIR MSG_DIR

Scenario (numbers the Rust test checks): Ts = 0.01 s, 1200 steps (12 s), t_s = 1 s (first
RUNNING /team/status), the object translates along +x at 0.05 m/s for 10 s. Four arms with the
paper's grasps; arms 1 and 4 squeeze each other with SQUEEZE N along the line between their grasp
points (an internal wrench (22)-(24)); every arm carries a quarter of the 3.2 kg object's weight
(external (26)). The wrist wrench is expressed in a sensor frame 0.135 m behind the end effector,
turned -90 deg about y (the suite's URDF). Prints a JSON summary on stdout.
"""

import json
import math
import sys
from pathlib import Path

import numpy as np
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

TS = 0.01
STEPS = 1200
T_S = 1.0
SPEED = 0.05
SQUEEZE = 7.5
MASS = 3.2
RHO = np.array([[0.39, -0.24, 0.0], [0.39, 0.24, 0.0], [-0.39, -0.28, 0.0], [-0.39, 0.28, 0.0]])
ETA = [(0.0, 0.0, 0.0, 1.0), (0.0, 0.0, 0.0, 1.0), (1.0, 0.0, 0.0, 0.0), (1.0, 0.0, 0.0, 0.0)]
P_ES = np.array([-0.135, 0.0, 0.0])  # sensor origin in the end-effector frame


def rot_wxyz(q):
    w, x, y, z = q
    n = math.sqrt(w * w + x * x + y * y + z * z)
    w, x, y, z = w / n, x / n, y / n, z / n
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def rot_y(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def quat_xyzw(r):
    # rotation matrix -> (x, y, z, w)
    t = np.trace(r)
    if t > 0:
        s = math.sqrt(t + 1.0) * 2
        return ((r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s, 0.25 * s)
    i = int(np.argmax(np.diag(r)))
    j, k = (i + 1) % 3, (i + 2) % 3
    s = math.sqrt(1.0 + r[i, i] - r[j, j] - r[k, k]) * 2
    q = [0.0, 0.0, 0.0, 0.0]
    q[i] = 0.25 * s
    q[j] = (r[j, i] + r[i, j]) / s
    q[k] = (r[k, i] + r[i, k]) / s
    q[3] = (r[k, j] - r[j, k]) / s
    return tuple(q)


def main():
    out = Path(sys.argv[1])
    msg_dir = Path(sys.argv[2])
    ts = get_typestore(Stores.ROS2_JAZZY)
    for name in ("TeamStatus",):
        ts.register(get_types_from_msg((msg_dir / f"{name}.msg").read_text(), f"coop_msgs/msg/{name}"))
    T = ts.types
    Time = T["builtin_interfaces/msg/Time"]
    Duration = T["builtin_interfaces/msg/Duration"]
    Header = T["std_msgs/msg/Header"]
    V3 = T["geometry_msgs/msg/Vector3"]
    Point = T["geometry_msgs/msg/Point"]
    Quat = T["geometry_msgs/msg/Quaternion"]
    Pose = T["geometry_msgs/msg/Pose"]

    def hdr(t, frame):
        ns = int(round(t * 1e9))
        return Header(stamp=Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000), frame_id=frame)

    def pose(p, r):
        x, y, z, w = quat_xyzw(r)
        return Pose(position=Point(x=float(p[0]), y=float(p[1]), z=float(p[2])),
                    orientation=Quat(x=x, y=y, z=z, w=w))

    def v3(a):
        return V3(x=float(a[0]), y=float(a[1]), z=float(a[2]))

    r_es = rot_y(-math.pi / 2)
    u = (RHO[3] - RHO[0]) / np.linalg.norm(RHO[3] - RHO[0])
    f_int = [SQUEEZE * u, np.zeros(3), np.zeros(3), -SQUEEZE * u]
    weight = np.array([0.0, 0.0, -MASS * 9.81])
    counts = {}
    with Writer(out, version=9, storage_plugin=StoragePlugin.MCAP) as w:
        conns = {}

        def conn(topic, msgtype):
            if topic not in conns:
                conns[topic] = w.add_connection(topic, msgtype, typestore=ts)
            return conns[topic]

        def put(topic, msgtype, t, msg):
            w.write(conn(topic, msgtype), int(round(t * 1e9)), ts.serialize_cdr(msg, msgtype))
            counts[topic] = counts.get(topic, 0) + 1

        put("/team/status", "coop_msgs/msg/TeamStatus", 0.0, T["coop_msgs/msg/TeamStatus"](
            header=hdr(T_S, ""), state=1, reason="", arm_names=[f"arm{i}" for i in range(1, 5)],
            arm_ready=np.array([True] * 4), arm_fault=np.array([False] * 4)))
        for k in range(STEPS):
            t = k * TS
            tau = t - T_S
            moving = 0.0 <= tau < 10.0
            x = SPEED * min(max(tau, 0.0), 10.0)
            p_obj = np.array([x, 0.0, 0.0])
            vel = np.array([SPEED if moving else 0.0, 0.0, 0.0])
            eye = np.eye(3)
            put("/object/desired_pose", "geometry_msgs/msg/PoseStamped", t,
                T["geometry_msgs/msg/PoseStamped"](header=hdr(t, "world"), pose=pose(p_obj, eye)))
            put("/object/pose", "geometry_msgs/msg/PoseStamped", t,
                T["geometry_msgs/msg/PoseStamped"](header=hdr(t, "world"), pose=pose(p_obj + [0.0, 0.003, 0.0], eye)))
            put("/object/desired_twist", "geometry_msgs/msg/TwistStamped", t,
                T["geometry_msgs/msg/TwistStamped"](header=hdr(t, "object"),
                                                    twist=T["geometry_msgs/msg/Twist"](linear=v3(vel), angular=v3([0, 0, 0]))))
            plat = [p_obj + [1.2, 0.0, 0.0], p_obj + [-1.2, 0.0, 0.0]]
            for j in range(2):
                cov = np.zeros(36)
                put(f"/platform{j + 1}/odom", "nav_msgs/msg/Odometry", t, T["nav_msgs/msg/Odometry"](
                    header=hdr(t, "world"), child_frame_id=f"platform{j + 1}",
                    pose=T["geometry_msgs/msg/PoseWithCovariance"](pose=pose(plat[j], eye), covariance=cov),
                    twist=T["geometry_msgs/msg/TwistWithCovariance"](
                        twist=T["geometry_msgs/msg/Twist"](linear=v3(vel), angular=v3([0, 0, 0])), covariance=cov)))
            for i in range(4):
                r_oe = rot_wxyz(ETA[i])
                p_we = p_obj + [0.0, 0.003, 0.0] + RHO[i]
                j = 0 if i < 2 else 1
                put(f"/arm{i + 1}/ee_pose", "geometry_msgs/msg/PoseStamped", t,
                    T["geometry_msgs/msg/PoseStamped"](header=hdr(t, f"platform{j + 1}"), pose=pose(p_we - plat[j], r_oe)))
                # wrench at the grasp point, object axes -> sensor frame at the sensor origin
                f_o = f_int[i] + weight / 4.0
                tau_o = -np.cross(RHO[i], weight) / 4.0
                r_os = r_oe @ r_es
                s_o = r_oe @ P_ES
                f_s = r_os.T @ f_o
                tau_s = r_os.T @ (tau_o + np.cross(-s_o, f_o))
                put(f"/arm{i + 1}/wrench", "geometry_msgs/msg/WrenchStamped", t, T["geometry_msgs/msg/WrenchStamped"](
                    header=hdr(t, f"arm{i + 1}_ft_sensor"),
                    wrench=T["geometry_msgs/msg/Wrench"](force=v3(f_s), torque=v3(tau_s))))
                q = np.full(7, 0.1 * i)
                put(f"/arm{i + 1}/joint_states", "sensor_msgs/msg/JointState", t, T["sensor_msgs/msg/JointState"](
                    header=hdr(t, ""), name=[f"j{n}" for n in range(7)], position=q,
                    velocity=np.zeros(7), effort=np.zeros(0)))
                put(f"/arm{i + 1}/joint_reference", "trajectory_msgs/msg/JointTrajectory", t,
                    T["trajectory_msgs/msg/JointTrajectory"](
                        header=hdr(t, ""), joint_names=[f"j{n}" for n in range(7)],
                        points=[T["trajectory_msgs/msg/JointTrajectoryPoint"](
                            positions=q, velocities=np.zeros(7), accelerations=np.zeros(7),
                            effort=np.zeros(0), time_from_start=Duration(sec=0, nanosec=0))]))
            if k % 10 == 0:
                tfs = []
                for i in range(4):
                    r_oe = rot_wxyz(ETA[i])
                    p_we = p_obj + [0.0, 0.003, 0.0] + RHO[i]
                    for child, p, r in ((f"arm{i + 1}_ee", p_we, r_oe),
                                        (f"arm{i + 1}_ft_sensor", p_we + r_oe @ P_ES, r_oe @ r_es)):
                        x_, y_, z_, w_ = quat_xyzw(r)
                        tfs.append(T["geometry_msgs/msg/TransformStamped"](
                            header=hdr(t, "world"), child_frame_id=child,
                            transform=T["geometry_msgs/msg/Transform"](
                                translation=v3(p), rotation=Quat(x=x_, y=y_, z=z_, w=w_))))
                put("/tf", "tf2_msgs/msg/TFMessage", t, T["tf2_msgs/msg/TFMessage"](transforms=tfs))
    print(json.dumps({"bag": str(out), "counts": counts, "squeeze": SQUEEZE, "u": u.tolist()}))


if __name__ == "__main__":
    main()
