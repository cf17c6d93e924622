#!/usr/bin/env python3
"""Checks that the rosbag2 bag of a run over a faulty link is valid, with independent readers.

  link_bag_check.py BAG_DIR

- mcap (seeking reader: summary + index) with mcap-ros2-support decoding every message;
- a CRC-validating streaming pass over the whole file (every record, chunk CRCs checked);
- rosbags opening the folder through metadata.yaml, its message count compared.

Prints one JSON object: per-topic counts from each reader, the summary's statistics, the first and last
/team/status states, and the desired-twist stamps' range (s). Exit 1 with the reason on any error.
"""

import json
import sys
from pathlib import Path

from mcap.reader import make_reader
from mcap.records import Message
from mcap.stream_reader import StreamReader
from mcap_ros2.decoder import DecoderFactory


def main(bag_dir):
    bag = Path(bag_dir)
    files = sorted(bag.glob("*.mcap"))
    if len(files) != 1:
        raise SystemExit(f"{bag}: expected one .mcap file, found {len(files)}")
    path = files[0]
    out = {"file": str(path)}
    per_topic = {}
    status = []
    twist_stamps = []
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        if summary is None:
            raise SystemExit(f"{path}: no summary section")
        out["summary_message_count"] = summary.statistics.message_count
        for _schema, channel, message, ros in reader.iter_decoded_messages():
            per_topic[channel.topic] = per_topic.get(channel.topic, 0) + 1
            if channel.topic == "/team/status":
                status.append(int(ros.state))
            elif channel.topic == "/object/desired_twist":
                twist_stamps.append(ros.header.stamp.sec + ros.header.stamp.nanosec * 1e-9)
    out["mcap_decoded"] = per_topic
    out["mcap_decoded_total"] = sum(per_topic.values())
    streamed = 0
    with open(path, "rb") as f:
        for rec in StreamReader(f, skip_magic=False, emit_chunks=False, validate_crcs=True).records:
            if isinstance(rec, Message):
                streamed += 1
    out["stream_messages"] = streamed
    from rosbags.rosbag2 import Reader

    with Reader(bag) as r:
        out["rosbags_message_count"] = r.message_count
        n = 0
        for _conn, _t, _raw in r.messages():
            n += 1
        out["rosbags_read"] = n
    out["team_status_states"] = status
    out["desired_twist_stamps"] = [min(twist_stamps), max(twist_stamps)] if twist_stamps else None
    ok = (
        out["mcap_decoded_total"] == out["summary_message_count"] == streamed
        == out["rosbags_message_count"] == out["rosbags_read"]
    )
    out["consistent"] = ok
    print(json.dumps(out))
    if not ok:
        raise SystemExit(f"{path}: message counts disagree: {out}")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        raise SystemExit(__doc__)
    main(sys.argv[1])
