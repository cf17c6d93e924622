"""rclpy (Fast DDS) bad-input injector for tests/tests/integration/faults.rs.

Joins a running team, waits until /clock runs (the team is past step 0), then for --seconds (wall) publishes
bad messages on the team's real topics at --rate Hz, each kind stamped at the latest /clock time (so that it
competes with the real message of that step) or, for the out-of-order kinds, at t = 0:

  /ARM/joint_states     NaN position, 6 positions for 7 names, an unknown joint name, a valid one stamped 0
  /ARM/wrench           NaN force
  /object/desired_twist inf linear x; a valid one stamped 0 (past step)
  /PLATFORM/ee_compensation NaN
  /ARM/joint_reference  NaN position; 3 positions
  /PLATFORM/cmd_vel     NaN linear x
  /ARM/ee_pose          NaN position

Optionally (--param-node /arm1/arm) it also sends refused parameter sets mid-run (wrong type, out of range,
no damping: unstable at Ts) with AsyncParameterClient, as `ros2 param set` does, and records the replies.

Meanwhile it keeps the latest /diagnostics status of every node and counts /rosout records that mention
dropped inputs. Prints one JSON object: {"sent": {...}, "diagnostics": {node: {key: value}},
"rosout_drop_reports": {node: n}, "param_replies": [...], "clock_s": t}.
"""
import argparse
import json
import math
import time

import rclpy
from rclpy.qos import QoSProfile, ReliabilityPolicy, DurabilityPolicy, HistoryPolicy


def reliable(depth=10):
    return QoSProfile(depth=depth, reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.VOLATILE, history=HistoryPolicy.KEEP_LAST)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--arm", default="arm1")
    ap.add_argument("--platform", default="platform1")
    ap.add_argument("--joints", required=True, help="comma-separated joint names of the arm")
    ap.add_argument("--seconds", type=float, default=3.0)
    ap.add_argument("--rate", type=float, default=20.0)
    ap.add_argument("--timeout", type=float, default=60.0)
    ap.add_argument("--param-node", default="")
    a = ap.parse_args()
    from builtin_interfaces.msg import Time
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import PoseStamped, TwistStamped, WrenchStamped
    from rcl_interfaces.msg import Log, Parameter, ParameterType, ParameterValue
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import JointState
    from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

    joints = a.joints.split(",")
    rclpy.init()
    node = rclpy.create_node("faults_injector")
    latest = {"clock": None}
    diags = {}
    rosout = {}

    def on_clock(m):
        latest["clock"] = m.clock

    def on_diag(m):
        for s in m.status:
            diags[s.name] = {kv.key: kv.value for kv in s.values}
            diags[s.name]["_message"] = s.message
            diags[s.name]["_level"] = int.from_bytes(s.level, "little") if isinstance(s.level, bytes) else int(s.level)

    def on_log(m):
        if "dropped" in m.msg:
            rosout[m.name] = rosout.get(m.name, 0) + 1

    node.create_subscription(Clock, "/clock", on_clock, reliable())
    node.create_subscription(DiagnosticArray, "/diagnostics", on_diag, reliable(50))
    rosout_qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                            durability=DurabilityPolicy.VOLATILE, history=HistoryPolicy.KEEP_LAST)
    node.create_subscription(Log, "/rosout", on_log, rosout_qos)
    arm, plat = a.arm, a.platform
    pubs = {
        "js": node.create_publisher(JointState, f"/{arm}/joint_states", reliable()),
        "wr": node.create_publisher(WrenchStamped, f"/{arm}/wrench", reliable()),
        "tw": node.create_publisher(TwistStamped, "/object/desired_twist", reliable()),
        "comp": node.create_publisher(TwistStamped, f"/{plat}/ee_compensation", reliable()),
        "ref": node.create_publisher(JointTrajectory, f"/{arm}/joint_reference", reliable()),
        "cmd": node.create_publisher(TwistStamped, f"/{plat}/cmd_vel", reliable()),
        "pose": node.create_publisher(PoseStamped, f"/{arm}/ee_pose", reliable()),
    }
    sent = {}

    def count(k):
        sent[k] = sent.get(k, 0) + 1

    t0 = time.monotonic()
    # the team is running once /clock has moved past 50 ms and every topic has its real reader matched
    while time.monotonic() - t0 < a.timeout:
        rclpy.spin_once(node, timeout_sec=0.05)
        c = latest["clock"]
        if c is not None and c.sec * 1e9 + c.nanosec > 5e7 and all(
                p.get_subscription_count() > 0 for p in pubs.values()):
            break
    else:
        print(json.dumps({"ok": False, "error": "the team's /clock never ran", "sent": sent}))
        return

    param_replies = []
    param_futures = []
    client = None
    if a.param_node:
        from rclpy.parameter_client import AsyncParameterClient
        client = AsyncParameterClient(node, a.param_node)
        client.wait_for_services(timeout_sec=10.0)

    def pset(name, value):
        p = Parameter()
        p.name = name
        p.value = value
        param_futures.append((name, client.set_parameters([p])))

    zero = Time(sec=0, nanosec=0)
    period = 1.0 / a.rate
    t_start = time.monotonic()
    n = 0
    next_t = t_start
    while time.monotonic() - t_start < a.seconds:
        rclpy.spin_once(node, timeout_sec=max(0.0, next_t - time.monotonic()))
        if time.monotonic() < next_t:
            continue
        next_t += period
        n += 1
        stamp = latest["clock"]
        # joint states
        m = JointState()
        m.header.stamp = stamp
        m.name = list(joints)
        m.position = [0.1] * len(joints)
        m.position[2] = math.nan
        m.velocity = [0.0] * len(joints)
        pubs["js"].publish(m); count("joint_states non-finite")
        m = JointState(); m.header.stamp = stamp; m.name = list(joints); m.position = [0.1] * (len(joints) - 1)
        pubs["js"].publish(m); count("joint_states wrong length")
        m = JointState(); m.header.stamp = stamp; m.name = list(joints[:-1]) + ["no_such_joint"]
        m.position = [0.1] * len(joints)
        pubs["js"].publish(m); count("joint_states unknown joint names")
        m = JointState(); m.header.stamp = zero; m.name = list(joints); m.position = [0.1] * len(joints)
        pubs["js"].publish(m); count("joint_states past step")
        # wrench
        w = WrenchStamped(); w.header.stamp = stamp; w.wrench.force.x = math.nan
        pubs["wr"].publish(w); count("wrench non-finite")
        # desired twist
        t = TwistStamped(); t.header.stamp = stamp; t.twist.linear.x = math.inf
        pubs["tw"].publish(t); count("desired_twist non-finite")
        t = TwistStamped(); t.header.stamp = zero; t.twist.linear.x = 0.5
        pubs["tw"].publish(t); count("desired_twist past step")
        # compensation
        t = TwistStamped(); t.header.stamp = stamp; t.twist.angular.z = math.nan
        pubs["comp"].publish(t); count("ee_compensation non-finite")
        # joint reference
        r = JointTrajectory(); r.header.stamp = stamp; r.joint_names = list(joints)
        pt = JointTrajectoryPoint(); pt.positions = [0.0] * len(joints); pt.positions[0] = math.nan
        r.points = [pt]
        pubs["ref"].publish(r); count("joint_reference non-finite")
        r = JointTrajectory(); r.header.stamp = stamp; r.joint_names = list(joints)
        pt = JointTrajectoryPoint(); pt.positions = [0.0, 0.0, 0.0]
        r.points = [pt]
        pubs["ref"].publish(r); count("joint_reference wrong length")
        # cmd_vel
        t = TwistStamped(); t.header.stamp = stamp; t.twist.linear.x = math.nan
        pubs["cmd"].publish(t); count("cmd_vel non-finite")
        # ee pose
        p = PoseStamped(); p.header.stamp = stamp; p.header.frame_id = plat; p.pose.position.y = math.nan
        pubs["pose"].publish(p); count("ee_pose non-finite")
        if client is not None and n == 2:
            v = ParameterValue(type=ParameterType.PARAMETER_STRING, string_value="stiff")
            pset("impedance.stiffness", v)
            v = ParameterValue(type=ParameterType.PARAMETER_DOUBLE_ARRAY, double_array_value=[-5.0] * 6)
            pset("impedance.stiffness", v)
            # no damping about z: the discrete impedance is not asymptotically stable at Ts (spectral radius 1)
            v = ParameterValue(type=ParameterType.PARAMETER_DOUBLE_ARRAY, double_array_value=[200.0, 200.0, 200.0, 10.0, 10.0, 0.0])
            pset("impedance.damping", v)
            v = ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=1e6)
            pset("ik.gain", v)
    # let the last diagnostics (1 Hz) and parameter replies arrive
    t_end = time.monotonic() + 2.5
    while time.monotonic() < t_end:
        rclpy.spin_once(node, timeout_sec=0.05)
    for name, f in param_futures:
        if f.done():
            res = f.result().results[0]
            param_replies.append({"name": name, "successful": res.successful, "reason": res.reason})
        else:
            param_replies.append({"name": name, "successful": None, "reason": "no reply"})
    c = latest["clock"]
    print(json.dumps({
        "ok": True,
        "sent": sent,
        "rounds": n,
        "diagnostics": diags,
        "rosout_drop_reports": rosout,
        "param_replies": param_replies,
        "clock_s": c.sec + c.nanosec * 1e-9 if c else None,
    }))
    node.destroy_node()
    rclpy.shutdown()


if __name__ == "__main__":
    main()
