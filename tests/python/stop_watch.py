"""rclpy (Fast DDS) peer that provokes a fault in a running team and times the stop from outside, by topics.

  stop_watch.py --pid PID | --pid-file FILE --signal KILL|STOP [--stop-for 0.2] --platforms platform1 [--after 2.0]
                [--timeout 60]

With --pid-file the peer can start before the team (so that it discovers the nodes while the machine is
quiet: started after a realtime team, a peer at normal priority beside SCHED_FIFO nodes on 2 cores was seen to
hear no cmd_vel for 20-30 s); the victims' PIDs (one or more, whitespace-separated: a double fault signals
them all at once) are read from FILE when the signal is due.

Waits until every platform's /PLATFORM/cmd_vel has been heard above `--min-speed` (|v| + |w|, default: non-zero)
for `--after` seconds (the team runs;
coop_msgs/TeamStatus has no Python type here, so the status is judged by the test from the nodes' logs and
summaries), then sends the signal to PID itself (KILL; or STOP, then CONT after `--stop-for` s), and watches
every cmd_vel for `--watch` s more. Prints one JSON object:
  times (s) are from when the signal was sent, on this process's monotonic clock;
  stop_for_s, stopped_for_s: a SIGSTOP's asked and measured length (from the signal to the SIGCONT);
  signal_stamp_s: the latest stamp of a cmd_vel heard before the signal (the team's time at the signal, s);
  platforms[p]: the last cmd_vel heard before the signal (|v| m/s, |w| rad/s), zero_after_s: the time of the
    first message from which on every cmd_vel of p was exactly zero (null: it never was), last_nonzero_after_s,
    messages_after: how many were heard after the signal.
"""
import argparse
import json
import os
import signal
import threading
import time

import rclpy
from rclpy.qos import QoSProfile, ReliabilityPolicy, DurabilityPolicy, HistoryPolicy


def main():
    ap = argparse.ArgumentParser()
    victim = ap.add_mutually_exclusive_group(required=True)
    victim.add_argument("--pid", type=int)
    victim.add_argument("--pid-file")
    ap.add_argument("--signal", choices=["KILL", "STOP"], required=True)
    ap.add_argument("--stop-for", type=float, default=0.2)
    ap.add_argument("--platforms", required=True)
    ap.add_argument("--after", type=float, default=2.0)
    # moving: every platform's |v| + |w| above this (the fault at cruising speed, not during the start)
    ap.add_argument("--min-speed", type=float, default=0.0)
    ap.add_argument("--timeout", type=float, default=60.0)
    ap.add_argument("--watch", type=float, default=5.0)
    # SCHED_FIFO priority of this peer and of every thread it starts (Fast DDS's among them), 0: none. A
    # base driver under ros2_control hears cmd_vel in a realtime thread; a peer at normal priority beside
    # the team's SCHED_FIFO threads and a loaded machine times its own scheduling delay instead of the stop.
    ap.add_argument("--fifo", type=int, default=0)
    a = ap.parse_args()
    if a.fifo:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(a.fifo))
    from geometry_msgs.msg import TwistStamped

    rclpy.init()
    node = rclpy.create_node("stop_watch")
    rel = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.VOLATILE, history=HistoryPolicy.KEEP_LAST)
    platforms = a.platforms.split(",")
    cmds = {p: [] for p in platforms}  # (t, |v|, |w|, stamp s)

    def on_cmd(p):
        def cb(m):
            v = (m.twist.linear.x ** 2 + m.twist.linear.y ** 2) ** 0.5
            stamp = m.header.stamp.sec + m.header.stamp.nanosec * 1e-9
            cmds[p].append((time.monotonic(), v, abs(m.twist.angular.z), stamp))
        return cb

    for p in platforms:
        node.create_subscription(TwistStamped, f"/{p}/cmd_vel", on_cmd(p), rel)

    t0 = time.monotonic()
    moving_since = None
    while time.monotonic() - t0 < a.timeout:
        rclpy.spin_once(node, timeout_sec=0.01)
        now = time.monotonic()
        moving = all(c and c[-1][1] + c[-1][2] > a.min_speed for c in cmds.values())
        if not moving:
            moving_since = None
        elif moving_since is None:
            moving_since = now
        elif now - moving_since >= a.after:
            break
    else:
        print(json.dumps({"ok": False, "why": "the team never ran with every platform moving",
                          "heard": {p: len(c) for p, c in cmds.items()}}))
        return
    pids = None if a.pid is None else [a.pid]
    while pids is None:
        try:
            pids = [int(p) for p in open(a.pid_file).read().split()] or None
        except (OSError, ValueError):
            if time.monotonic() - t0 > a.timeout:
                print(json.dumps({"ok": False, "why": f"no PID in {a.pid_file}"}))
                return
            rclpy.spin_once(node, timeout_sec=0.01)
    before = {p: cmds[p][-1] for p in platforms}
    n_before = {p: len(cmds[p]) for p in platforms}
    ts = time.monotonic()
    if a.signal == "KILL":
        for pid in pids:
            os.kill(pid, signal.SIGKILL)
    else:
        # the SIGCONT from a thread of its own, on time whatever the main loop's callbacks take; the stall
        # made is measured and reported (stopped_for_s)
        cont = {}

        def resume():
            time.sleep(max(0.0, ts + a.stop_for - time.monotonic()))
            for pid in pids:
                os.kill(pid, signal.SIGCONT)
            cont["t"] = time.monotonic()

        resumer = threading.Thread(target=resume)
        for pid in pids:
            os.kill(pid, signal.SIGSTOP)
        resumer.start()
    while time.monotonic() - ts < a.watch:
        rclpy.spin_once(node, timeout_sec=0.005)
    if a.signal == "STOP":
        resumer.join()
    out = {"ok": True, "signal": a.signal, "stop_for_s": a.stop_for if a.signal == "STOP" else None,
           "stopped_for_s": cont["t"] - ts if a.signal == "STOP" else None,
           "signal_stamp_s": max(before[p][3] for p in platforms), "platforms": {}}
    for p in platforms:
        after = cmds[p][n_before[p]:]
        zero_from = None
        for i, (t, v, w, _) in enumerate(after):
            if v == 0.0 and w == 0.0:
                if zero_from is None:
                    zero_from = i
            else:
                zero_from = None
        nonzero = [t for (t, v, w, _) in after if v != 0.0 or w != 0.0]
        out["platforms"][p] = {
            "before": {"v": before[p][1], "w": before[p][2]},
            "messages_after": len(after),
            "zero_after_s": after[zero_from][0] - ts if zero_from is not None else None,
            "last_nonzero_after_s": nonzero[-1] - ts if nonzero else None,
            "last": {"v": after[-1][1], "w": after[-1][2]} if after else None,
        }
    print(json.dumps(out))
    node.destroy_node()
    rclpy.shutdown()


if __name__ == "__main__":
    main()
