"""A Python peer for the Rust test ``ipc/tests/python_interop.rs``.

Subscribes to ``spatula/<robot>/observation`` (waiting in a WaitSet), checks the observation
the Rust side sent, and answers with an ``ActionFeedback`` on ``spatula/<robot>/feedback``
carrying ``plan_id = seq`` and ``time = n_objects``, and waits for the next observation
(the acknowledgement) before it lets its ports go. Needs ``pip install iceoryx2==0.10.0``.

Usage: ``python3 interop_peer.py <prefix> <robot> <fingerprint>``; prints ``ready`` once its
ports exist, then ``ok`` (exit 0) or an error (exit 1).
"""

import math
import sys
import time

import iceoryx2 as iox2

import spatula_msgs as m
from spatula_iox import open_topic


def run(prefix, robot, fingerprint):
    iox2.set_log_level(iox2.LogLevel.Error)
    cfg = iox2.config.default()
    cfg.global_cfg.prefix = iox2.FileName.new(prefix)
    node = iox2.NodeBuilder.new().config(cfg).create(iox2.ServiceType.Ipc)
    obs_svc, obs_ev = open_topic(node, robot, "observation", m.Observation)
    fb_svc, fb_ev = open_topic(node, robot, "feedback", m.ActionFeedback)
    sub = obs_svc.subscriber_builder().create()
    listener = obs_ev.listener_builder().create()
    pub = fb_svc.publisher_builder().create()
    notifier = fb_ev.notifier_builder().create()
    ws = iox2.WaitSetBuilder.new().create(iox2.ServiceType.Ipc)
    guard = ws.attach_notification(listener)
    print("ready", flush=True)

    def next_observation():
        deadline = time.monotonic() + 10.0
        while time.monotonic() < deadline:
            ws.wait_and_process_with_timeout(iox2.Duration.from_millis(500))
            listener.try_wait()
            s = sub.receive()
            if s is not None:
                o = s.payload().contents
                got = (o.fingerprint, o.seq, o.n_objects, m.name_str(o.support),
                       m.name_str(o.objects[0].name), tuple(o.objects[0].pose.rotation),
                       tuple(o.objects[0].size))
                s.delete()
                return got
        raise RuntimeError("no observation within 10 s")

    fp, seq, n, support, first, rot, size = next_observation()
    assert fp == fingerprint, hex(fp)
    assert support == "table1" and first == "fork1", (support, first)
    assert math.isclose(rot[2], 0.6) and math.isclose(rot[3], 0.8), rot
    assert size == (0.04, 0.16), size

    sample = pub.loan_uninit()
    sample = sample.write_payload(
        m.ActionFeedback(fingerprint=fp, plan_id=seq, seq=1, action=0, kind=m.FEEDBACK_STARTED,
                         time=n, stamp_ns=time.monotonic_ns())
    )
    sample.send()
    notifier.notify()
    # Keep the publisher until the Rust side has read the feedback: samples not yet received
    # vanish with their publisher. The Rust side acknowledges with observation seq + 1.
    assert next_observation()[1] == seq + 1
    for port in (sub, listener, pub, notifier, ws):
        port.delete()
    print("ok", flush=True)


if __name__ == "__main__":
    try:
        run(sys.argv[1], sys.argv[2], int(sys.argv[3], 0))
    except Exception as e:  # report to the Rust test
        print(f"error: {e!r}", flush=True)
        sys.exit(1)
