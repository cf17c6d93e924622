"""rclpy (Fast DDS) peer for the arm_node live-gain test: sets parameters of a running arm_node through
its parameter services exactly as `ros2 param set` does, and prints one JSON object.

  nodes_ctl_params.py --node /arm1/arm --name impedance.stiffness --values '[[800,...],[-1,...]]'

Each value list is set in turn; the answer has per set {"successful", "reason"} and the value read back
after all sets. Every wait has a deadline.
"""
import argparse
import json
import sys
import time

import rclpy
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--node", required=True)
    ap.add_argument("--name", required=True)
    ap.add_argument("--values", required=True, help="JSON list of values to set in turn")
    ap.add_argument("--timeout", type=float, default=20.0)
    a = ap.parse_args()
    rclpy.init()
    node = Node("nodes_ctl_params")
    out = {"ok": False}
    try:
        client = AsyncParameterClient(node, a.node)
        t0 = time.monotonic()
        out["services_ready"] = client.wait_for_services(timeout_sec=a.timeout)
        out["discovery_seconds"] = time.monotonic() - t0
        if out["services_ready"]:
            def call(fut):
                rclpy.spin_until_future_complete(node, fut, timeout_sec=a.timeout)
                if not fut.done():
                    raise TimeoutError("service call timed out")
                return fut.result()
            results = []
            for v in json.loads(a.values):
                if isinstance(v, list):
                    v = [float(x) for x in v]
                r = call(client.set_parameters([Parameter(a.name, value=v)])).results[0]
                results.append({"value": v, "successful": r.successful, "reason": r.reason})
            out["sets"] = results
            got = call(client.get_parameters([a.name])).values[0]
            out["after"] = list(got.double_array_value) if len(got.double_array_value) else got.double_value
            out["ok"] = True
    except Exception as e:  # reported to the Rust test, which fails with it
        out["error"] = f"{type(e).__name__}: {e}"
    print(json.dumps(out), flush=True)
    node.destroy_node()
    rclpy.shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
