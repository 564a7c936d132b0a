"""ctypes mirrors of Spatula's iceoryx2 messages (the Rust crate ``spatula-ipc``).

Every message class has a ``type_name()`` static method returning the Rust ``#[type_name]``,
which is what iceoryx2's Python bindings (``pip install iceoryx2==0.10.0``) use to match the
service's payload type; sizes and field offsets equal the Rust ``#[repr(C)]`` layouts
(checked by ``test_layout.py``). All numbers are native little-endian.

Subscribing from Python (sketch)::

    import iceoryx2 as iox2
    from spatula_msgs import Observation, QOS, service_path
    node = iox2.NodeBuilder.new().create(iox2.ServiceType.Ipc)
    name = iox2.ServiceName.new(service_path("r1", "observation"))
    q = QOS["observation"]
    svc = (node.service_builder(name).publish_subscribe(Observation)
           .max_publishers(q["max_publishers"]).max_subscribers(q["max_subscribers"])
           .history_size(q["history_size"])
           .subscriber_max_buffer_size(q["subscriber_max_buffer_size"])
           .enable_safe_overflow(q["enable_safe_overflow"]).open_or_create())

The Rust side opens every service with exactly the QoS in ``QOS``; a Python peer must ask
for the same or less, or opening fails.
"""

import ctypes
import math

# --- limits (ipc/src/limits.rs) -------------------------------------------------------------
NAME_LEN = 32
MAX_OBJECTS = 32
MAX_ARGS = 4
MAX_ACTIONS = 64
REASON_LEN = 160

# --- enumerations -------------------------------------------------------------------------
FRAME_SUPPORT, FRAME_ROBOT = 0, 1
GOAL_ADD, GOAL_WITHDRAW = 1, 2
FEEDBACK_STARTED, FEEDBACK_SUCCEEDED, FEEDBACK_FAILED = 1, 2, 3
STATE_IDLE, STATE_PLANNING, STATE_EXECUTING, STATE_DONE, STATE_INFEASIBLE = 1, 2, 3, 4, 5

# --- services (ipc/src/services.rs) -------------------------------------------------------
_BASE_QOS = dict(
    enable_safe_overflow=True,
    history_size=0,
    subscriber_max_buffer_size=2,
    subscriber_max_borrowed_samples=2,
    max_publishers=2,
    max_subscribers=4,
    max_nodes=16,
)
QOS = {
    "observation": dict(_BASE_QOS, history_size=4, subscriber_max_buffer_size=4),
    "goal": dict(_BASE_QOS, subscriber_max_buffer_size=64, max_publishers=4, max_subscribers=2),
    "plan": dict(_BASE_QOS, history_size=1),
    "feedback": dict(_BASE_QOS, subscriber_max_buffer_size=16),
    "status": dict(_BASE_QOS, history_size=1, max_subscribers=8),
}


def service_path(robot: str, topic: str) -> str:
    """``spatula/<robot>/<topic>``, topic one of ``QOS``'s keys."""
    if topic not in QOS:
        raise ValueError(f"unknown topic {topic!r}")
    return f"spatula/{robot}/{topic}"


# --- building blocks ----------------------------------------------------------------------
NameBytes = ctypes.c_uint8 * NAME_LEN


def make_name(s: str):
    """A zero-padded name; raises ValueError past NAME_LEN bytes or on a NUL."""
    b = s.encode("utf-8")
    if len(b) > NAME_LEN:
        raise ValueError(f"name {s!r} is {len(b)} bytes, more than {NAME_LEN}")
    if b"\0" in b:
        raise ValueError(f"name {s!r} contains a NUL")
    return NameBytes(*b.ljust(NAME_LEN, b"\0"))


def name_str(n) -> str:
    """The text of a name (or of a Text field); raises ValueError if it is not valid."""
    raw = bytes(n)
    end = raw.find(b"\0")
    if end < 0:
        end = len(raw)
    if any(raw[end:]):
        raise ValueError("non-zero bytes after the end")
    return raw[:end].decode("utf-8")


def make_text(s: str, n: int = REASON_LEN):
    """Zero-padded text, cut at the first NUL and truncated to n bytes at a char boundary."""
    s = s.split("\0", 1)[0]
    b = s.encode("utf-8")[:n]
    while True:
        try:
            b.decode("utf-8")
            break
        except UnicodeDecodeError:
            b = b[:-1]
    return (ctypes.c_uint8 * n)(*b.ljust(n, b"\0"))


class Pose(ctypes.Structure):
    """Translation (metres) and unit quaternion x, y, z, w."""

    _fields_ = [
        ("translation", ctypes.c_double * 3),
        ("rotation", ctypes.c_double * 4),
    ]

    @staticmethod
    def type_name() -> str:
        return "spatula_Pose_v1"


def make_pose(x=0.0, y=0.0, z=0.0, yaw=0.0, rotation=None) -> Pose:
    """A pose at (x, y, z) turned yaw radians about z, or with an explicit quaternion."""
    if rotation is None:
        rotation = (0.0, 0.0, math.sin(yaw / 2.0), math.cos(yaw / 2.0))
    p = Pose()
    p.translation[:] = (x, y, z)
    p.rotation[:] = tuple(rotation)
    return p


IDENTITY = (0.0, 0.0, 0.0, 1.0)


# --- perception -> planner ----------------------------------------------------------------
class ObservedObject(ctypes.Structure):
    _fields_ = [
        ("name", NameBytes),
        ("concept", NameBytes),
        ("pose", Pose),
        ("size", ctypes.c_double * 2),  # footprint width (object x), depth (object y), metres
    ]

    @staticmethod
    def type_name() -> str:
        return "spatula_ObservedObject_v1"


class Observation(ctypes.Structure):
    _fields_ = [
        ("fingerprint", ctypes.c_uint64),
        ("seq", ctypes.c_uint64),
        ("capture_ns", ctypes.c_uint64),
        ("support", NameBytes),
        ("frame", ctypes.c_uint32),  # FRAME_SUPPORT or FRAME_ROBOT
        ("n_objects", ctypes.c_uint32),
        ("support_in_robot", Pose),
        ("objects", ObservedObject * MAX_OBJECTS),
    ]

    @staticmethod
    def type_name() -> str:
        return "spatula_Observation_v1"

    def push(self, obj: ObservedObject) -> None:
        if self.n_objects >= MAX_OBJECTS:
            raise ValueError(f"more than {MAX_OBJECTS} objects")
        self.objects[self.n_objects] = obj
        self.n_objects += 1


def make_object(name: str, concept: str, pose: Pose, width: float, depth: float):
    o = ObservedObject()
    o.name = make_name(name)
    o.concept = make_name(concept)
    o.pose = pose
    o.size[:] = (width, depth)
    return o


# --- client -> planner --------------------------------------------------------------------
class GoalRequest(ctypes.Structure):
    _fields_ = [
        ("fingerprint", ctypes.c_uint64),
        ("id", ctypes.c_uint64),
        ("seq", ctypes.c_uint64),  # one more per request this publisher sends
        ("op", ctypes.c_uint32),  # GOAL_ADD or GOAL_WITHDRAW
        ("n_args", ctypes.c_uint32),
        ("predicate", NameBytes),
        ("args", NameBytes * MAX_ARGS),
    ]

    @staticmethod
    def type_name() -> str:
        return "spatula_GoalRequest_v2"


def make_goal(fingerprint: int, id: int, predicate: str, args, seq: int = 0) -> GoalRequest:
    """A request to add predicate(args...); `seq` is the sender's sequence number."""
    if len(args) > MAX_ARGS:
        raise ValueError(f"more than {MAX_ARGS} args")
    g = GoalRequest(fingerprint=fingerprint, id=id, seq=seq, op=GOAL_ADD, n_args=len(args))
    g.predicate = make_name(predicate)
    for i, a in enumerate(args):
        g.args[i] = make_name(a)
    return g


# --- planner -> control -------------------------------------------------------------------
class PlannedAction(ctypes.Structure):
    _fields_ = [
        ("name", NameBytes),
        ("args", NameBytes * MAX_ARGS),
        ("n_args", ctypes.c_uint32),
        ("has_placement", ctypes.c_uint32),
        ("start", ctypes.c_int64 * 2),
        ("end", ctypes.c_int64 * 2),
        ("scheduled", ctypes.c_int64 * 2),
        ("support", NameBytes),
        ("rect", ctypes.c_int64 * 4),  # x1, x2, y1, y2 on the support, domain units
        ("target_in_robot", Pose),
    ]

    @staticmethod
    def type_name() -> str:
        return "spatula_PlannedAction_v1"


class PlanMessage(ctypes.Structure):
    _fields_ = [
        ("fingerprint", ctypes.c_uint64),
        ("plan_id", ctypes.c_uint64),
        ("observation_seq", ctypes.c_uint64),
        ("n_actions", ctypes.c_uint32),
        ("_pad", ctypes.c_uint32),
        ("incarnation", ctypes.c_uint64),  # drawn at the planner's start
        ("actions", PlannedAction * MAX_ACTIONS),
    ]

    @staticmethod
    def type_name() -> str:
        return "spatula_PlanMessage_v2"


# --- control -> planner -------------------------------------------------------------------
class ActionFeedback(ctypes.Structure):
    _fields_ = [
        ("fingerprint", ctypes.c_uint64),
        ("incarnation", ctypes.c_uint64),  # of the planner that made the plan
        ("plan_id", ctypes.c_uint64),
        ("seq", ctypes.c_uint64),  # one more per feedback this publisher sends
        ("action", ctypes.c_uint32),
        ("kind", ctypes.c_uint32),  # FEEDBACK_*
        ("time", ctypes.c_int64),
        ("stamp_ns", ctypes.c_uint64),
    ]

    @staticmethod
    def type_name() -> str:
        return "spatula_ActionFeedback_v3"


# --- planner status -----------------------------------------------------------------------
class PlannerStatus(ctypes.Structure):
    _fields_ = [
        ("fingerprint", ctypes.c_uint64),
        ("seq", ctypes.c_uint64),
        ("state", ctypes.c_uint32),  # STATE_*
        ("next_action", ctypes.c_uint32),  # first action of plan_id not done yet
        ("plan_id", ctypes.c_uint64),
        ("last_latency_us", ctypes.c_uint64),
        ("last_planning_us", ctypes.c_uint64),
        ("observations", ctypes.c_uint64),
        ("replans", ctypes.c_uint64),
        ("plans_kept", ctypes.c_uint64),
        ("rejected", ctypes.c_uint64),
        ("incarnation", ctypes.c_uint64),  # as the planner's plans carry it
        ("dropped", ctypes.c_uint64),  # messages lost in transport (sequence gaps)
        ("out_of_order", ctypes.c_uint64),  # sequence numbers that went back or repeated
        ("stale", ctypes.c_uint64),  # observations refused as captured too early
        ("clock_skew_us", ctypes.c_int64),  # planner's clock ahead of perception's
        ("control", ctypes.c_uint32),  # 0 never seen, 1 alive, 2 gone
        ("recorder_dropped", ctypes.c_uint32),
        ("latency_p50_us", ctypes.c_uint64),  # observation -> plan, last latency_plans plans
        ("latency_p99_us", ctypes.c_uint64),  # nearest-rank percentiles
        ("latency_plans", ctypes.c_uint32),  # the last 100 plans, or all if fewer
        ("search_permille", ctypes.c_uint32),  # sum of search / sum of latency, per mille
        ("last_reason", ctypes.c_uint8 * REASON_LEN),
    ]

    @staticmethod
    def type_name() -> str:
        return "spatula_PlannerStatus_v5"


MESSAGES = (Observation, GoalRequest, PlanMessage, ActionFeedback, PlannerStatus)
