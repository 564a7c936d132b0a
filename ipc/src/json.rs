//! The messages as JSON, and back: one form for every tool that shows them (the Zenoh bridge,
//! the flight recorder, `spatula replay`).
//!
//! Every `*_json` function takes a message that passed its `validate`; names that would not
//! decode are written lossily rather than refused (see [`Name`]'s `Display`).
//!
//! * [`plan_json`] follows the shape of `spatula plan --json` (see the CLI spec) as far as a
//!   [`PlanMessage`] carries it: `status`, `plan_id`, `incarnation`, `observation_seq`,
//!   `actions` (`id` `a1`.., `name`, `args`, `start`/`end` bounds), `schedule`, `placements`
//!   (one per action that places an object: `action`, `object`, `support`, `x1 x2 y1 y2`,
//!   `moved`, and the `target` pose in the robot frame). It has no `fluents`, `horizon`,
//!   `uses` or `stats`: the message does not carry them.
//! * [`status_json`], [`observation_json`], [`feedback_json`], [`goal_json`]: one object per
//!   message.
//! * [`observation_from_json`], [`feedback_from_json`], [`goal_from_json`]: the inputs back
//!   from their JSON (the recorder's replay reads them so), stamped with a fingerprint. Goals
//!   are `{"id": 7, "op": "add", "predicate": "on", "args": ["cup1", "table1"]}` or
//!   `{"id": 7, "op": "withdraw"}`, with an optional `seq`.

use serde::Deserialize;
use serde_json::{json, Map, Value};

use crate::{
    ActionFeedback, FeedbackKind, Frame, GoalOp, GoalRequest, MessageError, Name, Observation,
    ObservedObject, PlanMessage, PlannerState, PlannerStatus, Pose,
};

/// Why a JSON form could not be read back into a message.
#[derive(Debug, thiserror::Error)]
pub enum JsonError {
    /// Not the expected JSON shape.
    #[error("not the JSON form of the message: {0}")]
    Json(#[from] serde_json::Error),
    /// A goal's `op` is neither `add` nor `withdraw`.
    #[error("unknown op {0:?}: expected \"add\" or \"withdraw\"")]
    BadOp(String),
    /// An `add` without a predicate.
    #[error("an \"add\" needs a \"predicate\"")]
    MissingPredicate,
    /// A field names a value the message has no code for.
    #[error("unknown {field} {value:?}")]
    BadValue {
        /// The field.
        field: &'static str,
        /// What it said.
        value: String,
    },
    /// A name is too long or has a NUL, or there are too many of something.
    #[error("{0}")]
    Message(#[from] MessageError),
}

/// `{"translation": [x, y, z], "rotation": [x, y, z, w]}`.
pub fn pose_json(p: &Pose) -> Value {
    json!({"translation": p.translation, "rotation": p.rotation})
}

fn names(ns: &[Name]) -> Vec<String> {
    ns.iter().map(Name::to_string).collect()
}

/// The id of action `index` (0-based) of a plan: `a1`, `a2`, ... as in `spatula plan --json`.
pub fn action_id(index: usize) -> String {
    format!("a{}", index + 1)
}

/// A plan (see the [module docs](self)).
pub fn plan_json(p: &PlanMessage) -> Value {
    let mut actions = Vec::new();
    let mut schedule = Map::new();
    let mut placements = Vec::new();
    for (i, a) in p.actions().iter().enumerate() {
        let id = action_id(i);
        actions.push(json!({
            "id": id,
            "name": a.name.to_string(),
            "args": names(a.args()),
            "start": a.start,
            "end": a.end,
        }));
        schedule.insert(
            id.clone(),
            json!({"start": a.scheduled[0], "end": a.scheduled[1]}),
        );
        if a.has_placement == 1 {
            let [x1, x2, y1, y2] = a.rect;
            placements.push(json!({
                "action": id,
                "object": a.args().first().map(Name::to_string),
                "support": a.support.to_string(),
                "x1": x1, "x2": x2, "y1": y1, "y2": y2,
                "moved": true,
                "target": pose_json(&a.target_in_robot),
            }));
        }
    }
    json!({
        "status": "plan",
        "plan_id": p.plan_id,
        "incarnation": p.incarnation,
        "observation_seq": p.observation_seq,
        "actions": actions,
        "schedule": schedule,
        "placements": placements,
    })
}

/// The name of a planner state: `idle`, `planning`, `executing`, `done`, `infeasible`.
pub fn state_name(s: PlannerState) -> &'static str {
    match s {
        PlannerState::Idle => "idle",
        PlannerState::Planning => "planning",
        PlannerState::Executing => "executing",
        PlannerState::Done => "done",
        PlannerState::Infeasible => "infeasible",
    }
}

/// A status: `seq`, `state` (by name), `plan_id`, `incarnation` (the planner's, as its plans
/// carry it), `next_action` (the index of the plan's first action not reported done), the
/// counters (`observations`, `replans`,
/// `plans_kept`, `rejected`, `dropped`, `out_of_order`, `recorder_dropped`),
/// `last_latency_us`, `last_planning_us`, the latency over the last plans (`latency_p50_us`,
/// `latency_p99_us`, `latency_plans`, `search_permille`; see [`PlannerStatus`]),
/// `last_reason`.
pub fn status_json(s: &PlannerStatus) -> Value {
    let state = s.state().map_or("unknown", state_name);
    let reason = match s.last_reason.as_str() {
        Ok(r) => r.to_string(),
        Err(_) => String::from_utf8_lossy(&s.last_reason.0)
            .trim_end_matches('\0')
            .to_string(),
    };
    json!({
        "seq": s.seq,
        "state": state,
        "plan_id": s.plan_id,
        "incarnation": s.incarnation,
        "next_action": s.next_action,
        "observations": s.observations,
        "replans": s.replans,
        "plans_kept": s.plans_kept,
        "rejected": s.rejected,
        "dropped": s.dropped,
        "out_of_order": s.out_of_order,
        "recorder_dropped": s.recorder_dropped,
        "last_latency_us": s.last_latency_us,
        "last_planning_us": s.last_planning_us,
        "latency_p50_us": s.latency_p50_us,
        "latency_p99_us": s.latency_p99_us,
        "latency_plans": s.latency_plans,
        "search_permille": s.search_permille,
        "last_reason": reason,
    })
}

/// An observation: `seq`, `capture_ns`, `support`, `frame` (`support` or `robot`),
/// `support_in_robot` (a pose, or `null` when unknown), `objects` (`name`, `concept`, `pose`,
/// `size` `[width, depth]` in metres).
pub fn observation_json(o: &Observation) -> Value {
    let frame = match o.frame() {
        Ok(Frame::Support) => "support",
        Ok(Frame::Robot) => "robot",
        Err(_) => "unknown",
    };
    let objects: Vec<Value> = o
        .objects()
        .iter()
        .map(|x| {
            json!({
                "name": x.name.to_string(),
                "concept": x.concept.to_string(),
                "pose": pose_json(&x.pose),
                "size": x.size,
            })
        })
        .collect();
    json!({
        "seq": o.seq,
        "capture_ns": o.capture_ns,
        "support": o.support.to_string(),
        "frame": frame,
        "support_in_robot": if o.support_in_robot.is_zero() {
            Value::Null
        } else {
            pose_json(&o.support_in_robot)
        },
        "objects": objects,
    })
}

/// Action feedback: `incarnation`, `plan_id`, `seq`, `action` (index in the plan), `action_id` (`a1`..), `kind`
/// (`started`, `succeeded`, `failed`), `time` (plan ticks), `stamp_ns`.
pub fn feedback_json(f: &ActionFeedback) -> Value {
    let kind = match f.kind() {
        Ok(FeedbackKind::Started) => "started",
        Ok(FeedbackKind::Succeeded) => "succeeded",
        Ok(FeedbackKind::Failed) => "failed",
        Err(_) => "unknown",
    };
    json!({
        "incarnation": f.incarnation,
        "plan_id": f.plan_id,
        "seq": f.seq,
        "action": f.action,
        "action_id": action_id(f.action as usize),
        "kind": kind,
        "time": f.time,
        "stamp_ns": f.stamp_ns,
    })
}

/// A goal request: `id`, `op` (`add` or `withdraw`), `predicate` and `args` (for `add`),
/// `seq` (the form [`goal_from_json`] reads).
pub fn goal_json(g: &GoalRequest) -> Value {
    match g.op() {
        Ok(GoalOp::Add) => json!({
            "id": g.id,
            "op": "add",
            "predicate": g.predicate.to_string(),
            "args": names(g.args()),
            "seq": g.seq,
        }),
        Ok(GoalOp::Withdraw) => json!({"id": g.id, "op": "withdraw", "seq": g.seq}),
        Err(_) => json!({"id": g.id, "op": "unknown", "seq": g.seq}),
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct GoalForm {
    id: u64,
    op: String,
    #[serde(default)]
    predicate: Option<String>,
    #[serde(default)]
    args: Vec<String>,
    #[serde(default)]
    seq: u64,
}

/// A goal request from its JSON (see the [module docs](self)), stamped with `fingerprint`.
/// Whether the domain has such a goal is for the planner to check.
///
/// # Errors
/// [`JsonError`] saying what is wrong.
pub fn goal_from_json(value: Value, fingerprint: u64) -> Result<GoalRequest, JsonError> {
    let g: GoalForm = serde_json::from_value(value)?;
    let request = match g.op.as_str() {
        "withdraw" => GoalRequest::withdraw(fingerprint, g.id),
        "add" => {
            let predicate = g.predicate.ok_or(JsonError::MissingPredicate)?;
            let args = g
                .args
                .iter()
                .map(|a| Name::new(a))
                .collect::<Result<Vec<Name>, _>>()?;
            GoalRequest::add(fingerprint, g.id, Name::new(&predicate)?, &args)?
        }
        other => return Err(JsonError::BadOp(other.to_string())),
    };
    Ok(request.with_seq(g.seq))
}

/// A pose as [`pose_json`] writes it.
#[derive(Deserialize)]
pub struct PoseForm {
    /// Translation, m.
    pub translation: [f64; 3],
    /// Rotation, a quaternion `[x, y, z, w]`.
    pub rotation: [f64; 4],
}

impl PoseForm {
    /// Rotation about z (the quaternion's yaw), radians.
    pub fn yaw(&self) -> f64 {
        let [x, y, z, w] = self.rotation;
        (2.0 * (w * z + x * y)).atan2(1.0 - 2.0 * (y * y + z * z))
    }
}

impl From<PoseForm> for Pose {
    fn from(p: PoseForm) -> Pose {
        Pose {
            translation: p.translation,
            rotation: p.rotation,
        }
    }
}

/// One object of an observation as [`observation_json`] writes it.
#[derive(Deserialize)]
pub struct ObjectForm {
    /// Its name.
    pub name: String,
    /// Its concept.
    pub concept: String,
    /// Its pose, in the observation's frame.
    pub pose: PoseForm,
    /// Width and depth, m.
    pub size: [f64; 2],
}

/// An observation as [`observation_json`] writes it: what [`observation_from_json`] and any
/// other reader of the bridge's JSON read it into.
#[derive(Deserialize)]
pub struct ObservationForm {
    /// Its sequence number.
    pub seq: u64,
    /// When it was captured, ns.
    pub capture_ns: u64,
    /// The support seen.
    pub support: String,
    /// `"support"` or `"robot"`.
    pub frame: String,
    /// The support's pose in the robot frame, for a robot-frame observation.
    pub support_in_robot: Option<PoseForm>,
    /// What stands on it.
    pub objects: Vec<ObjectForm>,
}

/// An observation from its JSON ([`observation_json`]), stamped with `fingerprint`.
///
/// # Errors
/// [`JsonError`] saying what is wrong.
pub fn observation_from_json(value: Value, fingerprint: u64) -> Result<Observation, JsonError> {
    let o: ObservationForm = serde_json::from_value(value)?;
    let mut msg = Observation::new(fingerprint, o.seq, o.capture_ns, Name::new(&o.support)?);
    msg.frame = match o.frame.as_str() {
        "support" => Frame::Support as u32,
        "robot" => Frame::Robot as u32,
        other => {
            return Err(JsonError::BadValue {
                field: "frame",
                value: other.into(),
            })
        }
    };
    if let Some(p) = o.support_in_robot {
        msg.support_in_robot = p.into();
    }
    for x in o.objects {
        let [width, depth] = x.size;
        msg.push(ObservedObject::new(
            Name::new(&x.name)?,
            Name::new(&x.concept)?,
            x.pose.into(),
            width,
            depth,
        ))?;
    }
    Ok(msg)
}

#[derive(Deserialize)]
struct FeedbackForm {
    incarnation: u64,
    plan_id: u64,
    seq: u64,
    action: u32,
    kind: String,
    time: i64,
    stamp_ns: u64,
}

/// Action feedback from its JSON ([`feedback_json`]; `action_id` is ignored), stamped with
/// `fingerprint`.
///
/// # Errors
/// [`JsonError`] saying what is wrong.
pub fn feedback_from_json(value: Value, fingerprint: u64) -> Result<ActionFeedback, JsonError> {
    let mut value = value;
    if let Some(m) = value.as_object_mut() {
        m.remove("action_id");
    }
    let f: FeedbackForm = serde_json::from_value(value)?;
    let kind = match f.kind.as_str() {
        "started" => FeedbackKind::Started,
        "succeeded" => FeedbackKind::Succeeded,
        "failed" => FeedbackKind::Failed,
        other => {
            return Err(JsonError::BadValue {
                field: "kind",
                value: other.into(),
            })
        }
    };
    let msg = ActionFeedback::new(
        fingerprint,
        f.incarnation,
        f.plan_id,
        f.action,
        kind,
        f.time,
        f.stamp_ns,
    );
    Ok(msg.with_seq(f.seq))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::PlannedAction;

    const FP: u64 = 0xfeed;

    fn name(s: &str) -> Name {
        Name::new(s).unwrap()
    }

    fn plan() -> PlanMessage {
        let mut p = PlanMessage::new(FP, 3, 7);
        p.push(PlannedAction::new(name("pick"), &[name("cup1")], [0, 5], [2, 9], [0, 2]).unwrap())
            .unwrap();
        p.push(
            PlannedAction::new(
                name("place"),
                &[name("cup1"), name("table1")],
                [2, 10],
                [4, 20],
                [2, 4],
            )
            .unwrap()
            .with_placement(
                name("table1"),
                [27, 33, 14, 20],
                Pose::from_xyz_yaw(0.9, -0.13, 0.7, 0.0),
            ),
        )
        .unwrap();
        p
    }

    #[test]
    fn plan_follows_the_cli_shape() {
        let p = plan();
        p.validate(FP).unwrap();
        let j = plan_json(&p);
        assert_eq!(j["status"], "plan");
        assert_eq!(j["plan_id"], 3);
        assert_eq!(j["observation_seq"], 7);
        assert_eq!(
            j["actions"],
            json!([
                {"id": "a1", "name": "pick", "args": ["cup1"], "start": [0, 5], "end": [2, 9]},
                {"id": "a2", "name": "place", "args": ["cup1", "table1"], "start": [2, 10], "end": [4, 20]},
            ])
        );
        assert_eq!(
            j["schedule"],
            json!({"a1": {"start": 0, "end": 2}, "a2": {"start": 2, "end": 4}})
        );
        let pl = &j["placements"];
        assert_eq!(pl.as_array().map(Vec::len), Some(1));
        assert_eq!(pl[0]["action"], "a2");
        assert_eq!(pl[0]["object"], "cup1");
        assert_eq!(pl[0]["support"], "table1");
        assert_eq!(
            (&pl[0]["x1"], &pl[0]["x2"], &pl[0]["y1"], &pl[0]["y2"]),
            (&json!(27), &json!(33), &json!(14), &json!(20))
        );
        assert_eq!(pl[0]["target"]["translation"], json!([0.9, -0.13, 0.7]));
        assert_eq!(pl[0]["target"]["rotation"], json!([0.0, 0.0, 0.0, 1.0]));

        let empty = plan_json(&PlanMessage::new(FP, 4, 8));
        assert_eq!(empty["actions"], json!([]));
        assert_eq!(empty["schedule"], json!({}));
    }

    #[test]
    fn status() {
        let mut s = PlannerStatus::new(FP, 9, PlannerState::Executing);
        s.plan_id = 3;
        s.observations = 100;
        s.replans = 4;
        s.plans_kept = 96;
        s.rejected = 1;
        s.dropped = 70;
        s.out_of_order = 2;
        s.last_latency_us = 1500;
        s.last_planning_us = 1200;
        s.latency_p50_us = 1400;
        s.latency_p99_us = 2600;
        s.latency_plans = 100;
        s.search_permille = 800;
        s.set_reason("kept plan 3");
        assert_eq!(
            status_json(&s),
            json!({"seq": 9, "state": "executing", "plan_id": 3, "incarnation": 0,
                   "next_action": 0, "observations": 100,
                   "replans": 4, "plans_kept": 96, "rejected": 1, "dropped": 70,
                   "out_of_order": 2, "recorder_dropped": 0, "last_latency_us": 1500,
                   "last_planning_us": 1200, "latency_p50_us": 1400, "latency_p99_us": 2600,
                   "latency_plans": 100, "search_permille": 800,
                   "last_reason": "kept plan 3"})
        );
        for (st, n) in [
            (PlannerState::Idle, "idle"),
            (PlannerState::Planning, "planning"),
            (PlannerState::Done, "done"),
            (PlannerState::Infeasible, "infeasible"),
        ] {
            assert_eq!(status_json(&PlannerStatus::new(FP, 1, st))["state"], n);
        }
    }

    #[test]
    fn observation_and_feedback() {
        let mut o = Observation::new(FP, 12, 99, name("table1"));
        o.push(ObservedObject::new(
            name("fork1"),
            name("fork"),
            Pose::from_xyz_yaw(0.26, 0.18, 0.0, 0.0),
            0.04,
            0.16,
        ))
        .unwrap();
        let j = observation_json(&o);
        assert_eq!(j["seq"], 12);
        assert_eq!(j["support"], "table1");
        assert_eq!(j["frame"], "support");
        assert_eq!(j["support_in_robot"], Value::Null);
        assert_eq!(j["objects"][0]["name"], "fork1");
        assert_eq!(j["objects"][0]["concept"], "fork");
        assert_eq!(j["objects"][0]["size"], json!([0.04, 0.16]));
        assert_eq!(
            j["objects"][0]["pose"]["translation"],
            json!([0.26, 0.18, 0.0])
        );
        o.frame = 1;
        o.support_in_robot = Pose::from_xyz_yaw(0.6, -0.3, 0.7, 0.0);
        let j = observation_json(&o);
        assert_eq!(j["frame"], "robot");
        assert_eq!(
            j["support_in_robot"]["translation"],
            json!([0.6, -0.3, 0.7])
        );

        let f = ActionFeedback::new(FP, 9, 3, 1, FeedbackKind::Failed, 17, 5);
        assert_eq!(
            feedback_json(&f),
            json!({"incarnation": 9, "plan_id": 3, "seq": 0, "action": 1, "action_id": "a2",
                   "kind": "failed", "time": 17, "stamp_ns": 5})
        );
    }

    #[test]
    fn inputs_read_back_from_their_json() {
        let mut o = Observation::new(FP, 12, 99, name("table1"));
        o.frame = 1;
        o.support_in_robot = Pose::from_xyz_yaw(0.6, -0.3, 0.7, 0.1);
        o.push(ObservedObject::new(
            name("fork1"),
            name("fork"),
            Pose::from_xyz_yaw(0.26, 0.18, 0.0, 0.3),
            0.04,
            0.16,
        ))
        .unwrap();
        let back = observation_from_json(observation_json(&o), FP).unwrap();
        assert_eq!(bytemuck::bytes_of(&back), bytemuck::bytes_of(&o));

        let f = ActionFeedback::new(FP, 9, 3, 1, FeedbackKind::Succeeded, 17, 5).with_seq(4);
        let back = feedback_from_json(feedback_json(&f), FP).unwrap();
        assert_eq!(bytemuck::bytes_of(&back), bytemuck::bytes_of(&f));

        let g = GoalRequest::add(FP, 7, name("on"), &[name("cup1"), name("table1")])
            .unwrap()
            .with_seq(2);
        let back = goal_from_json(goal_json(&g), FP).unwrap();
        assert_eq!(bytemuck::bytes_of(&back), bytemuck::bytes_of(&g));
        let w = GoalRequest::withdraw(FP, 7).with_seq(3);
        let back = goal_from_json(goal_json(&w), FP).unwrap();
        assert_eq!(bytemuck::bytes_of(&back), bytemuck::bytes_of(&w));

        let bad = json!({"id": 1, "op": "replace"});
        assert!(matches!(goal_from_json(bad, FP), Err(JsonError::BadOp(_))));
    }
}
