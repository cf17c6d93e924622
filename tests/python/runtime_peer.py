"""rclpy (Fast DDS) peer for the coop_runtime interop tests.

Each subcommand does one bounded thing against a running coop_demo_node and prints one
JSON object on stdout (the Rust test parses it). Every wait has a deadline; on expiry the
script still prints what it saw, with "ok": false.

  graph   --node NS/NAME                         node graph as rclpy sees it
  sub     --topic T --count N                    WrenchStamped messages, all fields
  echo    --input T --output T [--extra T]       publish String, wait for the echo(es)
  params  --node /ns/name                        the calls `ros2 param` makes
  log     --node-logger NAME                     /rosout records of a logger
  clock   --topic T --count N                    publish /clock, get sim-stamped wrenches
"""
import argparse
import json
import sys
import time

import rclpy
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy, DurabilityPolicy, HistoryPolicy


def spin_until(node, pred, timeout):
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        if pred():
            return True
        rclpy.spin_once(node, timeout_sec=0.05)
    return pred()


def reliable(depth=10):
    return QoSProfile(depth=depth, reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.VOLATILE, history=HistoryPolicy.KEEP_LAST)


def cmd_graph(node, a):
    ns, name = a.node.rsplit("/", 1)
    ns = ns or "/"
    t0 = time.monotonic()
    ok = spin_until(node, lambda: (name, ns) in node.get_node_names_and_namespaces(), a.timeout)
    res = {"ok": ok, "seconds": time.monotonic() - t0,
           "nodes": [list(x) for x in node.get_node_names_and_namespaces()],
           "topics": [[t, ty] for t, ty in node.get_topic_names_and_types()]}
    if ok:  # what `ros2 node info` shows
        res["publishers"] = [[t, ty] for t, ty in node.get_publisher_names_and_types_by_node(name, ns)]
        res["subscribers"] = [[t, ty] for t, ty in node.get_subscriber_names_and_types_by_node(name, ns)]
        res["services"] = [[t, ty] for t, ty in node.get_service_names_and_types_by_node(name, ns)]
    return res


def cmd_sub(node, a):
    from geometry_msgs.msg import WrenchStamped
    got = []
    node.create_subscription(WrenchStamped, a.topic, got.append, reliable())
    t0 = time.monotonic()
    ok = spin_until(node, lambda: len(got) >= a.count, a.timeout)
    first = None
    out = []
    for m in got:
        out.append({"sec": m.header.stamp.sec, "nanosec": m.header.stamp.nanosec,
                    "frame_id": m.header.frame_id,
                    "force": [m.wrench.force.x, m.wrench.force.y, m.wrench.force.z],
                    "torque": [m.wrench.torque.x, m.wrench.torque.y, m.wrench.torque.z]})
    if got:
        first = out[0]
    return {"ok": ok, "seconds": time.monotonic() - t0, "count": len(got), "first": first,
            "messages": out, "wall_now": time.time()}


def cmd_echo(node, a):
    from std_msgs.msg import String
    pub = node.create_publisher(String, a.input, reliable())
    heard = {}
    for t in [a.output] + ([a.extra] if a.extra else []):
        heard[t] = []
        node.create_subscription(String, t, lambda m, t=t: heard[t].append(m.data), reliable())
    t0 = time.monotonic()
    sent = 0
    done = lambda: all(heard[t] for t in heard)
    while time.monotonic() - t0 < a.timeout and not done():
        msg = String()
        msg.data = f"{a.text} {sent}"
        pub.publish(msg)
        sent += 1
        spin_until(node, done, 0.2)
    return {"ok": done(), "seconds": time.monotonic() - t0, "sent": sent, "heard": heard}


def cmd_params(node, a):
    from rclpy.parameter import Parameter
    from rclpy.parameter_client import AsyncParameterClient
    from rcl_interfaces.msg import ParameterType

    from rcl_interfaces.msg import ParameterEvent
    events = []
    node.create_subscription(ParameterEvent, "/parameter_events", events.append, reliable(1000))
    client = AsyncParameterClient(node, a.node)
    t0 = time.monotonic()
    ready = client.wait_for_services(timeout_sec=a.timeout)
    out = {"ok": False, "services_ready": ready, "discovery_seconds": time.monotonic() - t0}
    if not ready:
        return out

    def call(fut):
        rclpy.spin_until_future_complete(node, fut, timeout_sec=a.timeout)
        if not fut.done():
            raise TimeoutError("service call timed out")
        return fut.result()

    def value(v):
        t = v.type
        return {ParameterType.PARAMETER_NOT_SET: None,
                ParameterType.PARAMETER_BOOL: v.bool_value,
                ParameterType.PARAMETER_INTEGER: v.integer_value,
                ParameterType.PARAMETER_DOUBLE: v.double_value,
                ParameterType.PARAMETER_STRING: v.string_value,
                ParameterType.PARAMETER_BOOL_ARRAY: list(v.bool_array_value),
                ParameterType.PARAMETER_INTEGER_ARRAY: list(v.integer_array_value),
                ParameterType.PARAMETER_DOUBLE_ARRAY: list(v.double_array_value),
                ParameterType.PARAMETER_STRING_ARRAY: list(v.string_array_value)}.get(t, "?")

    def set_one(name, val, typ=None):
        p = Parameter(name, typ, val) if typ is not None else Parameter(name, value=val)
        r = call(client.set_parameters([p])).results
        return [{"successful": x.successful, "reason": x.reason} for x in r]

    lst = call(client.list_parameters([], 0)).result
    out["list"] = {"names": list(lst.names), "prefixes": list(lst.prefixes)}
    names = ["stiffness", "rate_hz", "enabled", "frame_id", "robot_name", "gains", "ids",
             "joint_names", "flags", "use_sim_time", "no_such_param"]
    got = call(client.get_parameters(names)).values
    out["get"] = {n: value(v) for n, v in zip(names, got)}
    out["types"] = list(call(client.get_parameter_types(names)).types)
    descs = call(client.describe_parameters(["stiffness", "rate_hz", "robot_name"])).descriptors
    out["describe"] = [{
        "name": d.name, "type": d.type, "description": d.description,
        "additional_constraints": d.additional_constraints, "read_only": d.read_only,
        "floating_point_range": [[r.from_value, r.to_value, r.step] for r in d.floating_point_range],
        "integer_range": [[r.from_value, r.to_value, r.step] for r in d.integer_range],
    } for d in descs]
    out["set"] = {
        "stiffness_ok": set_one("stiffness", 350.0),
        "stiffness_out_of_range": set_one("stiffness", 20000.0),
        "stiffness_unstable": set_one("stiffness", 9000.0),
        "stiffness_wrong_type": set_one("stiffness", "stiff"),
        "robot_name_read_only": set_one("robot_name", "other"),
        "undeclared": set_one("no_such_param", 1),
        "gains_ok": set_one("gains", [4.0, 5.0]),
    }
    r = call(client.set_parameters_atomically([Parameter("damping", value=30.0),
                                               Parameter("stiffness", value=-1.0)])).result
    out["atomic_bad"] = {"successful": r.successful, "reason": r.reason}
    after = call(client.get_parameters(["stiffness", "damping", "robot_name", "gains"])).values
    out["after"] = {n: value(v) for n, v in zip(["stiffness", "damping", "robot_name", "gains"], after)}
    spin_until(node, lambda: len([e for e in events if e.node == a.node]) >= 2, 5.0)
    out["events"] = [{"node": e.node,
                      "changed": [[p.name, value(p.value)] for p in e.changed_parameters],
                      "new": [p.name for p in e.new_parameters],
                      "deleted": [p.name for p in e.deleted_parameters]}
                     for e in events if e.node == a.node]
    out["ok"] = True
    return out


def cmd_clock(node, a):
    """Publishes /clock from 1000 s on and collects wrenches stamped with it."""
    from geometry_msgs.msg import WrenchStamped
    from rosgraph_msgs.msg import Clock
    pub = node.create_publisher(Clock, "/clock", QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT))
    got = []
    node.create_subscription(WrenchStamped, a.topic, got.append, reliable())
    sim = 1000.0
    t0 = time.monotonic()
    sim_stamped = lambda: [m for m in got if m.header.stamp.sec >= 1000]
    while time.monotonic() - t0 < a.timeout and len(sim_stamped()) < a.count:
        c = Clock()
        c.clock.sec = int(sim)
        c.clock.nanosec = int(round((sim - int(sim)) * 1e9))
        pub.publish(c)
        sim += 0.01
        spin_until(node, lambda: False, 0.01)
    ms = sim_stamped()
    return {"ok": len(ms) >= a.count, "seconds": time.monotonic() - t0, "last_sim": sim,
            "stamps": [m.header.stamp.sec + m.header.stamp.nanosec * 1e-9 for m in ms],
            "wall_stamped": len(got) - len(ms)}


def cmd_log(node, a):
    from rcl_interfaces.msg import Log
    qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
    got = []
    node.create_subscription(Log, "/rosout", got.append, qos)
    mine = lambda: [m for m in got if m.name == a.node_logger]
    t0 = time.monotonic()
    ok = spin_until(node, lambda: len(mine()) >= a.count, a.timeout)
    return {"ok": ok, "seconds": time.monotonic() - t0,
            "records": [{"level": m.level, "name": m.name, "msg": m.msg, "file": m.file,
                         "line": m.line} for m in mine()]}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("cmd")
    ap.add_argument("--node", default="/demo")
    ap.add_argument("--topic", default="/wrench")
    ap.add_argument("--count", type=int, default=3)
    ap.add_argument("--input", default="/input")
    ap.add_argument("--output", default="/output")
    ap.add_argument("--extra", default=None)
    ap.add_argument("--text", default="hello")
    ap.add_argument("--node-logger", default="demo")
    ap.add_argument("--timeout", type=float, default=20.0)
    a = ap.parse_args()
    rclpy.init()
    node = Node("runtime_peer")
    try:
        res = {"graph": cmd_graph, "sub": cmd_sub, "echo": cmd_echo, "params": cmd_params,
               "log": cmd_log, "clock": cmd_clock}[a.cmd](node, a)
    except Exception as e:  # reported to the Rust test, which fails with it
        res = {"ok": False, "error": f"{type(e).__name__}: {e}"}
    print(json.dumps(res), flush=True)
    node.destroy_node()
    rclpy.shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
