"""The flight recorder's files read by a reader we did not write (Foxglove's `mcap` package).

    recording.py summary RUN.mcap [--check]
        prints one JSON object: the statistics' message counts per topic, the messages counted
        one by one, the channels' schema names and encodings, the attachments, the metadata,
        the last status, how many inputs were accepted and refused per topic. With --check,
        every message is checked against its channel's JSON Schema, and each scene message is
        also read into Foxglove's published protobuf definition of SceneUpdate (the
        foxglove-schemas-protobuf wheel): an unknown field or a wrong type fails.
    recording.py stream RUN.mcap
        reads a file that may be cut short (no summary) record by record, as far as it goes;
        prints {"messages": N, "complete": bool}.
    recording.py alter RUN.mcap OUT.mcap
        copies the recording with the first feedback that says `succeeded` saying `failed`;
        prints {"record": N} of the message changed.
"""

import json
import sys

import jsonschema
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
from google.protobuf import json_format
from mcap.exceptions import McapError
from mcap.reader import make_reader
from mcap.records import DataEnd, Message
from mcap.stream_reader import StreamReader
from mcap.writer import CompressionType, Writer


def as_protobuf_json(value, key=None):
    """Foxglove's JSON encoding with times as protobuf's JSON has them: a `timestamp` as an
    RFC 3339 string, a `lifetime` (a duration) as seconds with an `s`."""
    if isinstance(value, dict):
        if key in ("timestamp", "lifetime") and set(value) == {"sec", "nsec"}:
            sec, nsec = value["sec"], value["nsec"]
            if key == "lifetime":
                return f"{sec}.{nsec:09d}s"
            from datetime import datetime, timezone

            stamp = datetime.fromtimestamp(sec, tz=timezone.utc).strftime("%Y-%m-%dT%H:%M:%S")
            return f"{stamp}.{nsec:09d}Z"
        return {k: as_protobuf_json(v, k) for k, v in value.items()}
    if isinstance(value, list):
        return [as_protobuf_json(v) for v in value]
    return value


def summary(path, check=False):
    out = {"counted": {}, "accepted": {}, "refused": {}, "schemas": {}, "last_status": None}
    with open(path, "rb") as f:
        reader = make_reader(f)
        s = reader.get_summary()
        channels = s.channels
        out["statistics"] = {
            channels[cid].topic: n for cid, n in s.statistics.channel_message_counts.items()
        }
        validators = {}
        for cid, c in channels.items():
            schema = s.schemas[c.schema_id]
            out["schemas"][c.topic] = [schema.name, schema.encoding, c.message_encoding]
            validators[cid] = jsonschema.Draft202012Validator(json.loads(schema.data))
        for schema, channel, message in reader.iter_messages():
            topic = channel.topic
            body = json.loads(message.data)
            if check:
                validators[channel.id].validate(body)
                if schema.name == "foxglove.SceneUpdate":
                    json_format.ParseDict(as_protobuf_json(body), SceneUpdate())
            out["counted"][topic] = out["counted"].get(topic, 0) + 1
            if "accepted" in body:
                key = "accepted" if body["accepted"] else "refused"
                out[key][topic] = out[key].get(topic, 0) + 1
            if topic.endswith("/status"):
                out["last_status"] = body["message"]
        out["attachments"] = [a.name for a in reader.iter_attachments()]
        out["metadata"] = {m.name: m.metadata for m in reader.iter_metadata()}
    print(json.dumps(out))


def stream(path):
    # Record by record, as written (NonSeekingReader orders messages by time and so yields
    # nothing before it has read to the end).
    n = 0
    complete = False
    with open(path, "rb") as f:
        try:
            for record in StreamReader(f).records:
                if isinstance(record, Message):
                    json.loads(record.data)
                    n += 1
                elif isinstance(record, DataEnd):
                    complete = True
        except McapError:
            pass  # cut short (EndOfFile, or the placeholder length of the chunk under way)
    print(json.dumps({"messages": n, "complete": complete}))


def alter(path, out_path):
    changed = None
    with open(path, "rb") as f, open(out_path, "wb") as o:
        reader = make_reader(f)
        s = reader.get_summary()
        # Uncompressed, as the recorder writes (spatula reads no zstd or lz4).
        w = Writer(o, compression=CompressionType.NONE)
        w.start()
        schema_ids = {sid: w.register_schema(sc.name, sc.encoding, sc.data) for sid, sc in s.schemas.items()}
        channel_ids = {
            cid: w.register_channel(c.topic, c.message_encoding, schema_ids[c.schema_id], c.metadata)
            for cid, c in s.channels.items()
        }
        for a in reader.iter_attachments():
            w.add_attachment(a.create_time, a.log_time, a.name, a.media_type, a.data)
        for m in reader.iter_metadata():
            w.add_metadata(m.name, m.metadata)
        for _schema, channel, message in reader.iter_messages():
            data = message.data
            if changed is None and channel.topic.endswith("/feedback"):
                body = json.loads(data)
                if body["message"]["kind"] == "succeeded":
                    body["message"]["kind"] = "failed"
                    changed = body["record"]
                    data = json.dumps(body).encode()
            w.add_message(channel_ids[channel.id], message.log_time, data, message.publish_time, message.sequence)
        w.finish()
    print(json.dumps({"record": changed}))


if __name__ == "__main__":
    what = sys.argv[1]
    if what == "summary":
        summary(sys.argv[2], "--check" in sys.argv[3:])
    elif what == "stream":
        stream(sys.argv[2])
    elif what == "alter":
        alter(sys.argv[2], sys.argv[3])
    else:
        sys.exit(f"unknown command {what}")
