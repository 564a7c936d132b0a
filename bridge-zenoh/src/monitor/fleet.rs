//! What the monitor knows of each robot, built from what comes over Zenoh ([`Input`]) and
//! read by the page ([`Fleet::card`]). Pure state: no Zenoh, no clock (times are given), so
//! that it is tested on its own.
//!
//! * A robot appears with its bridge's liveliness token and is marked gone (its last state
//!   kept) when the token goes; it comes back with a new token.
//! * A message that cannot be read becomes an error on the robot's card; nothing else
//!   changes.
//! * Feedback ticks the actions of the plan it names (incarnation and plan id); feedback that
//!   comes before its plan waits for it (a few at most). The status's `next_action` ticks the
//!   actions before it too, so that a monitor started late knows which are done.

use std::collections::{BTreeMap, VecDeque};

use serde::Serialize;

use super::messages::{self, BadMessage, Feedback, Plan, Progress, Status, Table};

/// Errors kept per robot (the latest).
pub const MAX_ERRORS: usize = 8;
/// Feedback kept while waiting for its plan.
const MAX_PENDING: usize = 64;
/// Goal refusals kept per robot (the latest).
pub const MAX_REFUSALS: usize = 8;
/// Tables kept per robot (a robot has a handful of supports; a bridge naming thousands is
/// not believed).
pub const MAX_TABLES: usize = 32;

/// What a bridge puts on one of its keys.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Topic {
    /// `spatula/<robot>/plan`.
    Plan,
    /// `spatula/<robot>/status`.
    Status,
    /// `spatula/<robot>/observation`.
    Observation,
    /// `spatula/<robot>/feedback`.
    Feedback,
    /// `spatula/<robot>/goal_refused`: the bridge's word on a goal it refused.
    GoalRefused,
}

impl Topic {
    /// The topic of a key's last chunk, if it is one the monitor follows.
    pub fn of(chunk: &str) -> Option<Topic> {
        Some(match chunk {
            "plan" => Topic::Plan,
            "status" => Topic::Status,
            "observation" => Topic::Observation,
            "feedback" => Topic::Feedback,
            "goal_refused" => Topic::GoalRefused,
            _ => return None,
        })
    }
}

/// Something that happened on Zenoh.
#[derive(Clone, Debug, PartialEq)]
pub enum Input {
    /// A bridge's liveliness token appeared.
    Alive(String),
    /// A bridge's liveliness token went away.
    Gone(String),
    /// A message on one of a robot's keys.
    Sample {
        /// The robot.
        robot: String,
        /// Which key.
        topic: Topic,
        /// The payload, as it came.
        payload: Vec<u8>,
    },
    /// The answer to the `state` query (or why there was none).
    State {
        /// The robot.
        robot: String,
        /// The payload, or what went wrong.
        answer: Result<Vec<u8>, String>,
    },
}

/// An error shown on a robot's card.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CardError {
    /// When (ms since the Unix epoch).
    pub at_ms: u64,
    /// What.
    pub what: String,
}

/// One robot as the page shows it.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Robot {
    /// Its name (`spatula/<name>/...`).
    pub name: String,
    /// Whether its bridge's liveliness token is there.
    pub alive: bool,
    /// When the token went (ms since the Unix epoch), while it is gone.
    pub gone_at_ms: Option<u64>,
    /// Bumped at every change; the page's updates carry it.
    pub version: u64,
    /// The last plan.
    pub plan: Option<Plan>,
    /// How each action of that plan went, by id.
    pub progress: BTreeMap<String, Progress>,
    /// The action started and not ended, if any.
    pub running: Option<String>,
    /// The last status.
    pub status: Option<Status>,
    /// Each support as last observed, by name.
    pub tables: BTreeMap<String, Table>,
    /// The bridge's counters (from the `state` answer).
    pub bridge: Option<serde_json::Value>,
    /// The latest errors: messages that could not be read, a query that failed.
    pub errors: VecDeque<CardError>,
    /// How many errors there were in all.
    pub error_count: u64,
    /// The latest goals the bridge refused, as it said (JSON).
    pub goal_refusals: VecDeque<serde_json::Value>,
    #[serde(skip)]
    pending: Vec<Feedback>,
}

impl Robot {
    fn new(name: &str) -> Robot {
        Robot {
            name: name.into(),
            ..Robot::default()
        }
    }

    fn error(&mut self, now_ms: u64, what: String) {
        self.error_count += 1;
        if self.errors.len() == MAX_ERRORS {
            self.errors.pop_front();
        }
        self.errors.push_back(CardError {
            at_ms: now_ms,
            what,
        });
    }

    /// Takes a plan, and the feedback that waited for it; returns the first error of that
    /// feedback, if any.
    fn set_plan(&mut self, plan: Plan) -> Result<(), BadMessage> {
        let same = self
            .plan
            .as_ref()
            .is_some_and(|p| (p.incarnation, p.plan_id) == (plan.incarnation, plan.plan_id));
        if !same {
            self.progress.clear();
        }
        self.plan = Some(plan);
        let mut first_error = Ok(());
        for f in std::mem::take(&mut self.pending) {
            if let Err(e) = self.feedback(f) {
                if first_error.is_ok() {
                    first_error = Err(e);
                }
            }
        }
        self.done_by_status();
        self.update_running();
        first_error
    }

    /// Takes feedback; an action the plan it names does not have is an error (the feedback
    /// is not this plan's, whatever its ids say).
    fn feedback(&mut self, f: Feedback) -> Result<(), BadMessage> {
        match &self.plan {
            Some(p) if (p.incarnation, p.plan_id) == (f.incarnation, f.plan_id) => {
                if !p.actions.iter().any(|a| a.id == f.action_id) {
                    return Err(BadMessage::Meaning {
                        topic: "feedback",
                        what: format!(
                            "{} {} of plan {}, which has {} actions",
                            f.action_id,
                            serde_json::to_value(f.kind)
                                .ok()
                                .and_then(|v| v.as_str().map(String::from))
                                .unwrap_or_default(),
                            p.plan_id,
                            p.actions.len()
                        ),
                    });
                }
                let ended = matches!(
                    self.progress.get(&f.action_id),
                    Some(Progress::Succeeded | Progress::Failed)
                );
                // A late "started" does not undo an end.
                if !(ended && f.kind == Progress::Started) {
                    self.progress.insert(f.action_id, f.kind);
                }
            }
            // Feedback on an older plan of the same planner is history. (Incarnations are
            // not ordered: another one's feedback may be ahead of its plan.)
            Some(p) if f.incarnation == p.incarnation && f.plan_id < p.plan_id => {}
            // On a plan not seen yet, it waits.
            _ => {
                if self.pending.len() == MAX_PENDING {
                    self.pending.remove(0);
                }
                self.pending.push(f);
            }
        }
        self.update_running();
        Ok(())
    }

    fn set_status(&mut self, status: Status) {
        self.status = Some(status);
        self.done_by_status();
    }

    /// Ticks the actions that the status says are done (before its `next_action`), if it is
    /// about the plan shown.
    fn done_by_status(&mut self) {
        let (Some(p), Some(s)) = (&self.plan, &self.status) else {
            return;
        };
        let (Some(incarnation), Some(next)) = (s.incarnation, s.next_action) else {
            return;
        };
        if (incarnation, s.plan_id) != (p.incarnation, p.plan_id) {
            return;
        }
        for a in p.actions.iter().take(next as usize) {
            self.progress.insert(a.id.clone(), Progress::Succeeded);
        }
        self.update_running();
    }

    fn update_running(&mut self) {
        self.running = self.plan.as_ref().and_then(|p| {
            p.actions
                .iter()
                .find(|a| self.progress.get(&a.id) == Some(&Progress::Started))
                .map(|a| a.id.clone())
        });
    }

    fn sample(&mut self, topic: Topic, payload: &[u8]) -> Result<(), BadMessage> {
        match topic {
            Topic::Plan => self.set_plan(messages::plan(payload)?)?,
            Topic::Status => self.set_status(messages::status(payload)?),
            Topic::Feedback => self.feedback(messages::feedback(payload)?)?,
            Topic::Observation => {
                let t = messages::observation(payload)?;
                if self.tables.len() >= MAX_TABLES && !self.tables.contains_key(&t.support) {
                    return Err(BadMessage::Meaning {
                        topic: "observation",
                        what: format!("more than {MAX_TABLES} supports; {} not shown", t.support),
                    });
                }
                self.tables.insert(t.support.clone(), t);
            }
            Topic::GoalRefused => {
                let v: serde_json::Value =
                    serde_json::from_slice(payload).map_err(|source| BadMessage::Json {
                        topic: "goal_refused",
                        source,
                    })?;
                if self.goal_refusals.len() == MAX_REFUSALS {
                    self.goal_refusals.pop_front();
                }
                self.goal_refusals.push_back(v);
            }
        }
        Ok(())
    }

    fn state(&mut self, payload: &[u8]) -> Result<(), BadMessage> {
        let s = messages::state(payload)?;
        // What came live is newer than the answer, or as new.
        if let (Some(p), None) = (s.plan, &self.plan) {
            self.set_plan(p)?;
        }
        if let (Some(st), None) = (s.status, &self.status) {
            self.set_status(st);
        }
        if s.bridge.is_some() {
            self.bridge = s.bridge;
        }
        Ok(())
    }
}

/// Every robot seen, by name.
#[derive(Debug, Default)]
pub struct Fleet {
    robots: BTreeMap<String, Robot>,
}

impl Fleet {
    /// No robot yet.
    pub fn new() -> Fleet {
        Fleet::default()
    }

    /// Takes `input` at `now_ms` (ms since the Unix epoch); returns the robot it changed.
    /// A robot name that is not 1–64 of `[A-Za-z0-9_-]` is ignored (`None`).
    pub fn apply(&mut self, input: Input, now_ms: u64) -> Option<&Robot> {
        let name = match &input {
            Input::Alive(n) | Input::Gone(n) => n,
            Input::Sample { robot, .. } | Input::State { robot, .. } => robot,
        };
        if !spatula_ipc::services::is_robot_name(name) {
            return None;
        }
        let name = name.clone();
        let robot = self
            .robots
            .entry(name.clone())
            .or_insert_with(|| Robot::new(&name));
        match input {
            Input::Alive(_) => {
                robot.alive = true;
                robot.gone_at_ms = None;
            }
            Input::Gone(_) => {
                robot.alive = false;
                robot.gone_at_ms = Some(now_ms);
            }
            Input::Sample { topic, payload, .. } => {
                if let Err(e) = robot.sample(topic, &payload) {
                    robot.error(now_ms, e.to_string());
                }
            }
            Input::State { answer, .. } => match answer {
                Ok(payload) => {
                    if let Err(e) = robot.state(&payload) {
                        robot.error(now_ms, e.to_string());
                    }
                }
                Err(why) => robot.error(now_ms, format!("state query: {why}")),
            },
        }
        robot.version += 1;
        Some(robot)
    }

    /// The robots, by name.
    pub fn robots(&self) -> impl Iterator<Item = &Robot> {
        self.robots.values()
    }

    /// One robot.
    pub fn robot(&self, name: &str) -> Option<&Robot> {
        self.robots.get(name)
    }

    /// A robot's card as the page reads it (JSON).
    pub fn card(robot: &Robot) -> serde_json::Value {
        serde_json::to_value(robot).unwrap_or_else(|e| {
            serde_json::json!({"name": robot.name, "errors": [{"at_ms": 0, "what": e.to_string()}]})
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(robot: &str, topic: Topic, payload: &str) -> Input {
        Input::Sample {
            robot: robot.into(),
            topic,
            payload: payload.as_bytes().to_vec(),
        }
    }

    fn plan_json(id: u64) -> String {
        format!(
            r#"{{"status": "plan", "plan_id": {id}, "incarnation": 5, "observation_seq": 2,
                "actions": [{{"id": "a1", "name": "pick", "args": ["fork1", "table1"], "start": [0, 0], "end": [2, 9]}},
                            {{"id": "a2", "name": "place", "args": ["fork1", "table1"], "start": [2, 9], "end": [4, 20]}}],
                "schedule": {{"a1": {{"start": 0, "end": 2}}, "a2": {{"start": 2, "end": 4}}}},
                "placements": [{{"action": "a2", "object": "fork1", "support": "table1",
                                 "x1": 10, "x2": 14, "y1": 10, "y2": 26, "moved": true,
                                 "target": {{"translation": [0, 0, 0], "rotation": [0, 0, 0, 1]}}}}]}}"#
        )
    }

    fn feedback_json(plan: u64, action: &str, kind: &str) -> String {
        format!(
            r#"{{"incarnation": 5, "plan_id": {plan}, "seq": 1, "action": 0, "action_id": "{action}",
                "kind": "{kind}", "time": 0, "stamp_ns": 1}}"#
        )
    }

    #[test]
    fn a_robot_appears_and_is_gone_when_its_token_goes_keeping_its_state() {
        let mut f = Fleet::new();
        assert!(f
            .apply(Input::Alive("r1".into()), 10)
            .is_some_and(|r| r.alive));
        f.apply(sample("r1", Topic::Plan, &plan_json(1)), 11);
        let r = f.apply(Input::Gone("r1".into()), 20).unwrap();
        assert!(!r.alive);
        assert_eq!(r.gone_at_ms, Some(20));
        assert_eq!(r.plan.as_ref().map(|p| p.plan_id), Some(1));
        let back = f.apply(Input::Alive("r1".into()), 30).unwrap();
        assert!(back.alive && back.gone_at_ms.is_none());
        assert_eq!(f.robots().count(), 1);
        // Not a robot name: ignored.
        assert!(f.apply(Input::Alive("a/b".into()), 40).is_none());
        assert_eq!(f.robots().count(), 1);
    }

    #[test]
    fn malformed_json_is_an_error_on_that_card_only() {
        let mut f = Fleet::new();
        f.apply(Input::Alive("good".into()), 1);
        f.apply(sample("good", Topic::Plan, &plan_json(1)), 2);
        f.apply(Input::Alive("bad".into()), 1);
        for (i, junk) in ["{not json", r#"{"plan_id": "x"}"#, "[]"]
            .iter()
            .enumerate()
        {
            f.apply(sample("bad", Topic::Plan, junk), 10 + i as u64);
        }
        f.apply(sample("bad", Topic::Status, "null"), 20);
        let bad = f.robot("bad").unwrap();
        assert_eq!(bad.error_count, 4);
        assert!(bad.plan.is_none() && bad.status.is_none());
        assert!(bad.errors[0].what.starts_with("plan: "), "{:?}", bad.errors);
        assert!(
            bad.errors[3].what.starts_with("status: "),
            "{:?}",
            bad.errors
        );
        let good = f.robot("good").unwrap();
        assert_eq!(good.error_count, 0);
        assert!(good.plan.is_some());
        // The card keeps the latest errors only.
        for i in 0..20 {
            f.apply(sample("bad", Topic::Feedback, "{}"), 100 + i);
        }
        let bad = f.robot("bad").unwrap();
        assert_eq!((bad.errors.len(), bad.error_count), (MAX_ERRORS, 24));
        assert_eq!(bad.errors.back().map(|e| e.at_ms), Some(119));
        // A good message after bad ones is taken.
        f.apply(sample("bad", Topic::Plan, &plan_json(2)), 200);
        assert!(f.robot("bad").unwrap().plan.is_some());
    }

    #[test]
    fn feedback_ticks_actions_and_marks_the_running_one() {
        let mut f = Fleet::new();
        f.apply(sample("r", Topic::Plan, &plan_json(1)), 1);
        f.apply(
            sample("r", Topic::Feedback, &feedback_json(1, "a1", "started")),
            2,
        );
        assert_eq!(f.robot("r").unwrap().running.as_deref(), Some("a1"));
        f.apply(
            sample("r", Topic::Feedback, &feedback_json(1, "a1", "succeeded")),
            3,
        );
        f.apply(
            sample("r", Topic::Feedback, &feedback_json(1, "a2", "started")),
            4,
        );
        let r = f.robot("r").unwrap();
        assert_eq!(r.progress.get("a1"), Some(&Progress::Succeeded));
        assert_eq!(r.running.as_deref(), Some("a2"));
        // A late "started" does not undo the tick.
        f.apply(
            sample("r", Topic::Feedback, &feedback_json(1, "a1", "started")),
            5,
        );
        assert_eq!(
            f.robot("r").unwrap().progress.get("a1"),
            Some(&Progress::Succeeded)
        );
        f.apply(
            sample("r", Topic::Feedback, &feedback_json(1, "a2", "succeeded")),
            6,
        );
        let r = f.robot("r").unwrap();
        assert_eq!(r.running, None);
        assert_eq!(r.progress.len(), 2);

        // Feedback on plan 2 before plan 2: it waits, then ticks; plan 1's is history.
        f.apply(
            sample("r", Topic::Feedback, &feedback_json(2, "a1", "succeeded")),
            7,
        );
        assert_eq!(f.robot("r").unwrap().progress.len(), 2);
        f.apply(sample("r", Topic::Plan, &plan_json(2)), 8);
        let r = f.robot("r").unwrap();
        assert_eq!(r.progress.len(), 1);
        assert_eq!(r.progress.get("a1"), Some(&Progress::Succeeded));
        f.apply(
            sample("r", Topic::Feedback, &feedback_json(1, "a2", "started")),
            9,
        );
        assert_eq!(f.robot("r").unwrap().running, None);
    }

    #[test]
    fn feedback_that_is_not_the_plans_is_an_error() {
        let mut f = Fleet::new();
        f.apply(sample("r", Topic::Plan, &plan_json(1)), 1);
        f.apply(
            sample("r", Topic::Feedback, &feedback_json(1, "a9", "succeeded")),
            2,
        );
        let r = f.robot("r").unwrap();
        assert_eq!(r.error_count, 1);
        assert_eq!(
            r.errors[0].what,
            "feedback: a9 succeeded of plan 1, which has 2 actions"
        );
        assert!(r.progress.is_empty());
        // Waiting for its plan, then found wrong when it comes.
        f.apply(
            sample("r", Topic::Feedback, &feedback_json(2, "a7", "started")),
            3,
        );
        f.apply(sample("r", Topic::Plan, &plan_json(2)), 4);
        let r = f.robot("r").unwrap();
        assert_eq!(r.error_count, 2);
        assert_eq!(
            r.plan.as_ref().map(|p| p.plan_id),
            Some(2),
            "the plan is taken"
        );
    }

    #[test]
    fn a_late_monitor_ticks_what_the_status_says_is_done() {
        let mut f = Fleet::new();
        let status = |plan: u64, next: u32| {
            format!(
                r#"{{"seq": 4, "state": "executing", "plan_id": {plan}, "incarnation": 5,
                "next_action": {next}, "observations": 9, "replans": 0, "plans_kept": 7,
                "rejected": 0, "dropped": 0, "out_of_order": 0, "last_latency_us": 900,
                "last_planning_us": 800, "latency_p50_us": 700, "latency_p99_us": 1200,
                "latency_plans": 2, "search_permille": 640, "last_reason": ""}}"#
            )
        };
        f.apply(sample("r", Topic::Status, &status(1, 1)), 1);
        f.apply(sample("r", Topic::Plan, &plan_json(1)), 2);
        let r = f.robot("r").unwrap();
        assert_eq!(r.progress.get("a1"), Some(&Progress::Succeeded));
        assert_eq!(r.progress.get("a2"), None);
        // A status of another plan ticks nothing.
        f.apply(sample("r", Topic::Status, &status(2, 2)), 3);
        assert_eq!(f.robot("r").unwrap().progress.len(), 1);
    }

    #[test]
    fn state_answer_fills_in_what_is_missing() {
        let mut f = Fleet::new();
        let status = r#"{"seq": 4, "state": "executing", "plan_id": 1, "observations": 9,
            "replans": 1, "plans_kept": 7, "rejected": 0, "dropped": 0, "out_of_order": 0,
            "recorder_dropped": 0, "last_latency_us": 900, "last_planning_us": 800,
            "latency_p50_us": 700, "latency_p99_us": 1200, "latency_plans": 2,
            "search_permille": 640, "last_reason": "start"}"#;
        let answer = format!(
            r#"{{"plan": {}, "status": {status}, "bridge": {{"plans": 1}}}}"#,
            plan_json(1)
        );
        f.apply(sample("r", Topic::Plan, &plan_json(3)), 1);
        f.apply(
            Input::State {
                robot: "r".into(),
                answer: Ok(answer.into_bytes()),
            },
            2,
        );
        let r = f.robot("r").unwrap();
        assert_eq!(
            r.plan.as_ref().map(|p| p.plan_id),
            Some(3),
            "live plan kept"
        );
        assert_eq!(r.status.as_ref().map(|s| s.latency_p99_us), Some(1200));
        assert_eq!(r.bridge, Some(serde_json::json!({"plans": 1})));
        f.apply(
            Input::State {
                robot: "r".into(),
                answer: Err("timed out".into()),
            },
            3,
        );
        assert_eq!(
            f.robot("r").unwrap().errors[0].what,
            "state query: timed out"
        );
        let card = Fleet::card(f.robot("r").unwrap());
        assert_eq!(card["status"]["search_permille"], 640);
        assert_eq!(card["plan"]["actions"][1]["name"], "place");
    }

    #[test]
    fn observations_make_tables() {
        let mut f = Fleet::new();
        let obs = r#"{"seq": 3, "capture_ns": 1, "support": "table1", "frame": "support",
            "support_in_robot": null, "objects": [{"name": "fork1", "concept": "fork",
            "size": [0.04, 0.16], "pose": {"translation": [0.26, 0.18, 0], "rotation": [0, 0, 0, 1]}}]}"#;
        f.apply(sample("r", Topic::Observation, obs), 1);
        let r = f.robot("r").unwrap();
        assert_eq!(r.tables["table1"].objects[0].name, "fork1");
        f.apply(sample("r", Topic::Observation, r#"{"seq": 4}"#), 2);
        let r = f.robot("r").unwrap();
        assert_eq!(
            r.tables["table1"].seq, 3,
            "a bad one leaves the table as it was"
        );
        assert_eq!(r.error_count, 1);
    }
}
