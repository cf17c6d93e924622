"""rclpy (Fast DDS) peer for the composition tests: what a ROS 2 user sees of a running team.

  composition_graph.py --nodes /arm1/arm,/platform1/base_coordinator,... [--timeout S]

Waits (bounded) until every listed node is in the graph and its parameter services answer, then prints one
JSON object: the node names, the topics with types, per node its publishers/subscribers (`ros2 node info`)
and every parameter's name, type and value (`ros2 param dump`). "ok": false if a wait expired.
"""
import argparse
import json
import time

import rclpy
from rclpy.parameter_client import AsyncParameterClient
from rcl_interfaces.msg import ParameterType


def spin_until(node, pred, timeout):
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        if pred():
            return True
        rclpy.spin_once(node, timeout_sec=0.05)
    return pred()


def value(v):
    return {ParameterType.PARAMETER_NOT_SET: None,
            ParameterType.PARAMETER_BOOL: v.bool_value,
            ParameterType.PARAMETER_INTEGER: v.integer_value,
            ParameterType.PARAMETER_DOUBLE: v.double_value,
            ParameterType.PARAMETER_STRING: v.string_value,
            ParameterType.PARAMETER_BOOL_ARRAY: list(v.bool_array_value),
            ParameterType.PARAMETER_INTEGER_ARRAY: list(v.integer_array_value),
            ParameterType.PARAMETER_DOUBLE_ARRAY: list(v.double_array_value),
            ParameterType.PARAMETER_STRING_ARRAY: list(v.string_array_value)}.get(v.type, "?")


def call(node, fut, timeout, what):
    rclpy.spin_until_future_complete(node, fut, timeout_sec=timeout)
    if not fut.done() or fut.result() is None:
        raise TimeoutError(f"parameter service of {what} did not answer within {timeout} s")
    return fut.result()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--nodes", required=True)
    ap.add_argument("--timeout", type=float, default=30.0)
    a = ap.parse_args()
    wanted = [n for n in a.nodes.split(",") if n]
    rclpy.init()
    node = rclpy.create_node("composition_peer")
    out = {"ok": False}
    try:
        def split(fqn):
            ns, name = fqn.rsplit("/", 1)
            return name, (ns or "/")

        def all_there():
            have = set(node.get_node_names_and_namespaces())
            return all(split(n) in have for n in wanted)

        t0 = time.monotonic()
        if not spin_until(node, all_there, a.timeout):
            have = node.get_node_names_and_namespaces()
            out["missing"] = [n for n in wanted if split(n) not in have]
            return
        # Let every endpoint of those nodes be discovered too (publishers are created after the node).
        spin_until(node, lambda: False, 1.5)
        out["discovery_seconds"] = time.monotonic() - t0
        out["nodes"] = sorted(("/" if ns == "/" else ns + "/").replace("//", "/") + name
                              for name, ns in node.get_node_names_and_namespaces())
        out["topics"] = sorted([t, sorted(ty)] for t, ty in node.get_topic_names_and_types())
        per = {}
        for fqn in wanted:
            name, ns = split(fqn)
            info = {
                "publishers": sorted([t, sorted(ty)] for t, ty in
                                     node.get_publisher_names_and_types_by_node(name, ns)),
                "subscribers": sorted([t, sorted(ty)] for t, ty in
                                      node.get_subscriber_names_and_types_by_node(name, ns)),
            }
            client = AsyncParameterClient(node, fqn)
            if not client.wait_for_services(timeout_sec=a.timeout):
                out["no_services"] = fqn
                return
            names = sorted(call(node, client.list_parameters([], 0), a.timeout, fqn).result.names)
            # In chunks: a GetParameters reply of more than ~20 values does not reach rclpy from our runtime
            # (a fragmented reliable sample; later replies then stall behind it). See the composition report.
            vals = []
            for i in range(0, len(names), 8):
                vals += call(node, client.get_parameters(names[i:i + 8]), a.timeout, fqn).values
            info["parameters"] = {n: [v.type, value(v)] for n, v in zip(names, vals)}
            per[fqn] = info
        out["per_node"] = per
        out["ok"] = True
    except Exception as e:  # reported in the JSON, the test prints it
        out["error"] = f"{type(e).__name__}: {e}"
    finally:
        print(json.dumps(out))
        node.destroy_node()
        rclpy.shutdown()


if __name__ == "__main__":
    main()
