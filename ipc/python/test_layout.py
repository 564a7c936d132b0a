"""Checks the ctypes mirrors against the Rust layouts.

Reads the sizes, offsets, type names, QoS and golden bytes that the Rust test
``cargo test -p spatula-ipc --test layout`` writes to ``target/tmp/spatula-ipc-layout.json``
(override with ``SPATULA_IPC_LAYOUT``), and builds the same filled messages as
``ipc/tests/common/mod.rs`` to compare them byte for byte.

Run: ``python3 ipc/python/test_layout.py`` (or with pytest).
"""

import ctypes
import json
import os
import pathlib
import sys
import unittest

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import spatula_msgs as m  # noqa: E402

HERE = pathlib.Path(__file__).resolve().parent
LAYOUT = pathlib.Path(
    os.environ.get("SPATULA_IPC_LAYOUT", HERE.parent.parent / "target/tmp/spatula-ipc-layout.json")
)

FP = 0x0123_4567_89AB_CDEF

STRUCTS = {
    "Pose": m.Pose,
    "ObservedObject": m.ObservedObject,
    "Observation": m.Observation,
    "GoalRequest": m.GoalRequest,
    "PlannedAction": m.PlannedAction,
    "PlanMessage": m.PlanMessage,
    "ActionFeedback": m.ActionFeedback,
    "PlannerStatus": m.PlannerStatus,
}


# The same values as ipc/tests/common/mod.rs.
def filled_pose():
    return m.make_pose(1.0, -2.5, 0.125, rotation=(0.0, 0.0, 0.6, 0.8))


def filled_object():
    return m.make_object("fork1", "fork", filled_pose(), 0.04, 0.16)


def filled_observation():
    o = m.Observation(fingerprint=FP, seq=7, capture_ns=1_000_000_001, frame=m.FRAME_ROBOT)
    o.support = m.make_name("table1")
    o.support_in_robot = m.make_pose(0.5, 0.25, 0.75)
    o.push(filled_object())
    return o


def filled_goal():
    return m.make_goal(FP, 42, "on", ["cup1", "table1"], seq=5)


def filled_action():
    a = m.PlannedAction(n_args=2, has_placement=1)
    a.name = m.make_name("place")
    a.args[0] = m.make_name("cup1")
    a.args[1] = m.make_name("table1")
    a.start[:] = (10, 20)
    a.end[:] = (15, 1000)
    a.scheduled[:] = (10, 15)
    a.support = m.make_name("table1")
    a.rect[:] = (27, 33, 14, 20)
    a.target_in_robot = m.make_pose(0.8, 0.42, 0.7)
    return a


def filled_plan():
    p = m.PlanMessage(fingerprint=FP, plan_id=3, observation_seq=7, n_actions=1, incarnation=0x1122334455667788)
    p.actions[0] = filled_action()
    return p


def filled_feedback():
    return m.ActionFeedback(
        fingerprint=FP, incarnation=0x1122334455667788, plan_id=3, seq=6, action=0, kind=m.FEEDBACK_SUCCEEDED, time=-5,
        stamp_ns=123_456_789
    )


def filled_status():
    s = m.PlannerStatus(
        fingerprint=FP,
        seq=9,
        state=m.STATE_EXECUTING,
        plan_id=3,
        last_latency_us=1500,
        last_planning_us=1200,
        observations=100,
        replans=4,
        plans_kept=96,
        rejected=1,
        incarnation=0x1122334455667788,
        dropped=70,
        out_of_order=2,
        stale=5,
        clock_skew_us=-1234,
        control=1,
        latency_p50_us=1400,
        latency_p99_us=2600,
        latency_plans=100,
        search_permille=800,
    )
    s.last_reason = m.make_text("kept plan 3")
    return s


FILLED = {
    "Pose": filled_pose,
    "ObservedObject": filled_object,
    "Observation": filled_observation,
    "GoalRequest": filled_goal,
    "PlannedAction": filled_action,
    "PlanMessage": filled_plan,
    "ActionFeedback": filled_feedback,
    "PlannerStatus": filled_status,
}


def load():
    if not LAYOUT.exists():
        raise FileNotFoundError(
            f"{LAYOUT} is missing: run `cargo test -p spatula-ipc --test layout` first"
        )
    return json.loads(LAYOUT.read_text())


class Layout(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.doc = load()

    def test_limits(self):
        for k, v in self.doc["limits"].items():
            self.assertEqual(getattr(m, k), v, k)

    def test_sizes_alignments_offsets(self):
        rust = self.doc["structs"]
        self.assertEqual(rust["Name"]["size"], ctypes.sizeof(m.NameBytes))
        for name, cls in STRUCTS.items():
            r = rust[name]
            self.assertEqual(ctypes.sizeof(cls), r["size"], f"sizeof {name}")
            self.assertEqual(ctypes.alignment(cls), r["align"], f"alignof {name}")
            py_fields = [f for f, _ in cls._fields_]
            self.assertEqual(sorted(py_fields), sorted(r["fields"]), f"fields of {name}")
            for f in py_fields:
                self.assertEqual(getattr(cls, f).offset, r["fields"][f], f"{name}.{f}")

    def test_type_names(self):
        for name, tn in self.doc["type_names"].items():
            self.assertEqual(getattr(m, name).type_name(), tn)

    def test_qos(self):
        self.assertEqual(m.QOS, self.doc["qos"])

    def test_golden_bytes(self):
        for name, make in FILLED.items():
            self.assertEqual(
                bytes(make()).hex(), self.doc["golden"][name], f"bytes of the filled {name}"
            )

    def test_helpers(self):
        self.assertEqual(m.name_str(m.make_name("fork1")), "fork1")
        self.assertEqual(m.name_str(m.make_name("x" * 32)), "x" * 32)
        with self.assertRaises(ValueError):
            m.make_name("x" * 33)
        with self.assertRaises(ValueError):
            m.make_name("a\0b")
        self.assertEqual(m.name_str(m.make_text("abcé", 4)), "abc")
        self.assertEqual(m.service_path("r1", "plan"), "spatula/r1/plan")


if __name__ == "__main__":
    unittest.main()
