#!/usr/bin/env python3
"""The Python subscriber of bridge-zenoh/README.md, as a file the tests run.

The lines between the two marker comments are the README's snippet, character for character
(`tests/bridge.rs` checks it); the test points it at its own bridge through SPATULA_ZENOH and
SPATULA_ROBOT, and reads what it prints.
"""
import os

ENDPOINT = os.environ.get("SPATULA_ZENOH", "tcp/192.168.1.20:7447")
ROBOT = os.environ.get("SPATULA_ROBOT", "g5")

# --- README snippet begins ---
import json, zenoh
conf = zenoh.Config()
conf.insert_json5("mode", json.dumps("peer"))
conf.insert_json5("connect/endpoints", json.dumps([ENDPOINT]))
conf.insert_json5("listen/endpoints", json.dumps([]))
conf.insert_json5("scouting/multicast/enabled", "false")
conf.insert_json5("scouting/gossip/enabled", "false")
conf.insert_json5("transport/shared_memory/enabled", "false")  # leaves nothing in /dev/shm
with zenoh.open(conf) as session:
    # Keep the subscriber in a variable: once dropped, it is undeclared and receives nothing.
    subscriber = session.declare_subscriber(f"spatula/{ROBOT}/**")
    for sample in subscriber:
        print(sample.key_expr, json.loads(sample.payload.to_string()), flush=True)
# --- README snippet ends ---
