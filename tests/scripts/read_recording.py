#!/usr/bin/env python3
"""An independent reader of a runtime recording (the `mcap` package from PyPI, not the
runtime's code): checks that every viewer channel uses a Foxglove well-known schema
(or JSON Schema for the per-pair latents), that the raw channels carry the runtime's
encoding, that log times never go backwards on a channel, and, when given, that the
message counts match what the run reported. Prints a JSON summary; exits 1 on a
failed check, 2 when the file cannot be read.

    read_recording.py FILE.mcap [EXPECTED.json]

EXPECTED.json maps topic to message count (topics left out are not checked).
"""
import json
import sys

from mcap.reader import make_reader

WELL_KNOWN = {
    "/camera/rgb": "foxglove.RawImage",
    "/camera/depth": "foxglove.RawImage",
    "/camera/instance": "foxglove.RawImage",
    "/camera/objects": "foxglove.ImageAnnotations",
    "/tf": "foxglove.FrameTransforms",
    "/joints/state": "foxglove.JointStates",
    "/joints/command": "foxglove.JointStates",
    "/explain/plan": "foxglove.Log",
    "/faults": "foxglove.Log",
}


def main():
    path = sys.argv[1]
    expected = json.load(open(sys.argv[2])) if len(sys.argv) > 2 else {}
    try:
        f = open(path, "rb")
        reader = make_reader(f)
        summary = reader.get_summary()
    except Exception as e:  # noqa: BLE001 - any failure to read is the verdict
        print(json.dumps({"error": f"{path}: {e}"}))
        return 2
    failures = []
    channels = {}
    for cid, ch in summary.channels.items():
        schema = summary.schemas.get(ch.schema_id)
        channels[cid] = (ch.topic, schema.name if schema else None, schema.encoding if schema else None,
                         ch.message_encoding)
    for topic, name, enc, msg_enc in channels.values():
        if topic in WELL_KNOWN:
            if name != WELL_KNOWN[topic] or enc != "protobuf" or msg_enc != "protobuf":
                failures.append(f"{topic}: schema {name} ({enc}, {msg_enc}), want {WELL_KNOWN[topic]} (protobuf)")
        elif topic.startswith("/explain/c/"):
            if enc != "jsonschema" or msg_enc != "json":
                failures.append(f"{topic}: schema encoding {enc}, messages {msg_enc}, want jsonschema and json")
        elif topic.startswith("/runtime/"):
            if msg_enc != "xnr.repr-c-le":
                failures.append(f"{topic}: message encoding {msg_enc}")
        else:
            failures.append(f"{topic}: an unexpected channel")
    counts, last, backwards = {}, {}, {}
    for schema, channel, message in reader.iter_messages(log_time_order=False):
        t = channel.topic
        counts[t] = counts.get(t, 0) + 1
        if message.log_time < last.get(t, 0):
            backwards[t] = backwards.get(t, 0) + 1
        last[t] = message.log_time
        if t.startswith("/explain/c/") and counts[t] == 1:
            json.loads(message.data)
    for t, n in backwards.items():
        failures.append(f"{t}: log time went backwards {n} times")
    for t, n in expected.items():
        if counts.get(t, 0) != n:
            failures.append(f"{t}: {counts.get(t, 0)} messages, the run reported {n}")
    for t in WELL_KNOWN:
        if t not in counts and t not in ("/faults", "/explain/plan"):
            failures.append(f"{t}: no messages")
    metadata = {}
    for m in reader.iter_metadata():
        metadata[m.name] = sorted(m.metadata.keys())
    if "xnr.replay" not in metadata:
        failures.append("no xnr.replay metadata")
    print(json.dumps({"counts": counts, "metadata": metadata, "failures": failures}, indent=1, sort_keys=True))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
