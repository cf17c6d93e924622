#!/usr/bin/env python3
"""rclpy (Fast DDS) reader of the markers node's /team/markers (nodes/markers_node/tests/integration/rclpy_reader.rs).

Subscribes to /team/markers as visualization_msgs/msg/MarkerArray (reliable, volatile), waits (bounded)
for an array with at least --min-markers markers, and prints one JSON object on stdout: ok, how many
arrays it received, the topic's type as the ROS graph reports it, and the markers of the last full array
(ns, id, type, action, frame_id, frame_locked, scale, color, points, text). On the deadline it still
prints what it saw, with "ok": false.

  markers_peer.py --min-markers 8 --timeout 60
"""
import argparse
import json
import time

import rclpy
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy


def marker(m):
    return {
        "ns": m.ns,
        "id": m.id,
        "type": m.type,
        "action": m.action,
        "frame_id": m.header.frame_id,
        "stamp": [m.header.stamp.sec, m.header.stamp.nanosec],
        "frame_locked": m.frame_locked,
        "scale": [m.scale.x, m.scale.y, m.scale.z],
        "color": [m.color.r, m.color.g, m.color.b, m.color.a],
        "orientation_w": m.pose.orientation.w,
        "points": [[p.x, p.y, p.z] for p in m.points],
        "text": m.text,
    }


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--min-markers", type=int, required=True)
    ap.add_argument("--timeout", type=float, default=60.0)
    a = ap.parse_args()
    from visualization_msgs.msg import MarkerArray

    rclpy.init()
    node = rclpy.create_node("markers_peer")
    got = {"n": 0, "full": None}

    def cb(m):
        got["n"] += 1
        if len(m.markers) >= a.min_markers:
            got["full"] = m

    qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.VOLATILE, history=HistoryPolicy.KEEP_LAST)
    node.create_subscription(MarkerArray, "/team/markers", cb, qos)
    t0 = time.monotonic()
    while time.monotonic() - t0 < a.timeout and got["full"] is None:
        rclpy.spin_once(node, timeout_sec=0.05)
    types = dict(node.get_topic_names_and_types())
    full = got["full"]
    res = {
        "ok": full is not None,
        "seconds": time.monotonic() - t0,
        "received": got["n"],
        "topic_types": types.get("/team/markers", []),
        "markers": [marker(m) for m in full.markers] if full is not None else [],
    }
    print(json.dumps(res))
    node.destroy_node()
    rclpy.shutdown()


if __name__ == "__main__":
    main()
