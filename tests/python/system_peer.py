"""rclpy (Fast DDS) peer for the whole-system tests (tests/tests/integration/system.rs).

Joins the running team's domain, waits (bounded) until the expected nodes are in the graph and one wrench and
one joint reference of every listed arm were received, and prints one JSON object on stdout: the node graph,
the topic types, and the fields of the first wrench and joint reference of each arm. On a deadline it still
prints what it saw, with "ok": false.

  system_peer.py --arms arm1,arm2 --platforms platform1 --timeout 60
"""
import argparse
import json
import time

import rclpy
from rclpy.qos import QoSProfile, ReliabilityPolicy, DurabilityPolicy, HistoryPolicy


def reliable(depth=10):
    return QoSProfile(depth=depth, reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.VOLATILE, history=HistoryPolicy.KEEP_LAST)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--arms", required=True)
    ap.add_argument("--platforms", required=True)
    ap.add_argument("--timeout", type=float, default=60.0)
    a = ap.parse_args()
    arms = a.arms.split(",")
    platforms = a.platforms.split(",")
    from geometry_msgs.msg import WrenchStamped
    from trajectory_msgs.msg import JointTrajectory

    rclpy.init()
    node = rclpy.create_node("system_peer")
    wrenches, refs = {}, {}

    def keep(store, arm):
        def cb(m):
            store.setdefault(arm, m)
        return cb

    for arm in arms:
        node.create_subscription(WrenchStamped, f"/{arm}/wrench", keep(wrenches, arm), reliable())
        node.create_subscription(JointTrajectory, f"/{arm}/joint_reference", keep(refs, arm), reliable())
    want_nodes = {("sim_bridge", "/"), ("object_trajectory", "/"), ("internal_wrench", "/")}
    want_nodes |= {("arm", f"/{x}") for x in arms}
    want_nodes |= {("base_coordinator", f"/{p}") for p in platforms}

    def done():
        names = set(node.get_node_names_and_namespaces())
        return want_nodes <= names and len(wrenches) == len(arms) and len(refs) == len(arms)

    t0 = time.monotonic()
    while time.monotonic() - t0 < a.timeout and not done():
        rclpy.spin_once(node, timeout_sec=0.05)
    ok = done()
    res = {
        "ok": ok,
        "seconds": time.monotonic() - t0,
        "nodes": sorted([list(x) for x in node.get_node_names_and_namespaces()]),
        "topics": sorted([[t, ty] for t, ty in node.get_topic_names_and_types()]),
        "wrench": {
            arm: {
                "stamp": [m.header.stamp.sec, m.header.stamp.nanosec],
                "frame_id": m.header.frame_id,
                "force": [m.wrench.force.x, m.wrench.force.y, m.wrench.force.z],
                "torque": [m.wrench.torque.x, m.wrench.torque.y, m.wrench.torque.z],
            }
            for arm, m in wrenches.items()
        },
        "joint_reference": {
            arm: {
                "stamp": [m.header.stamp.sec, m.header.stamp.nanosec],
                "joint_names": list(m.joint_names),
                "points": [
                    {
                        "positions": list(p.positions),
                        "velocities": list(p.velocities),
                        "accelerations": list(p.accelerations),
                        "time_from_start": [p.time_from_start.sec, p.time_from_start.nanosec],
                    }
                    for p in m.points
                ],
            }
            for arm, m in refs.items()
        },
    }
    print(json.dumps(res))
    node.destroy_node()
    rclpy.shutdown()


if __name__ == "__main__":
    main()
