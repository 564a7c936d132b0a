//! The messages as JSON (the form is [`spatula_ipc::json`]'s, shared with the flight
//! recorder), and goals from JSON.
//!
//! * [`plan_json`], [`status_json`], [`observation_json`], [`feedback_json`]: see
//!   [`spatula_ipc::json`].
//! * [`state_json`]: the answer of the `state` queryable.
//! * [`parse_goal`]: `{"id": 7, "op": "add", "predicate": "on", "args": ["cup1", "table1"]}`
//!   or `{"id": 7, "op": "withdraw"}` → a [`GoalRequest`], checked against the domain.

use serde_json::{json, Value};
use spatula_core::model::Program;
use spatula_ipc::json::JsonError;
pub use spatula_ipc::json::{
    action_id, feedback_json, observation_json, plan_json, pose_json, state_name, status_json,
};
use spatula_ipc::GoalRequest;

use crate::error::GoalError;

/// The answer of the `state` queryable: `{"plan": <plan or null>, "status": <status or
/// null>}`.
pub fn state_json(plan: Option<&Value>, status: Option<&Value>) -> Value {
    json!({"plan": plan, "status": status})
}

/// A goal request from its JSON (see the [module docs](self)), checked against `program`
/// (the predicate and objects must exist, with the right arity) and stamped with
/// `fingerprint`.
///
/// # Errors
/// [`GoalError`] saying what is wrong.
pub fn parse_goal(
    payload: &[u8],
    program: &Program,
    fingerprint: u64,
) -> Result<GoalRequest, GoalError> {
    let value: Value = serde_json::from_slice(payload)?;
    let goal = spatula_ipc::json::goal_from_json(value, fingerprint).map_err(|e| match e {
        JsonError::Json(e) => GoalError::Json(e),
        JsonError::BadOp(op) => GoalError::BadOp(op),
        JsonError::MissingPredicate => GoalError::MissingPredicate,
        JsonError::Message(e) => GoalError::Message(e),
        e @ JsonError::BadValue { .. } => GoalError::Domain(e.to_string()),
    })?;
    if goal.op == spatula_ipc::GoalOp::Add as u32 {
        let predicate = goal.predicate.to_string();
        let args: Vec<String> = goal.args().iter().map(ToString::to_string).collect();
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        spatula_core::world::atom(program, &predicate, &args)
            .map_err(|e| GoalError::Domain(e.to_string()))?;
    }
    Ok(goal)
}

#[cfg(test)]
mod tests {
    use super::*;
    use spatula_ipc::Name;

    const FP: u64 = 0xfeed;

    fn names(ns: &[Name]) -> Vec<String> {
        ns.iter().map(Name::to_string).collect()
    }

    #[test]
    fn state_answer() {
        assert_eq!(
            state_json(None, None),
            json!({"plan": null, "status": null})
        );
        let p = json!({"plan_id": 1});
        assert_eq!(
            state_json(Some(&p), None),
            json!({"plan": {"plan_id": 1}, "status": null})
        );
    }

    fn program() -> Program {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../examples/domains/");
        let sources: Vec<_> = ["g5.spl", "layout-right.spl", "exp1.spl"]
            .iter()
            .map(|f| {
                let path = format!("{dir}{f}");
                let bytes = std::fs::read(&path).unwrap();
                spatula_core::lang::Source::from_bytes(path, bytes).unwrap()
            })
            .collect();
        spatula_core::lang::read(&sources).unwrap()
    }

    #[test]
    fn goals() {
        let p = program();
        let g = parse_goal(
            br#"{"id": 7, "op": "add", "predicate": "on", "args": ["cup1", "table1"]}"#,
            &p,
            FP,
        )
        .unwrap();
        g.validate(FP).unwrap();
        assert_eq!((g.id, g.predicate.to_string()), (7, "on".to_string()));
        assert_eq!(names(g.args()), ["cup1", "table1"]);

        let w = parse_goal(br#"{"id": 0, "op": "withdraw"}"#, &p, FP).unwrap();
        w.validate(FP).unwrap();
        assert_eq!((w.id, w.op), (0, spatula_ipc::GoalOp::Withdraw as u32));

        let bad = |s: &str| parse_goal(s.as_bytes(), &p, FP);
        assert!(matches!(bad("not json"), Err(GoalError::Json(_))));
        assert!(matches!(bad(r#"{"op": "add"}"#), Err(GoalError::Json(_))));
        assert!(matches!(
            bad(r#"{"id": 1, "op": "add", "predicate": "on", "args": [], "x": 1}"#),
            Err(GoalError::Json(_))
        ));
        assert!(matches!(
            bad(r#"{"id": 1, "op": "replace"}"#),
            Err(GoalError::BadOp(_))
        ));
        assert!(matches!(
            bad(r#"{"id": 1, "op": "add"}"#),
            Err(GoalError::MissingPredicate)
        ));
        assert!(matches!(
            bad(r#"{"id": 1, "op": "add", "predicate": "under", "args": ["cup1", "table1"]}"#),
            Err(GoalError::Domain(_))
        ));
        assert!(matches!(
            bad(r#"{"id": 1, "op": "add", "predicate": "on", "args": ["mug9", "table1"]}"#),
            Err(GoalError::Domain(_))
        ));
    }
}
