"""rclpy (Fast DDS) client for the coop_runtime large-reply test.

Against a running coop_demo_node: lists every parameter, then asks for all of them in one
GetParameters call (what `ros2 param dump` does), then once more for one parameter (a reply
after the large one must still arrive). Prints one JSON object: whether each reply came,
how long it took, the number of values, and the serialized (CDR) size of the large reply.
Every wait has a deadline.
"""
import argparse
import json
import sys
import time

import rclpy
from rclpy.serialization import serialize_message
from rcl_interfaces.srv import GetParameters, ListParameters


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--node", default="/demo")
    ap.add_argument("--timeout", type=float, default=20.0)
    a = ap.parse_args()
    rclpy.init()
    node = rclpy.create_node("coop_bigparams_client")
    out = {"ok": False}
    try:
        lst = node.create_client(ListParameters, f"{a.node}/list_parameters")
        get = node.create_client(GetParameters, f"{a.node}/get_parameters")
        t0 = time.monotonic()
        ready = lst.wait_for_service(timeout_sec=a.timeout) and get.wait_for_service(
            timeout_sec=a.timeout)
        out["services_ready"] = ready
        out["discovery_seconds"] = time.monotonic() - t0
        if not ready:
            return out

        def call(client, req):
            t = time.monotonic()
            fut = client.call_async(req)
            rclpy.spin_until_future_complete(node, fut, timeout_sec=a.timeout)
            return (fut.result() if fut.done() else None), time.monotonic() - t

        names_resp, _ = call(lst, ListParameters.Request())
        if names_resp is None:
            out["error"] = "list_parameters timed out"
            return out
        names = list(names_resp.result.names)
        out["names"] = len(names)
        req = GetParameters.Request()
        req.names = names
        big, secs = call(get, req)
        out["all_seconds"] = secs
        out["all_received"] = big is not None
        if big is not None:
            out["all_values"] = len(big.values)
            out["reply_bytes"] = len(serialize_message(big))
        one = GetParameters.Request()
        one.names = [names[0]] if names else []
        small, secs = call(get, one)
        out["after_seconds"] = secs
        out["after_received"] = small is not None
        out["ok"] = big is not None and small is not None and out["all_values"] == len(names)
        return out
    finally:
        print(json.dumps(out), flush=True)
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    main()
    sys.exit(0)
