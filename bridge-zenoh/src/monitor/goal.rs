//! A goal from the page's form, checked for shape and put into the JSON the bridge takes
//! (`{"id": 7, "op": "add", "predicate": "on", "args": ["cup1", "table1"]}` or
//! `{"id": 7, "op": "withdraw"}`). Whether the domain has such a goal is the bridge's to say.

use serde::Deserialize;
use serde_json::{json, Value};
use spatula_ipc::Name;

/// Arguments of a goal, at most (a predicate of the language has few).
pub const MAX_ARGS: usize = 8;

/// What the page's form sends.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Form {
    robot: String,
    id: u64,
    #[serde(default = "add")]
    op: String,
    #[serde(default)]
    predicate: String,
    #[serde(default)]
    args: Vec<String>,
}

fn add() -> String {
    "add".into()
}

/// Why a goal from the page was not sent.
#[derive(Debug, thiserror::Error)]
pub enum GoalFormError {
    /// Not the form's JSON.
    #[error("not a goal form ({{\"robot\", \"id\", \"op\", \"predicate\", \"args\"}}): {0}")]
    Json(#[from] serde_json::Error),
    /// The robot name cannot be a key chunk.
    #[error("robot name {0:?} is not 1-64 of [A-Za-z0-9_-]")]
    Robot(String),
    /// Neither `add` nor `withdraw`.
    #[error("op {0:?}: expected \"add\" or \"withdraw\"")]
    Op(String),
    /// A name the message cannot carry.
    #[error("{what} {name:?}: {why}")]
    Name {
        /// Predicate or argument.
        what: &'static str,
        /// The name.
        name: String,
        /// Why.
        why: String,
    },
    /// Too many arguments.
    #[error("{0} arguments, at most {MAX_ARGS}")]
    TooManyArgs(usize),
}

/// A checked goal: for whom, and the bridge's JSON.
#[derive(Debug, PartialEq)]
pub struct Goal {
    /// The robot.
    pub robot: String,
    /// What goes on `spatula/<robot>/goal`.
    pub json: Value,
}

/// Reads the page's form.
///
/// # Errors
/// [`GoalFormError`] saying what is wrong.
pub fn from_form(body: &[u8]) -> Result<Goal, GoalFormError> {
    let f: Form = serde_json::from_slice(body)?;
    if !spatula_ipc::services::is_robot_name(&f.robot) {
        return Err(GoalFormError::Robot(f.robot));
    }
    let check = |what: &'static str, name: &str| {
        let bad = |why: String| GoalFormError::Name {
            what,
            name: name.to_string(),
            why,
        };
        if name.is_empty() || name.chars().any(char::is_whitespace) {
            return Err(bad("empty or with spaces".into()));
        }
        Name::new(name).map(|_| ()).map_err(|e| bad(e.to_string()))
    };
    let json = match f.op.as_str() {
        "withdraw" => json!({"id": f.id, "op": "withdraw"}),
        "add" => {
            check("predicate", &f.predicate)?;
            if f.args.len() > MAX_ARGS {
                return Err(GoalFormError::TooManyArgs(f.args.len()));
            }
            for a in &f.args {
                check("argument", a)?;
            }
            json!({"id": f.id, "op": "add", "predicate": f.predicate, "args": f.args})
        }
        other => return Err(GoalFormError::Op(other.to_string())),
    };
    Ok(Goal {
        robot: f.robot,
        json,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn forms() {
        let g = from_form(
            br#"{"robot": "r1", "id": 9, "predicate": "on", "args": ["cup1", "table1"]}"#,
        )
        .unwrap();
        assert_eq!(g.robot, "r1");
        assert_eq!(
            g.json,
            json!({"id": 9, "op": "add", "predicate": "on", "args": ["cup1", "table1"]})
        );
        let w = from_form(br#"{"robot": "r1", "id": 0, "op": "withdraw"}"#).unwrap();
        assert_eq!(w.json, json!({"id": 0, "op": "withdraw"}));
        let bad = |s: &str| from_form(s.as_bytes()).unwrap_err();
        assert!(matches!(bad("nope"), GoalFormError::Json(_)));
        assert!(matches!(
            bad(r#"{"robot": "r1", "id": 1, "x": 1}"#),
            GoalFormError::Json(_)
        ));
        assert!(matches!(
            bad(r#"{"robot": "a/b", "id": 1}"#),
            GoalFormError::Robot(_)
        ));
        assert!(matches!(
            bad(r#"{"robot": "r", "id": 1, "op": "swap"}"#),
            GoalFormError::Op(_)
        ));
        assert!(matches!(
            bad(r#"{"robot": "r", "id": 1}"#),
            GoalFormError::Name { .. }
        ));
        let long = format!(
            r#"{{"robot": "r", "id": 1, "predicate": "{}"}}"#,
            "p".repeat(200)
        );
        assert!(matches!(bad(&long), GoalFormError::Name { .. }));
        assert!(matches!(
            bad(r#"{"robot": "r", "id": 1, "predicate": "on", "args": ["a b"]}"#),
            GoalFormError::Name { .. }
        ));
    }
}
