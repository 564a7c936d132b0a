//! The bridge's JSON messages as the monitor reads them: typed, checked, and reduced to what
//! the page draws. A message that does not have the shape of the bridge's
//! ([`crate::json`]) is refused with a [`BadMessage`] saying why; the fleet shows it on the
//! robot's card.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};
use spatula_ipc::json::ObservationForm;

/// The largest payload read (a plan of the message's 64 actions is a few kB).
pub const MAX_PAYLOAD: usize = 256 * 1024;

/// Why a message from a bridge was not taken.
#[derive(Debug, thiserror::Error)]
pub enum BadMessage {
    /// Larger than [`MAX_PAYLOAD`].
    #[error("{topic}: {len} bytes, more than the {MAX_PAYLOAD} read")]
    TooLarge {
        /// The topic.
        topic: &'static str,
        /// Its size.
        len: usize,
    },
    /// Not JSON, or not the bridge's shape.
    #[error("{topic}: not the bridge's JSON: {source}")]
    Json {
        /// The topic.
        topic: &'static str,
        /// serde's word.
        source: serde_json::Error,
    },
    /// JSON of the right shape that makes no sense (an unknown frame, a pose missing).
    #[error("{topic}: {what}")]
    Meaning {
        /// The topic.
        topic: &'static str,
        /// What is wrong.
        what: String,
    },
}

/// Reads `payload` as `T`, refused if too large or not of the shape.
fn read<T: for<'de> Deserialize<'de>>(
    topic: &'static str,
    payload: &[u8],
) -> Result<T, BadMessage> {
    if payload.len() > MAX_PAYLOAD {
        return Err(BadMessage::TooLarge {
            topic,
            len: payload.len(),
        });
    }
    serde_json::from_slice(payload).map_err(|source| BadMessage::Json { topic, source })
}

/// One action of a plan.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Action {
    /// `a1`, `a2`, ...
    pub id: String,
    /// The operator (`pick`, `place`).
    pub name: String,
    /// Its arguments.
    pub args: Vec<String>,
}

/// When an action is scheduled (plan ticks).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Slot {
    /// Start tick.
    pub start: i64,
    /// End tick.
    pub end: i64,
}

/// Where the plan puts an object (domain units, support frame).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Placement {
    /// The action that puts it there.
    pub action: String,
    /// The object.
    pub object: Option<String>,
    /// The support.
    pub support: String,
    /// Left edge.
    pub x1: i64,
    /// Right edge.
    pub x2: i64,
    /// Near edge.
    pub y1: i64,
    /// Far edge.
    pub y2: i64,
}

/// A plan (`spatula/<robot>/plan`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    /// The planner's id of the plan (from 1 in each incarnation).
    pub plan_id: u64,
    /// The planner's incarnation.
    pub incarnation: u64,
    /// The observation it was made from.
    pub observation_seq: u64,
    /// Its actions, in order.
    pub actions: Vec<Action>,
    /// Each action's scheduled times, by id.
    pub schedule: BTreeMap<String, Slot>,
    /// The objects it places.
    pub placements: Vec<Placement>,
}

/// Reads a plan.
///
/// # Errors
/// [`BadMessage`] if it is not the bridge's plan JSON.
pub fn plan(payload: &[u8]) -> Result<Plan, BadMessage> {
    read("plan", payload)
}

/// A planner status (`spatula/<robot>/status`; the fields of `PlannerStatus` v5).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Status {
    /// Its sequence number.
    pub seq: u64,
    /// `idle`, `planning`, `executing`, `done`, `infeasible`.
    pub state: String,
    /// The current plan.
    pub plan_id: u64,
    /// The planner's incarnation (absent from older bridges).
    #[serde(default)]
    pub incarnation: Option<u64>,
    /// The index of the plan's first action not reported done (absent from older bridges).
    #[serde(default)]
    pub next_action: Option<u32>,
    /// Observations taken.
    pub observations: u64,
    /// Plans made again.
    pub replans: u64,
    /// Observations that kept the plan.
    pub plans_kept: u64,
    /// Messages refused.
    pub rejected: u64,
    /// Messages lost in transport.
    pub dropped: u64,
    /// Messages out of order.
    pub out_of_order: u64,
    /// Observation to plan of the last plan, µs.
    pub last_latency_us: u64,
    /// Planning time of the last plan, µs.
    pub last_planning_us: u64,
    /// Observation → plan, median of the last plans, µs.
    pub latency_p50_us: u64,
    /// Observation → plan, 99th percentile of the last plans, µs.
    pub latency_p99_us: u64,
    /// How many plans those figures are over (at most 100).
    pub latency_plans: u64,
    /// The search's share of that latency, ‰.
    pub search_permille: u64,
    /// Why the last plan was made (or none could be).
    pub last_reason: String,
}

/// Reads a status.
///
/// # Errors
/// [`BadMessage`] if it is not the bridge's status JSON.
pub fn status(payload: &[u8]) -> Result<Status, BadMessage> {
    read("status", payload)
}

/// How an action went, from control's feedback.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Progress {
    /// Started, not ended.
    Started,
    /// Done.
    Succeeded,
    /// Failed.
    Failed,
}

/// Action feedback (`spatula/<robot>/feedback`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Feedback {
    /// The incarnation of the plan's planner.
    pub incarnation: u64,
    /// The plan.
    pub plan_id: u64,
    /// `a1`, ...
    pub action_id: String,
    /// What happened.
    pub kind: Progress,
}

/// Reads feedback.
///
/// # Errors
/// [`BadMessage`] if it is not the bridge's feedback JSON.
pub fn feedback(payload: &[u8]) -> Result<Feedback, BadMessage> {
    read("feedback", payload)
}

/// An object as seen: its rectangle on the support, in metres, support frame (centre ± half
/// its size; the object's own yaw is not drawn).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Seen {
    /// The object.
    pub name: String,
    /// Its concept.
    pub concept: String,
    /// Left edge, m.
    pub x1: f64,
    /// Right edge, m.
    pub x2: f64,
    /// Near edge, m.
    pub y1: f64,
    /// Far edge, m.
    pub y2: f64,
}

/// One support as last observed.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Table {
    /// The support.
    pub support: String,
    /// The observation's sequence number.
    pub seq: u64,
    /// What stands on it.
    pub objects: Vec<Seen>,
}

/// Reads an observation into the support's [`Table`]: poses in the robot frame are brought
/// into the support's with `support_in_robot`.
///
/// # Errors
/// [`BadMessage`] if it is not the bridge's observation JSON, its frame is unknown, or a
/// robot-frame observation has no `support_in_robot`.
pub fn observation(payload: &[u8]) -> Result<Table, BadMessage> {
    let o: ObservationForm = read("observation", payload)?;
    let meaning = |what: String| BadMessage::Meaning {
        topic: "observation",
        what,
    };
    let to_support: Box<dyn Fn(f64, f64) -> (f64, f64)> = match o.frame.as_str() {
        "support" => Box::new(|x, y| (x, y)),
        "robot" => {
            let s = o.support_in_robot.as_ref().ok_or_else(|| {
                meaning("a robot-frame observation without support_in_robot".into())
            })?;
            let (tx, ty, yaw) = (s.translation[0], s.translation[1], s.yaw());
            let (c, n) = (yaw.cos(), yaw.sin());
            Box::new(move |x, y| {
                let (dx, dy) = (x - tx, y - ty);
                (c * dx + n * dy, -n * dx + c * dy)
            })
        }
        other => return Err(meaning(format!("unknown frame {other:?}"))),
    };
    let mut objects = Vec::with_capacity(o.objects.len());
    for x in &o.objects {
        let [w, d] = x.size;
        let (cx, cy) = to_support(x.pose.translation[0], x.pose.translation[1]);
        if ![w, d, cx, cy].iter().all(|v| v.is_finite()) || w < 0.0 || d < 0.0 {
            return Err(meaning(format!(
                "{}: pose or size is not a finite size",
                x.name
            )));
        }
        objects.push(Seen {
            name: x.name.clone(),
            concept: x.concept.clone(),
            x1: cx - w / 2.0,
            x2: cx + w / 2.0,
            y1: cy - d / 2.0,
            y2: cy + d / 2.0,
        });
    }
    Ok(Table {
        support: o.support,
        seq: o.seq,
        objects,
    })
}

/// The `state` queryable's answer: the last plan and status (either may be `null`) and the
/// bridge's counters.
#[derive(Debug)]
pub struct State {
    /// The last plan.
    pub plan: Option<Plan>,
    /// The last status.
    pub status: Option<Status>,
    /// The bridge's counters, as it sent them.
    pub bridge: Option<serde_json::Value>,
}

#[derive(Deserialize)]
struct StateForm {
    plan: Option<Plan>,
    status: Option<Status>,
    #[serde(default)]
    bridge: Option<serde_json::Value>,
}

/// Reads the `state` answer.
///
/// # Errors
/// [`BadMessage`] if it is not the bridge's state JSON.
pub fn state(payload: &[u8]) -> Result<State, BadMessage> {
    let s: StateForm = read("state", payload)?;
    Ok(State {
        plan: s.plan,
        status: s.status,
        bridge: s.bridge,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn observation_in_either_frame() {
        let obj = |x: f64, y: f64| {
            format!(
                r#"{{"name": "fork1", "concept": "fork", "size": [0.04, 0.16],
                     "pose": {{"translation": [{x}, {y}, 0.0], "rotation": [0, 0, 0, 1]}}}}"#
            )
        };
        let support = format!(
            r#"{{"seq": 3, "capture_ns": 1, "support": "table1", "frame": "support",
                "support_in_robot": null, "objects": [{}]}}"#,
            obj(0.26, 0.18)
        );
        let t = observation(support.as_bytes()).unwrap();
        assert_eq!((t.support.as_str(), t.seq), ("table1", 3));
        let f = &t.objects[0];
        assert!(
            (f.x1 - 0.24).abs() < 1e-9 && (f.y2 - 0.26).abs() < 1e-9,
            "{f:?}"
        );

        // The same fork in the robot frame, the table 60 cm ahead and 30 cm right.
        let robot = format!(
            r#"{{"seq": 4, "capture_ns": 1, "support": "table1", "frame": "robot",
                "support_in_robot": {{"translation": [0.6, -0.3, 0.7], "rotation": [0, 0, 0, 1]}},
                "objects": [{}]}}"#,
            obj(0.86, -0.12)
        );
        let r = observation(robot.as_bytes()).unwrap();
        assert!((r.objects[0].x1 - 0.24).abs() < 1e-9, "{:?}", r.objects[0]);
        assert!((r.objects[0].y1 - 0.10).abs() < 1e-9, "{:?}", r.objects[0]);

        let no_pose = robot.replace(r#""support_in_robot": {"#, r#""x": {"#);
        assert!(matches!(
            observation(no_pose.as_bytes()),
            Err(BadMessage::Meaning { .. })
        ));
        let frame = support.replace(r#""frame": "support""#, r#""frame": "camera""#);
        assert!(matches!(
            observation(frame.as_bytes()),
            Err(BadMessage::Meaning { .. })
        ));
    }

    #[test]
    fn refusals_say_why() {
        assert!(matches!(plan(b"{"), Err(BadMessage::Json { .. })));
        assert!(matches!(
            status(b"{\"seq\": 1}"),
            Err(BadMessage::Json { .. })
        ));
        let big = vec![b' '; MAX_PAYLOAD + 1];
        assert!(matches!(feedback(&big), Err(BadMessage::TooLarge { .. })));
        let e =
            feedback(br#"{"incarnation": 1, "plan_id": 1, "action_id": "a1", "kind": "paused"}"#)
                .unwrap_err();
        assert!(e.to_string().starts_with("feedback: "), "{e}");
    }
}
