#!/usr/bin/env python3
"""Checks a bag written by recorder_node against what the test published.

  recorder_check.py full BAG_DIR EXPECTED.json
      reads the bag folder with the mcap reader + mcap-ros2-support (summary, every message of
      every channel decoded), a CRC-validating streaming pass and rosbags (metadata.yaml, decodes
      with the stored definitions), via bag_read_check.py; then compares per topic.
  recorder_check.py stream FILE.mcap EXPECTED.json
      streaming read of a file left by a killed recorder (no summary): every message of every
      complete chunk is compared.

EXPECTED.json: {"topics": {TOPIC: {"type": "pkg/msg/T", "messages": [plain msg, ...],
                 "match": "exact" | "prefix", "reliability": "...", "durability": "..."}},
                "absent": [TOPIC, ...]}
  exact:  the bag holds exactly these messages, in this order;
  prefix: the bag holds the first n of them, in order (n >= 1), e.g. after a SIGTERM mid-run;
  subset: at least one, each one published, in publishing order (best-effort topics).
Prints one JSON object: {"ok": bool, "problems": [...], "counts": {topic: n}, ...}.
"""
import json
import os
import sys

import yaml

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from bag_read_check import read_mcap, read_rosbags, read_stream  # noqa: E402


def by_topic(msgs):
    out = {}
    for m in msgs:
        out.setdefault(m["topic"], []).append(m["msg"])
    return out


def same(a, b):
    """Plain-value equality; floats exactly (both sides come from the same bytes)."""
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    if isinstance(a, bool) or isinstance(b, bool):
        return a == b
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return float(a) == float(b)
    return a == b


def compare(reader, got, expected, problems):
    for topic, spec in expected["topics"].items():
        want = spec["messages"]
        have = got.get(topic, [])
        if spec.get("match", "exact") == "exact":
            if len(have) != len(want):
                problems.append(f"{reader}: {topic}: {len(have)} messages, expected {len(want)}")
                continue
        elif spec["match"] == "subset":
            # best effort: what arrived is in order and was published
            j = 0
            for h in have:
                while j < len(want) and not same(h, want[j]):
                    j += 1
                if j == len(want):
                    problems.append(f"{reader}: {topic}: a message that was not published: {h}")
                    break
                j += 1
            if not have:
                problems.append(f"{reader}: {topic}: no messages")
            continue
        else:
            if not have or len(have) > len(want):
                problems.append(f"{reader}: {topic}: {len(have)} messages, expected 1..{len(want)}")
                continue
        for i, (h, w) in enumerate(zip(have, want)):
            if not same(h, w):
                problems.append(f"{reader}: {topic}: message {i} differs: {h} != {w}")
                break
    for topic in expected.get("absent", []):
        if topic in got:
            problems.append(f"{reader}: {topic} is in the bag but must not be")


def main():
    mode, path, exp_path = sys.argv[1], sys.argv[2], sys.argv[3]
    with open(exp_path, encoding="utf-8") as f:
        expected = json.load(f)
    problems = []
    res = {}
    if mode == "full":
        from pathlib import Path
        files = sorted(Path(path).glob("*.mcap"))
        if len(files) != 1:
            raise SystemExit(f"expected one .mcap in {path}, found {files}")
        m = read_mcap(files[0])
        s = read_stream(files[0])
        r = read_rosbags(path)
        if m["profile"] != "ros2":
            problems.append(f"profile {m['profile']!r}")
        if not m["has_summary"]:
            problems.append("no summary")
        if s["error"] is not None:
            problems.append(f"streaming read failed: {s['error']}")
        got_m = by_topic(m["messages"])
        compare("mcap", got_m, expected, problems)
        compare("stream", by_topic(s["messages"]), expected, problems)
        compare("rosbags", by_topic(r["messages"]), expected, problems)
        schemas = {x["id"]: x for x in m["schemas"]}
        channels = {c["topic"]: c for c in m["channels"]}
        conns = {c["topic"]: c for c in r["connections"]}
        for topic, spec in expected["topics"].items():
            c = channels.get(topic)
            if c is None:
                problems.append(f"mcap: no channel {topic}")
                continue
            sch = schemas[c["schema_id"]]
            if sch["name"] != spec["type"] or sch["encoding"] != "ros2msg":
                problems.append(f"{topic}: schema {sch['name']} / {sch['encoding']}")
            if c["message_encoding"] != "cdr":
                problems.append(f"{topic}: message encoding {c['message_encoding']}")
            qos = yaml.safe_load(c["metadata"].get("offered_qos_profiles", "[]")) or []
            if not qos:
                problems.append(f"{topic}: no offered_qos_profiles")
            for q in qos:
                for key in ("reliability", "durability"):
                    if key in spec and q[key] != spec[key]:
                        problems.append(f"{topic}: offered {key} {q[key]}, expected {spec[key]}")
            if not c["metadata"].get("topic_type_hash", "").startswith("RIHS01_"):
                problems.append(f"{topic}: topic_type_hash {c['metadata'].get('topic_type_hash')!r}")
            rc = conns.get(topic)
            if rc is None:
                problems.append(f"rosbags: no connection {topic}")
            elif rc["msgtype"] != spec["type"] or rc["msgcount"] != len(got_m.get(topic, [])):
                problems.append(f"rosbags: {topic}: {rc['msgtype']} x{rc['msgcount']}")
        if r["message_count"] != m["statistics"]["message_count"]:
            problems.append(f"metadata.yaml count {r['message_count']} != mcap "
                            f"{m['statistics']['message_count']}")
        for msg in m["messages"]:
            if msg["log_time"] <= 0 or msg["publish_time"] <= 0:
                problems.append(f"{msg['topic']}: zero time")
                break
        with open(os.path.join(path, "metadata.yaml"), encoding="utf-8") as f:
            meta = yaml.safe_load(f)["rosbag2_bagfile_information"]
        res["metadata_version"] = meta["version"]
        res["counts"] = {k: len(v) for k, v in got_m.items()}
        res["chunks"] = m["statistics"]["chunk_count"]
        res["channels"] = sorted(channels)
        lags = [(x["log_time"] - x["publish_time"]) / 1e6 for x in m["messages"]]
        res["log_minus_publish_ms"] = [min(lags, default=0.0), max(lags, default=0.0)]
    elif mode == "stream":
        s = read_stream(path)
        got = by_topic(s["messages"])
        compare("stream", got, expected, problems)
        res["counts"] = {k: len(v) for k, v in got.items()}
        res["stream_error"] = s["error"]
        res["records"] = s["records"]
    else:
        raise SystemExit(f"unknown mode {mode}")
    res["ok"] = not problems
    res["problems"] = problems[:50]
    json.dump(res, sys.stdout)


if __name__ == "__main__":
    main()
