"""iceoryx2 services of a Spatula robot, opened from Python with the QoS the Rust side uses.

Needs the iceoryx2 0.10.0 wheel (`pip install iceoryx2==0.10.0`); the message layouts live in
spatula_msgs.py, which needs nothing but ctypes.
"""
import iceoryx2 as iox2

import spatula_msgs as m


def open_topic(node, robot, topic, cls):
    """The pub/sub and event services of `topic` for `robot`, carrying messages of `cls`."""
    q = m.QOS[topic]
    name = iox2.ServiceName.new(m.service_path(robot, topic))
    svc = (
        node.service_builder(name)
        .publish_subscribe(cls)
        .enable_safe_overflow(q["enable_safe_overflow"])
        .history_size(q["history_size"])
        .subscriber_max_buffer_size(q["subscriber_max_buffer_size"])
        .subscriber_max_borrowed_samples(q["subscriber_max_borrowed_samples"])
        .max_publishers(q["max_publishers"])
        .max_subscribers(q["max_subscribers"])
        .max_nodes(q["max_nodes"])
        .open_or_create()
    )
    ev = (
        node.service_builder(name)
        .event()
        .max_notifiers(q["max_publishers"])
        .max_listeners(q["max_subscribers"])
        .max_nodes(q["max_nodes"])
        .open_or_create()
    )
    return svc, ev


# The event service a subscriber of a topic with history (observation, plan, status) notifies
# once it exists, so that the publishers hand it their history at once (see ipc/src/joined.rs).
JOINED = {"max_notifiers": 16, "max_listeners": 8, "max_nodes": 32}


def announce_joined(node, robot):
    """Tells the publishers of `robot` that this node subscribed to a topic with history."""
    name = iox2.ServiceName.new(f"spatula/{robot}/joined")
    ev = (
        node.service_builder(name)
        .event()
        .max_notifiers(JOINED["max_notifiers"])
        .max_listeners(JOINED["max_listeners"])
        .max_nodes(JOINED["max_nodes"])
        .open_or_create()
    )
    notifier = ev.notifier_builder().create()
    notifier.notify()
    notifier.delete()
