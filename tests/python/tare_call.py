"""Calls an arm's sensor tare service (std_srvs/srv/Trigger), as `ros2 service call /arm2/arm/tare
std_srvs/srv/Trigger` does: rclpy with Fast DDS, an independent client.

  tare_call.py --service /arm2/arm/tare [--after 2.0] [--timeout 30]

Waits until the service is there, then --after seconds more, calls it once and prints
{"ok": true, "success": ..., "message": ..., "found_after_s": t, "answered_in_s": t}.
"""
import argparse
import json
import time

import rclpy


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--service", required=True)
    ap.add_argument("--after", type=float, default=0.0)
    ap.add_argument("--timeout", type=float, default=30.0)
    a = ap.parse_args()
    from std_srvs.srv import Trigger
    rclpy.init()
    node = rclpy.create_node("tare_call")
    cli = node.create_client(Trigger, a.service)
    t0 = time.monotonic()
    found = cli.wait_for_service(timeout_sec=a.timeout)
    found_after = time.monotonic() - t0
    out = {"ok": False, "found_after_s": found_after}
    if found:
        t_end = time.monotonic() + a.after
        while time.monotonic() < t_end:
            rclpy.spin_once(node, timeout_sec=0.05)
        t1 = time.monotonic()
        fut = cli.call_async(Trigger.Request())
        rclpy.spin_until_future_complete(node, fut, timeout_sec=a.timeout)
        r = fut.result()
        if r is not None:
            out.update(ok=True, success=r.success, message=r.message, answered_in_s=time.monotonic() - t1)
    print(json.dumps(out))
    node.destroy_node()
    rclpy.shutdown()


if __name__ == "__main__":
    main()
