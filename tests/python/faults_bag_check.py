"""Reads the bag of a run that a fault stopped, with the Python mcap reader (+ mcap-ros2-support decoding
with the definitions stored in the bag).

  faults_bag_check.py BAG_DIR_OR_MCAP

Prints {"ok", "file", "has_summary", "counts": {topic: n}, "statuses": [[log_time_ns, state, reason,
arm_fault], ...], "last_log_time_ns": {topic: t}}. A file without a summary (recorder killed) is read with
the streaming reader up to its last complete chunk.
"""
import json
import sys
from pathlib import Path

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory


def main():
    p = Path(sys.argv[1])
    files = sorted(p.glob("*.mcap")) if p.is_dir() else [p]
    if not files:
        print(json.dumps({"ok": False, "error": f"no .mcap in {p}"}))
        return
    f = files[0]
    counts, last, statuses = {}, {}, []
    with open(f, "rb") as fh:
        reader = make_reader(fh, decoder_factories=[DecoderFactory()])
        try:
            has_summary = reader.get_summary() is not None
        except Exception:
            has_summary = False
        for schema, channel, message, decoded in reader.iter_decoded_messages(log_time_order=True):
            t = channel.topic
            counts[t] = counts.get(t, 0) + 1
            last[t] = message.log_time
            if t == "/team/status":
                statuses.append([message.log_time, int(decoded.state), decoded.reason,
                                 [bool(x) for x in decoded.arm_fault]])
    print(json.dumps({"ok": True, "file": str(f), "has_summary": has_summary, "counts": counts,
                      "statuses": statuses, "last_log_time_ns": last,
                      "metadata": (p / "metadata.yaml").is_file() if p.is_dir() else None}))


if __name__ == "__main__":
    main()
