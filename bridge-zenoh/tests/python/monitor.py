#!/usr/bin/env python3
"""Watch a Spatula robot's planner over Zenoh (pip install eclipse-zenoh==1.10.2).

    python3 monitor.py --connect tcp/ROBOT:7447 [--robot NAME] [--follow] [--timeout S]

Connects to the bridge's endpoint (peer mode, scouting off), asks the bridge's
`spatula/<robot>/state` queryable for the current plan and status, and subscribes to
`spatula/<robot>/plan` and `/status`. Without --follow it prints the first plan and the first
status JSON it gets (from the queryable or the subscription; --no-query: only the
subscription), one per line, and exits 0 (1 if --timeout seconds pass first). With
--follow it prints every sample of `spatula/<robot>/**` as `<key> <json>` until Ctrl-C.
"""

import argparse
import json
import queue
import sys
import time

try:
    import zenoh
except ImportError:
    print("monitor.py: cannot import zenoh: pip install eclipse-zenoh==1.10.2", file=sys.stderr)
    sys.exit(3)


def config(connect):
    conf = zenoh.Config()
    conf.insert_json5("mode", json.dumps("peer"))
    conf.insert_json5("connect/endpoints", json.dumps(connect))
    conf.insert_json5("listen/endpoints", json.dumps([]))
    conf.insert_json5("scouting/multicast/enabled", "false")
    conf.insert_json5("scouting/gossip/enabled", "false")
    # No shared memory: it leaves a segment in /dev/shm behind.
    conf.insert_json5("transport/shared_memory/enabled", "false")
    return conf


def follow(session, robot):
    with session.declare_subscriber(f"spatula/{robot}/**") as sub:
        for sample in sub:
            print(sample.key_expr, sample.payload.to_string(), flush=True)


def first_plan_and_status(session, robot, timeout, query=True):
    got = {}
    inbox = queue.Queue()

    def take(kind, text):
        if kind not in got:
            got[kind] = text
            print(text, flush=True)

    sub_plan = session.declare_subscriber(
        f"spatula/{robot}/plan", lambda s: inbox.put(("plan", s.payload.to_string())))
    sub_status = session.declare_subscriber(
        f"spatula/{robot}/status", lambda s: inbox.put(("status", s.payload.to_string())))
    deadline = time.monotonic() + timeout
    next_query = time.monotonic()
    try:
        while len(got) < 2 and time.monotonic() < deadline:
            # A late joiner: the queryable has the current plan and status.
            if query and time.monotonic() >= next_query:
                next_query = time.monotonic() + 1.0
                for reply in session.get(f"spatula/{robot}/state", timeout=2.0):
                    if reply.ok is None:
                        continue
                    state = json.loads(reply.ok.payload.to_string())
                    for kind in ("plan", "status"):
                        if state.get(kind) is not None:
                            take(kind, json.dumps(state[kind]))
            try:
                kind, text = inbox.get(timeout=0.2)
                take(kind, text)
            except queue.Empty:
                pass
    finally:
        sub_plan.undeclare()
        sub_status.undeclare()
    return len(got) == 2


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--connect", action="append", required=True,
                    help="the bridge's endpoint, e.g. tcp/192.168.1.20:7447 (repeatable)")
    ap.add_argument("--robot", default="robot")
    ap.add_argument("--follow", action="store_true", help="print every sample until Ctrl-C")
    ap.add_argument("--timeout", type=float, default=30.0)
    ap.add_argument("--no-query", action="store_true",
                    help="only subscribe (do not ask spatula/<robot>/state)")
    args = ap.parse_args()
    with zenoh.open(config(args.connect)) as session:
        if args.follow:
            try:
                follow(session, args.robot)
            except KeyboardInterrupt:
                pass
            return 0
        if first_plan_and_status(session, args.robot, args.timeout, not args.no_query):
            return 0
        print(f"monitor.py: no plan and status within {args.timeout} s", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
