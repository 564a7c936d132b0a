//! The recording's channels, and the JSON Schema of each: the envelope the recorder writes
//! (`record`, `t_ns`, and per kind the verdict or the step) around the message's JSON form
//! ([`crate::json`]), so that any MCAP reader can decode every message.

use serde_json::{json, Value};

/// A channel of the recording.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Channel {
    /// Observations taken in.
    Observation,
    /// Goal requests taken in.
    Goal,
    /// Action feedback taken in.
    Feedback,
    /// Plans published.
    Plan,
    /// Status published.
    Status,
    /// The session's steps.
    Session,
    /// The tables for Foxglove's 3D panel (`foxglove.SceneUpdate`).
    Scene,
}

impl Channel {
    /// Every channel, in the order they are declared in a file.
    pub const ALL: [Channel; 7] = [
        Channel::Observation,
        Channel::Goal,
        Channel::Feedback,
        Channel::Plan,
        Channel::Status,
        Channel::Session,
        Channel::Scene,
    ];

    /// The last part of its topic.
    pub fn suffix(self) -> &'static str {
        match self {
            Channel::Observation => "observation",
            Channel::Goal => "goal",
            Channel::Feedback => "feedback",
            Channel::Plan => "plan",
            Channel::Status => "status",
            Channel::Session => "session",
            Channel::Scene => "scene",
        }
    }

    /// Its topic for `robot`: `/spatula/<robot>/<suffix>`.
    pub fn topic(self, robot: &str) -> String {
        format!("/spatula/{robot}/{}", self.suffix())
    }

    /// The channel of a topic, whatever the robot.
    pub fn of_topic(topic: &str) -> Option<Channel> {
        let suffix = topic.rsplit('/').next()?;
        Channel::ALL.into_iter().find(|c| c.suffix() == suffix)
    }

    /// The name of its schema.
    pub fn schema_name(self) -> &'static str {
        match self {
            Channel::Observation => "spatula.ObservationRecord",
            Channel::Goal => "spatula.GoalRecord",
            Channel::Feedback => "spatula.FeedbackRecord",
            Channel::Plan => "spatula.PlanRecord",
            Channel::Status => "spatula.StatusRecord",
            Channel::Session => "spatula.SessionRecord",
            Channel::Scene => "foxglove.SceneUpdate",
        }
    }

    /// Its JSON Schema.
    pub fn schema(self) -> Value {
        match self {
            Channel::Observation => input(self, observation()),
            Channel::Goal => input(self, goal()),
            Channel::Feedback => input(self, feedback()),
            Channel::Plan => output(self, plan()),
            Channel::Status => output(self, status()),
            Channel::Session => session(),
            Channel::Scene => super::scene::schema(),
        }
    }
}

const U64: &str = "integer";

fn object(props: Value, required: &[&str]) -> Value {
    json!({"type": "object", "properties": props, "required": required})
}

fn strings() -> Value {
    json!({"type": "array", "items": {"type": "string"}})
}

fn numbers(n: usize) -> Value {
    json!({"type": "array", "items": {"type": "number"}, "minItems": n, "maxItems": n})
}

fn integers(n: usize) -> Value {
    json!({"type": "array", "items": {"type": "integer"}, "minItems": n, "maxItems": n})
}

fn pose() -> Value {
    object(
        json!({"translation": numbers(3), "rotation": numbers(4)}),
        &["translation", "rotation"],
    )
}

/// Every record's own fields.
fn envelope(
    channel: Channel,
    mut props: serde_json::Map<String, Value>,
    required: &[&str],
) -> Value {
    props.insert(
        "record".into(),
        json!({"type": U64, "description": "the record's number, in the order the planner made them (a gap is a record dropped)"}),
    );
    props.insert(
        "t_ns".into(),
        json!({"type": U64, "description": "when, on the planner's clock, ns since the Unix epoch"}),
    );
    let mut all = vec!["record", "t_ns"];
    all.extend_from_slice(required);
    let mut schema = object(Value::Object(props), &all);
    schema["title"] = json!(channel.schema_name());
    schema["$schema"] = json!("https://json-schema.org/draft/2020-12/schema");
    schema
}

fn input(channel: Channel, message: Value) -> Value {
    let props = json!({
        "publisher": {"type": "string", "description": "the publisher's iceoryx2 port id, hex"},
        "accepted": {"type": "boolean", "description": "whether the planner's reader took it in"},
        "refused": {"type": ["string", "null"], "description": "why it was refused"},
        "message": message,
    });
    let Value::Object(props) = props else {
        unreachable!("a literal object")
    };
    envelope(
        channel,
        props,
        &["publisher", "accepted", "refused", "message"],
    )
}

fn output(channel: Channel, message: Value) -> Value {
    let mut props = serde_json::Map::new();
    props.insert("message".into(), message);
    envelope(channel, props, &["message"])
}

fn session() -> Value {
    let props = json!({
        "event": {"enum": ["apply", "resume", "run", "finish", "control", "expire", "restore"],
                  "description": "apply/resume: the inputs recorded since the last step, as one batch; run/finish: a planning run; control: a look at control's node; expire: a watchdog; restore: a journal taken over"},
        "cancelled": {"type": "boolean", "description": "finish: the run was cancelled"},
        "alive": {"type": "boolean", "description": "control: control was seen alive"},
    });
    let Value::Object(props) = props else {
        unreachable!("a literal object")
    };
    envelope(Channel::Session, props, &["event"])
}

fn observation() -> Value {
    let item = object(
        json!({"name": {"type": "string"}, "concept": {"type": "string"}, "pose": pose(), "size": numbers(2)}),
        &["name", "concept", "pose", "size"],
    );
    object(
        json!({
            "seq": {"type": U64}, "capture_ns": {"type": U64}, "support": {"type": "string"},
            "frame": {"enum": ["support", "robot", "unknown"]},
            "support_in_robot": {"oneOf": [pose(), {"type": "null"}]},
            "objects": {"type": "array", "items": item},
        }),
        &[
            "seq",
            "capture_ns",
            "support",
            "frame",
            "support_in_robot",
            "objects",
        ],
    )
}

fn goal() -> Value {
    object(
        json!({
            "id": {"type": U64}, "op": {"enum": ["add", "withdraw", "unknown"]},
            "predicate": {"type": "string"}, "args": strings(), "seq": {"type": U64},
        }),
        &["id", "op", "seq"],
    )
}

fn feedback() -> Value {
    object(
        json!({
            "incarnation": {"type": U64}, "plan_id": {"type": U64}, "seq": {"type": U64},
            "action": {"type": U64}, "action_id": {"type": "string"},
            "kind": {"enum": ["started", "succeeded", "failed", "unknown"]},
            "time": {"type": "integer"}, "stamp_ns": {"type": U64},
        }),
        &[
            "incarnation",
            "plan_id",
            "seq",
            "action",
            "kind",
            "time",
            "stamp_ns",
        ],
    )
}

fn plan() -> Value {
    let action = object(
        json!({"id": {"type": "string"}, "name": {"type": "string"}, "args": strings(),
               "start": integers(2), "end": integers(2)}),
        &["id", "name", "args", "start", "end"],
    );
    let placement = object(
        json!({"action": {"type": "string"}, "object": {"type": ["string", "null"]},
               "support": {"type": "string"}, "x1": {"type": "integer"}, "x2": {"type": "integer"},
               "y1": {"type": "integer"}, "y2": {"type": "integer"}, "moved": {"type": "boolean"},
               "target": pose()}),
        &["action", "support", "x1", "x2", "y1", "y2", "target"],
    );
    object(
        json!({
            "status": {"const": "plan"}, "plan_id": {"type": U64}, "incarnation": {"type": U64},
            "observation_seq": {"type": U64},
            "actions": {"type": "array", "items": action},
            "schedule": {"type": "object", "additionalProperties": object(
                json!({"start": {"type": "integer"}, "end": {"type": "integer"}}), &["start", "end"])},
            "placements": {"type": "array", "items": placement},
        }),
        &[
            "status",
            "plan_id",
            "observation_seq",
            "actions",
            "schedule",
            "placements",
        ],
    )
}

fn status() -> Value {
    let counters = [
        "seq",
        "plan_id",
        "incarnation",
        "next_action",
        "observations",
        "replans",
        "plans_kept",
        "rejected",
        "dropped",
        "out_of_order",
        "recorder_dropped",
        "last_latency_us",
        "last_planning_us",
        "latency_p50_us",
        "latency_p99_us",
        "latency_plans",
        "search_permille",
    ];
    let mut props = serde_json::Map::new();
    for c in counters {
        props.insert(c.into(), json!({"type": U64}));
    }
    props.insert(
        "state".into(),
        json!({"enum": ["idle", "planning", "executing", "done", "infeasible", "unknown"]}),
    );
    props.insert("last_reason".into(), json!({"type": "string"}));
    let mut required = counters.to_vec();
    required.extend(["state", "last_reason"]);
    object(Value::Object(props), &required)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_channel_has_a_titled_schema_and_a_topic() {
        for c in Channel::ALL {
            let s = c.schema();
            assert_eq!(s["title"], c.schema_name(), "{c:?}");
            assert_eq!(Channel::of_topic(&c.topic("g5")), Some(c));
        }
    }
}
