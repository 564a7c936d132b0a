"""A Python client of the Rust planner (``spatula serve``), for ``tests/ipc_python.rs``.

It learns the domain's fingerprint from the planner's latched status, publishes one
Observation of table1 (fork and knife where exp1.spl puts them), waits until the planner has
counted it and reads the current PlanMessage; then it withdraws goal 0 and adds it back under
id 100 and waits for the plan made from that request (which accounts for its observation).
It prints one line of JSON and exits 0, or prints ``error: ...`` and exits 1 (3 when the
iceoryx2 bindings are missing).

Usage: ``python3 tests/python/client.py PREFIX ROBOT``. Needs ``pip install iceoryx2==0.10.0``;
uses the ctypes mirrors of ``ipc/python/spatula_msgs.py``.
"""

import json
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "ipc", "python"))

try:
    import iceoryx2 as iox2
except ImportError as e:
    print(f"error: cannot import iceoryx2 ({e}): pip install iceoryx2==0.10.0", flush=True)
    sys.exit(3)

import spatula_msgs as m  # noqa: E402
from spatula_iox import announce_joined, open_topic  # noqa: E402

OBS_SEQ = 4242
TIMEOUT_S = 10.0


def action_dict(a):
    return {
        "name": m.name_str(a.name),
        "args": [m.name_str(a.args[k]) for k in range(min(a.n_args, m.MAX_ARGS))],
        "has_placement": a.has_placement,
        "support": m.name_str(a.support),
        "rect": list(a.rect),
        "target_in_robot": list(a.target_in_robot.translation),
    }


def plan_dict(p):
    return {
        "fingerprint": p.fingerprint,
        "plan_id": p.plan_id,
        "observation_seq": p.observation_seq,
        "actions": [action_dict(p.actions[i]) for i in range(min(p.n_actions, m.MAX_ACTIONS))],
    }


def status_dict(s):
    return {
        "fingerprint": s.fingerprint,
        "seq": s.seq,
        "state": s.state,
        "plan_id": s.plan_id,
        "observations": s.observations,
        "replans": s.replans,
        "plans_kept": s.plans_kept,
        "rejected": s.rejected,
        "last_planning_us": s.last_planning_us,
        "last_reason": m.name_str(s.last_reason),
    }


class Client:
    def __init__(self, prefix, robot):
        iox2.set_log_level(iox2.LogLevel.Error)
        cfg = iox2.config.default()
        cfg.global_cfg.prefix = iox2.FileName.new(prefix)
        self.node = iox2.NodeBuilder.new().config(cfg).create(iox2.ServiceType.Ipc)
        plan_svc, plan_ev = open_topic(self.node, robot, "plan", m.PlanMessage)
        status_svc, status_ev = open_topic(self.node, robot, "status", m.PlannerStatus)
        obs_svc, obs_ev = open_topic(self.node, robot, "observation", m.Observation)
        goal_svc, goal_ev = open_topic(self.node, robot, "goal", m.GoalRequest)
        self.plan_sub = plan_svc.subscriber_builder().create()
        self.plan_listener = plan_ev.listener_builder().create()
        self.status_sub = status_svc.subscriber_builder().create()
        self.status_listener = status_ev.listener_builder().create()
        # The planner hands the latched plan and status to a subscriber that announces itself.
        announce_joined(self.node, robot)
        self.obs_pub = obs_svc.publisher_builder().create()
        self.obs_notifier = obs_ev.notifier_builder().create()
        self.goal_pub = goal_svc.publisher_builder().create()
        self.goal_notifier = goal_ev.notifier_builder().create()
        self.ws = iox2.WaitSetBuilder.new().create(iox2.ServiceType.Ipc)
        self.guards = [
            self.ws.attach_notification(self.plan_listener),
            self.ws.attach_notification(self.status_listener),
        ]
        self.plans = []  # dicts, in arrival order
        self.status = None  # the newest, as a dict

    def ports(self):
        return [
            self.plan_sub, self.plan_listener, self.status_sub, self.status_listener,
            self.obs_pub, self.obs_notifier, self.goal_pub, self.goal_notifier,
        ]

    def close(self):
        self.guards.clear()
        self.ws.delete()
        for p in self.ports():
            p.delete()

    def drain(self):
        self.plan_listener.try_wait()
        self.status_listener.try_wait()
        while True:
            s = self.plan_sub.receive()
            if s is None:
                break
            self.plans.append(plan_dict(s.payload().contents))
            s.delete()
        while True:
            s = self.status_sub.receive()
            if s is None:
                break
            self.status = status_dict(s.payload().contents)
            s.delete()

    def until(self, what, check, every_300ms=None):
        """Waits (WaitSet, 100 ms at a time) until check() is truthy; returns its value.
        Calls every_300ms() at the start and every 300 ms, if given."""
        deadline = time.monotonic() + TIMEOUT_S
        next_tick = time.monotonic()
        while True:
            if every_300ms is not None and time.monotonic() >= next_tick:
                every_300ms()
                next_tick += 0.3
            self.drain()
            v = check()
            if v:
                return v
            if time.monotonic() >= deadline:
                raise RuntimeError(
                    f"no {what} within {TIMEOUT_S} s (status {self.status}, "
                    f"plans {[(p['plan_id'], len(p['actions'])) for p in self.plans]})"
                )
            self.ws.wait_and_process_with_timeout(iox2.Duration.from_millis(100))

    def send(self, pub, notifier, msg):
        sample = pub.loan_uninit()
        sample = sample.write_payload(msg)
        sample.send()
        notifier.notify()


def table1_observation(fingerprint, seq):
    """table1 as exp1.spl has it: fork1 at [24,28] x [10,26], knife1 at [32,36] x [10,26] (cm)."""
    o = m.Observation(fingerprint=fingerprint, seq=seq, capture_ns=time.time_ns(),
                      frame=m.FRAME_SUPPORT)
    o.support = m.make_name("table1")
    o.support_in_robot = m.make_pose(0.6, -0.3, 0.7)
    o.push(m.make_object("fork1", "fork", m.make_pose(0.26, 0.18), 0.04, 0.16))
    o.push(m.make_object("knife1", "knife", m.make_pose(0.34, 0.18), 0.04, 0.16))
    return o


def run(prefix, robot):
    c = Client(prefix, robot)
    try:
        first = c.until("status", lambda: c.status)
        fp = first["fingerprint"]
        before = first["observations"]

        # Sent again (same seq) until counted: a sample reaches a subscriber that appears
        # later only with the publisher's next send.
        counted = c.until(
            "status counting the observation",
            lambda: c.status if c.status["observations"] > before else None,
            lambda: c.send(c.obs_pub, c.obs_notifier, table1_observation(fp, OBS_SEQ)),
        )
        kept = c.until(
            "plan of the status",
            lambda: next((p for p in c.plans if p["plan_id"] == counted["plan_id"]), None),
        )

        # Goal requests are numbered per publisher (the planner counts the gaps as lost).
        c.send(c.goal_pub, c.goal_notifier, m.GoalRequest(fingerprint=fp, id=0, seq=1,
                                                          op=m.GOAL_WITHDRAW))
        c.send(c.goal_pub, c.goal_notifier, m.make_goal(fp, 100, "on", ["cup1", "table1"], seq=2))
        replanned = c.until(
            "plan for goal 100",
            lambda: next(
                (p for p in c.plans
                 if p["plan_id"] > kept["plan_id"] and any(
                     a["args"][:1] == ["cup1"] for a in p["actions"])),
                None,
            ),
        )
        final = c.until(
            "status of the new plan",
            lambda: c.status if c.status["plan_id"] >= replanned["plan_id"] else None,
        )
        print(json.dumps({
            "observation_seq": OBS_SEQ,
            "counted": counted,
            "kept": kept,
            "replanned": replanned,
            "status": final,
        }), flush=True)
    finally:
        c.close()


if __name__ == "__main__":
    if len(sys.argv) != 3:
        print("usage: client.py PREFIX ROBOT", file=sys.stderr)
        sys.exit(2)
    try:
        run(sys.argv[1], sys.argv[2])
    except Exception as e:  # reported to the Rust test
        print(f"error: {e!r}", flush=True)
        sys.exit(1)
