"""Sends the explicit resume command of the team: std_msgs/String on /team/resume (reliable, volatile).

  faults_resume.py --data "operator: arm2 restarted" [--timeout 20]

Waits until the sim bridge's subscription is matched, publishes 12 times 0.4 s apart (the first samples can be lost while the
sim bridge's reader is still matching under load; a resume while running is only logged), prints {"ok": true, "matched_after_s": t}.
"""
import argparse
import json
import time

import rclpy
from rclpy.qos import QoSProfile, ReliabilityPolicy, DurabilityPolicy, HistoryPolicy


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--data", default="resume")
    ap.add_argument("--timeout", type=float, default=20.0)
    a = ap.parse_args()
    from std_msgs.msg import String
    rclpy.init()
    node = rclpy.create_node("faults_resume")
    qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.VOLATILE, history=HistoryPolicy.KEEP_LAST)
    pub = node.create_publisher(String, "/team/resume", qos)
    t0 = time.monotonic()
    while pub.get_subscription_count() == 0 and time.monotonic() - t0 < a.timeout:
        rclpy.spin_once(node, timeout_sec=0.05)
    matched = pub.get_subscription_count() > 0
    t_match = time.monotonic() - t0
    # a sample written right after the match can reach a reader that has not matched this writer yet:
    # send it a few times (the sim bridge ignores a resume while not stopped)
    for _ in range(12 if matched else 0):
        pub.publish(String(data=a.data))
        t_end = time.monotonic() + 0.4
        while time.monotonic() < t_end:
            rclpy.spin_once(node, timeout_sec=0.05)
    print(json.dumps({"ok": matched, "matched_after_s": t_match}))
    node.destroy_node()
    rclpy.shutdown()


if __name__ == "__main__":
    main()
