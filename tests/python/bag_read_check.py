#!/usr/bin/env python3
"""Reads a rosbag2 bag written by coop_msgs::bag with two independent readers.

  bag_read_check.py full BAG_DIR
      mcap (seeking reader, summary + index) with mcap-ros2-support decoding every message of
      every channel, a CRC-validating streaming pass, and rosbags (opens the bag folder, reads
      metadata.yaml, decodes with the definitions stored in the bag).
  bag_read_check.py stream FILE.mcap
      streaming (non-summary) read of a possibly truncated file: every message of every complete
      chunk, then the error that ended the stream (null if the file was complete).

Prints one JSON object on stdout; messages are plain JSON (see msgs_cdr_check.py).
"""

import json
import os
import sys
from pathlib import Path

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from mcap.reader import make_reader  # noqa: E402
from mcap.records import Channel, Message, Schema  # noqa: E402
from mcap.stream_reader import StreamReader  # noqa: E402
from mcap_ros2.decoder import DecoderFactory  # noqa: E402
from msgs_cdr_check import plain_mcap, plain_rosbags  # noqa: E402


def read_mcap(path):
    out = {}
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        header = reader.get_header()
        out["profile"] = header.profile
        out["library"] = header.library
        summary = reader.get_summary()
        out["has_summary"] = summary is not None
        out["schemas"] = [
            {"id": s.id, "name": s.name, "encoding": s.encoding, "data": s.data.decode()}
            for s in summary.schemas.values()
        ]
        out["channels"] = [
            {
                "id": c.id,
                "topic": c.topic,
                "message_encoding": c.message_encoding,
                "schema_id": c.schema_id,
                "metadata": dict(c.metadata),
            }
            for c in summary.channels.values()
        ]
        st = summary.statistics
        out["statistics"] = {
            "message_count": st.message_count,
            "schema_count": st.schema_count,
            "channel_count": st.channel_count,
            "chunk_count": st.chunk_count,
            "message_start_time": st.message_start_time,
            "message_end_time": st.message_end_time,
            "channel_message_counts": {str(k): v for k, v in st.channel_message_counts.items()},
        }
        out["chunks"] = [
            {
                "compression": ci.compression,
                "message_index_channels": len(ci.message_index_offsets),
                "message_start_time": ci.message_start_time,
                "message_end_time": ci.message_end_time,
            }
            for ci in summary.chunk_indexes
        ]
        out["metadata_records"] = [
            {"name": m.name, "metadata": dict(m.metadata)} for m in reader.iter_metadata()
        ]
        msgs = []
        for schema, channel, message, decoded in reader.iter_decoded_messages(
            log_time_order=False
        ):
            msgs.append(
                {
                    "topic": channel.topic,
                    "schema": schema.name,
                    "sequence": message.sequence,
                    "log_time": message.log_time,
                    "publish_time": message.publish_time,
                    "msg": plain_mcap(decoded),
                }
            )
        out["messages"] = msgs
    return out


def read_stream(path):
    """Streaming read that tolerates a truncated tail."""
    schemas, channels, decoders, msgs = {}, {}, {}, []
    factory = DecoderFactory()
    error = None
    records = 0
    try:
        with open(path, "rb") as f:
            for rec in StreamReader(f, validate_crcs=True).records:
                records += 1
                if isinstance(rec, Schema):
                    schemas[rec.id] = rec
                elif isinstance(rec, Channel):
                    channels[rec.id] = rec
                elif isinstance(rec, Message):
                    ch = channels[rec.channel_id]
                    if rec.channel_id not in decoders:
                        decoders[rec.channel_id] = factory.decoder_for(
                            ch.message_encoding, schemas[ch.schema_id]
                        )
                    msgs.append(
                        {
                            "topic": ch.topic,
                            "sequence": rec.sequence,
                            "log_time": rec.log_time,
                            "publish_time": rec.publish_time,
                            "msg": plain_mcap(decoders[rec.channel_id](rec.data)),
                        }
                    )
    except Exception as exc:  # the truncated tail: report, keep what was read
        error = f"{type(exc).__name__}: {exc}"
    return {"messages": msgs, "error": error, "records": records}


def read_rosbags(bag_dir):
    from rosbags.highlevel import AnyReader
    from rosbags.rosbag2 import Reader

    out = {}
    with Reader(Path(bag_dir)) as r:
        out["duration"] = r.duration
        out["start_time"] = r.start_time
        out["end_time"] = r.end_time
        out["message_count"] = r.message_count
        out["ros_distro"] = r.metadata.get("ros_distro") if hasattr(r, "metadata") else None
        out["connections"] = [
            {
                "topic": c.topic,
                "msgtype": c.msgtype,
                "msgcount": c.msgcount,
                "digest": c.digest,
                "msgdef": c.msgdef.data if hasattr(c.msgdef, "data") else c.msgdef,
                "serialization_format": c.ext.serialization_format,
                "offered_qos_profiles": [
                    {
                        "history": q.history.name.lower(),
                        "depth": q.depth,
                        "reliability": q.reliability.name.lower(),
                        "durability": q.durability.name.lower(),
                        "liveliness": q.liveliness.name.lower(),
                        "deadline": [q.deadline.sec, q.deadline.nsec],
                    }
                    for q in c.ext.offered_qos_profiles
                ],
            }
            for c in r.connections
        ]
    msgs = []
    with AnyReader([Path(bag_dir)]) as ar:
        store = ar.typestore
        for conn, timestamp, raw in ar.messages():
            msg = ar.deserialize(raw, conn.msgtype)
            msgs.append(
                {
                    "topic": conn.topic,
                    "log_time": timestamp,
                    "msg": plain_rosbags(msg, store),
                }
            )
    out["messages"] = msgs
    return out


def main():
    mode, path = sys.argv[1], sys.argv[2]
    if mode == "full":
        mcap_files = sorted(Path(path).glob("*.mcap"))
        assert len(mcap_files) == 1, mcap_files
        res = {
            "mcap_file": mcap_files[0].name,
            "mcap": read_mcap(mcap_files[0]),
            "stream": read_stream(mcap_files[0]),
            "rosbags": read_rosbags(path),
        }
    elif mode == "stream":
        res = read_stream(path)
    else:
        raise SystemExit(f"unknown mode {mode}")
    json.dump(res, sys.stdout)


if __name__ == "__main__":
    main()
