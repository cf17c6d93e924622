#!/usr/bin/env python3
"""Independent decoders for coop_msgs' CDR bytes and ros2msg definition texts.

Input (argv[1]): a JSON list of {"type": "pkg/msg/Type", "definition": <ros2msg text>,
"cdr_hex": <payload with encapsulation header>} produced by the Rust tests.
Output (stdout): a JSON list, per input entry:
  type, mcap_ros2 (message decoded by mcap_ros2 from the definition text),
  rosbags (decoded by rosbags after registering the definition's types),
  rosbags_cdr_hex (rosbags' re-serialization of its decoded message),
  rosbags_hash (RIHS01 computed by rosbags from the definition),
  rosbags_constants (the root type's constants as rosbags parsed them),
  jazzy_store_hash (RIHS01 from rosbags' built-in ROS 2 Jazzy store, when it has the type),
  rclpy, rclpy_cdr_hex (decoded by rclpy's rosidl typesupport with Fast CDR, the real ROS 2
  Jazzy one, and its re-serialization; only for packages installed in the venv).
Decoded messages are plain JSON: field name -> value, arrays as lists, bytes as int lists.
"""

import array
import dataclasses
import importlib
import json
import sys

import numpy as np
from mcap_ros2._dynamic import generate_dynamic
from rosbags.typesys import Stores, get_typestore, get_types_from_msg

DELIM = "=" * 80


def sections(root, text):
    """Split a ros2msg text into (pkg/msg/Type, text) sections, root first."""
    out = []
    name = root
    cur = []
    lines = text.split("\n")
    i = 0
    while i < len(lines):
        line = lines[i]
        if line == DELIM:
            out.append((name, "\n".join(cur)))
            header = lines[i + 1]
            assert header.startswith("MSG: "), header
            pkg, ty = header[5:].strip().split("/")
            name = f"{pkg}/msg/{ty}"
            cur = []
            i += 2
            continue
        cur.append(line)
        i += 1
    out.append((name, "\n".join(cur)))
    return out


def plain_mcap(obj):
    if isinstance(obj, (bytes, bytearray)):
        return list(obj)
    if isinstance(obj, (list, tuple)):
        return [plain_mcap(x) for x in obj]
    if hasattr(obj, "__slots__") and not isinstance(obj, (int, float, str, bool)):
        return {k: plain_mcap(getattr(obj, k)) for k in obj.__slots__}
    return obj


def plain_rosbags(obj, store):
    if isinstance(obj, np.ndarray):
        return [plain_rosbags(x, store) for x in obj.tolist()]
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, (list, tuple)):
        return [plain_rosbags(x, store) for x in obj]
    if dataclasses.is_dataclass(obj):
        _consts, fields = store.fielddefs[obj.__msgtype__]
        return {f[0]: plain_rosbags(getattr(obj, f[0]), store) for f in fields}
    return obj


def rclpy_class(name):
    """The rclpy (rosidl typesupport) class of `pkg/msg/Type`, or None if not installed."""
    pkg, _, ty = name.split("/")
    try:
        return getattr(importlib.import_module(f"{pkg}.msg"), ty)
    except ImportError:
        return None


def plain_rclpy(obj):
    if hasattr(obj, "get_fields_and_field_types"):
        return {k: plain_rclpy(getattr(obj, k)) for k in obj.get_fields_and_field_types()}
    if isinstance(obj, bytes) and len(obj) == 1:  # scalar `byte`
        return obj[0]
    if isinstance(obj, (bytes, bytearray)):
        return list(obj)
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, array.array):
        return obj.tolist()
    if isinstance(obj, (list, tuple)):
        return [plain_rclpy(x) for x in obj]
    return obj


def main():
    with open(sys.argv[1], encoding="utf-8") as f:
        entries = json.load(f)
    jazzy = get_typestore(Stores.ROS2_JAZZY)
    results = []
    for e in entries:
        name, text, data = e["type"], e["definition"], bytes.fromhex(e["cdr_hex"])
        pkg, _, ty = name.split("/")
        decoders = generate_dynamic(f"{pkg}/{ty}", text)
        m1 = plain_mcap(decoders[f"{pkg}/{ty}"](data))

        store = get_typestore(Stores.EMPTY)
        types = {}
        for sname, stext in sections(name, text):
            types.update(get_types_from_msg(stext, sname))
        store.register(types)
        msg = store.deserialize_cdr(data, name)
        m2 = plain_rosbags(msg, store)
        again = bytes(store.serialize_cdr(msg, name))
        res = {
            "type": name,
            "mcap_ros2": m1,
            "rosbags": m2,
            "rosbags_cdr_hex": again.hex(),
            "rosbags_hash": store.hash_rihs01(name),
            "rosbags_constants": {c[0]: c[2] for c in store.fielddefs[name][0]},
        }
        cls = rclpy_class(name)
        if cls is not None:
            from rclpy.serialization import deserialize_message, serialize_message

            m3 = deserialize_message(data, cls)
            res["rclpy"] = plain_rclpy(m3)
            res["rclpy_cdr_hex"] = serialize_message(m3).hex()
        if name in jazzy.fielddefs:
            res["jazzy_store_hash"] = jazzy.hash_rihs01(name)
        results.append(res)
    json.dump(results, sys.stdout)


if __name__ == "__main__":
    main()
