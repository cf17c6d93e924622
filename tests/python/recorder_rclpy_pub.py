#!/usr/bin/env python3
"""rclpy (Fast DDS) publisher for the recorder round-trip test.

Publishes known messages on several topics and types, with the QoS a ROS 2 user would use,
then prints one JSON object on stdout: {"ok": bool, "published": {topic: [plain msg, ...]}}
(plain = the message as nested dicts/lists, see msgs_cdr_check.plain_rclpy).

  /py/latched   std_msgs/msg/String          reliable, transient local (published first, once)
  /py/wrench    geometry_msgs/msg/WrenchStamped  reliable, keep last 10
  /py/joints    sensor_msgs/msg/JointState   reliable, keep last 10
  /py/odom      nav_msgs/msg/Odometry        reliable, keep last 10
  /py/int       std_msgs/msg/Int32           reliable (a type coop_msgs does not define)

Every wait has a deadline (--timeout); it waits until each topic of --wait-for (default: all
but the latched one) has a subscriber before it publishes.
"""
import argparse
import json
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import rclpy  # noqa: E402
from rclpy.duration import Duration  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy, DurabilityPolicy, HistoryPolicy  # noqa: E402
from geometry_msgs.msg import WrenchStamped  # noqa: E402
from nav_msgs.msg import Odometry  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402
from std_msgs.msg import Int32, String  # noqa: E402

from msgs_cdr_check import plain_rclpy  # noqa: E402


def qos(depth=10, latched=False):
    return QoSProfile(depth=depth, reliability=ReliabilityPolicy.RELIABLE,
                      durability=(DurabilityPolicy.TRANSIENT_LOCAL if latched
                                  else DurabilityPolicy.VOLATILE),
                      history=HistoryPolicy.KEEP_LAST)


def wrench(i):
    m = WrenchStamped()
    m.header.stamp.sec = i // 1000
    m.header.stamp.nanosec = (i % 1000) * 1_000_000
    m.header.frame_id = "py_sensor"
    m.wrench.force.x, m.wrench.force.y, m.wrench.force.z = 0.5 * i, -0.25 * i, 1e-3 * i
    m.wrench.torque.x, m.wrench.torque.y, m.wrench.torque.z = 1.0 / (i + 1), 3.0, -7.125
    return m


def joints(i):
    m = JointState()
    m.header.stamp.sec = i
    m.header.frame_id = ""
    m.name = [f"j{k}" for k in range(1, 8)]
    m.position = [0.1 * k + 0.001 * i for k in range(7)]
    m.velocity = [-0.5 * k for k in range(7)]
    m.effort = []
    return m


def odom(i):
    m = Odometry()
    m.header.stamp.nanosec = i
    m.header.frame_id = "world"
    m.child_frame_id = "platform1"
    m.pose.pose.position.x = 0.01 * i
    m.pose.pose.orientation.w = 1.0
    m.pose.covariance = [float(k) for k in range(36)]
    m.twist.twist.angular.z = -0.5
    return m


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--count", type=int, default=50)
    ap.add_argument("--rate", type=float, default=200.0)
    ap.add_argument("--timeout", type=float, default=30.0)
    ap.add_argument("--linger", type=float, default=1.5)
    ap.add_argument("--ack-timeout", type=float, default=8.0,
                    help="longest wait for the subscribers' acknowledgements after publishing")
    ap.add_argument("--wait-for", default="/py/wrench,/py/joints,/py/odom,/py/int",
                    help="TOPIC[=N],...: topics that must have (N, default 1) subscribers "
                         "before publishing")
    a = ap.parse_args()
    rclpy.init()
    node = rclpy.create_node("recorder_test_pub")
    published = {}
    latched = node.create_publisher(String, "/py/latched", qos(1, latched=True))
    m = String()
    m.data = "latched before the recorder started"
    latched.publish(m)
    published["/py/latched"] = [plain_rclpy(m)]
    pubs = {
        "/py/latched": (latched, None),
        "/py/wrench": (node.create_publisher(WrenchStamped, "/py/wrench", qos()), wrench),
        "/py/joints": (node.create_publisher(JointState, "/py/joints", qos()), joints),
        "/py/odom": (node.create_publisher(Odometry, "/py/odom", qos()), odom),
        "/py/int": (node.create_publisher(Int32, "/py/int", qos()),
                    lambda i: Int32(data=i * 1000 - 7)),
    }
    t0 = time.monotonic()
    ok = False
    while time.monotonic() - t0 < a.timeout:
        if all(pubs[t][0].get_subscription_count() >= int(n or 1)
               for t, _, n in (w.partition("=") for w in a.wait_for.split(","))):
            ok = True
            break
        rclpy.spin_once(node, timeout_sec=0.05)
    if ok:
        # matched: give the reliable handshakes a moment, then publish
        time.sleep(0.5)
        for i in range(a.count):
            for topic, (p, make) in pubs.items():
                if make is None:
                    continue
                msg = make(i)
                p.publish(msg)
                published.setdefault(topic, []).append(plain_rclpy(msg))
            time.sleep(1.0 / a.rate)
        # Reliable delivery, the latched sample's late-joiner repair included, ends with the
        # subscribers' acknowledgements; Fast DDS repeats a lost heartbeat only every 3 s, so a
        # fixed linger alone loses the latched sample when the first exchange misses.
        for p, _ in pubs.values():
            if p.get_subscription_count() > 0:
                p.wait_for_all_acked(Duration(seconds=a.ack_timeout))
        t1 = time.monotonic()
        while time.monotonic() - t1 < a.linger:
            rclpy.spin_once(node, timeout_sec=0.05)
    json.dump({"ok": ok, "waited": time.monotonic() - t0, "published": published}, sys.stdout)
    sys.stdout.flush()
    node.destroy_node()
    rclpy.shutdown()


if __name__ == "__main__":
    main()
