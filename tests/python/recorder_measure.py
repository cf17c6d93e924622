#!/usr/bin/env python3
"""Measures recorder_node against the team_stream load generator (not a test: numbers).

  recorder_measure.py --bin-dir TARGET/release [--arms 4] [--rate 1000] [--duration 10]
                      [--pad 0] [--domain 229] [--out DIR]

Starts recorder_node (regex /arm[0-9]+/.*), waits until it has subscribed to every stream
topic, runs the team_stream example, samples the recorder's CPU time from /proc, stops the
recorder with SIGINT and reads its final report. Prints one JSON object: published and
recorded messages, recorder messages/s and MB/s (CDR payload bytes), recorder CPU share of one
core while streaming, bag size on disk.
"""
import argparse
import json
import os
import re
import signal
import subprocess
import sys
import time

TICK = os.sysconf("SC_CLK_TCK")


def cpu_seconds(pid):
    with open(f"/proc/{pid}/stat") as f:
        parts = f.read().rsplit(")", 1)[1].split()
    return (int(parts[11]) + int(parts[12])) / TICK


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin-dir", required=True)
    ap.add_argument("--arms", type=int, default=4)
    ap.add_argument("--rate", type=float, default=1000.0)
    ap.add_argument("--duration", type=float, default=10.0)
    ap.add_argument("--pad", type=int, default=0)
    ap.add_argument("--domain", type=int, default=229)
    ap.add_argument("--out", default="/tmp/coop_recorder_measure")
    ap.add_argument("--compression", default="zstd")
    ap.add_argument("--reliability", default="auto")
    a = ap.parse_args()
    env = dict(os.environ, ROS_DOMAIN_ID=str(a.domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    env.pop("ROS_LOCALHOST_ONLY", None)
    bag = os.path.join(a.out, f"bag_{a.arms}x{int(a.rate)}_{a.pad}_{os.getpid()}")
    os.makedirs(a.out, exist_ok=True)
    log_path = bag + ".log"
    log = open(log_path, "w")
    rec = subprocess.Popen(
        [os.path.join(a.bin_dir, "recorder_node"), "--ros-args", "-p", f"output:={bag}",
         "-p", "regex:=/arm[0-9]+/.*", "-p", f"compression:={a.compression}",
         "-p", f"reliability:={a.reliability}"],
        env=env, stdout=log, stderr=log)
    gen = None
    try:
        gen = subprocess.Popen(
            [os.path.join(a.bin_dir, "examples", "team_stream"), "--arms", str(a.arms),
             "--rate", str(a.rate), "--duration", str(a.duration), "--pad", str(a.pad),
             "--wait-subscribers", "6"],
            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        # wait for every subscription (the generator waits 6 s before publishing)
        want = 3 * a.arms
        t0 = time.monotonic()
        while time.monotonic() - t0 < 30:
            with open(log_path) as f:
                if f.read().count("subscribed to") >= want:
                    break
            time.sleep(0.1)
        else:
            raise SystemExit("recorder did not subscribe to every topic:\n" + open(log_path).read())
        # CPU is sampled over the generator's whole run; the busiest window of `duration`
        # seconds is the streaming share
        c0, w0 = cpu_seconds(rec.pid), time.monotonic()
        samples = []
        while gen.poll() is None:
            time.sleep(0.5)
            samples.append((time.monotonic(), cpu_seconds(rec.pid)))
        out, err = gen.communicate(timeout=30)
        lines = out.strip().splitlines()
        if gen.returncode != 0 or not lines:
            raise SystemExit(f"team_stream failed ({gen.returncode}): {err}")
        stream = json.loads(lines[-1])
        time.sleep(1.5)
        c1, w1 = cpu_seconds(rec.pid), time.monotonic()
        rec.send_signal(signal.SIGINT)
        code = rec.wait(timeout=60)
    finally:
        for p in (gen, rec):
            if p is not None and p.poll() is None:
                p.kill()
                p.wait()
    log.close()
    text = open(log_path).read()
    m = re.search(r"recorded (\d+) messages on (\d+) topics", text)
    recorded = int(m.group(1)) if m else None
    size = sum(os.path.getsize(os.path.join(bag, f)) for f in os.listdir(bag))
    # CPU share while the stream ran: the busiest contiguous span of `duration` seconds
    span = a.duration
    best = 0.0
    for i, (ti, ci) in enumerate(samples):
        for tj, cj in samples[i + 1:]:
            if tj - ti >= span * 0.9:
                best = max(best, (cj - ci) / (tj - ti))
                break
    payload = stream["bytes"]
    rec_bytes = sum(int(b) for b in re.findall(r"received, (\d+) bytes", text))
    res = {
        "arms": a.arms, "rate_hz": a.rate, "duration_s": a.duration, "pad": a.pad,
        "compression": a.compression, "reliability": a.reliability,
        "missed": sum(int(x) for x in re.findall(r"(\d+) missed", text)),
        "published": stream["messages"], "recorded": recorded, "lost": (
            None if recorded is None else stream["messages"] - recorded),
        "publisher_elapsed_s": stream["elapsed"], "publisher_late_steps": stream["late_steps"], "publisher_refused": stream["refused"],
        "published_msgs_per_s": stream["messages"] / stream["elapsed"],
        "recorded_msgs_per_s": recorded / stream["elapsed"] if recorded else None,
        "recorded_MB_per_s": rec_bytes / stream["elapsed"] / 1e6,
        "mean_msg_bytes": payload / max(stream["messages"], 1),
        "recorder_cpu_share_streaming": best,
        "recorder_cpu_share_whole_run": (c1 - c0) / (w1 - w0),
        "bag_bytes_on_disk": size, "exit_code": code,
        "max_backlog": int(re.search(r"max writer backlog (\d+)", text).group(1)) if m else None,
    }
    json.dump(res, sys.stdout)
    print()


if __name__ == "__main__":
    main()
