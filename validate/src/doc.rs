//! The JSON plan (`docs/cli.md`) read into plain typed data, or [`BadPlan`] when the JSON does
//! not have that shape. No judgement of the plan happens here.

use std::collections::HashMap;

use serde_json::Value;

/// JSON that is not a plan of the CLI's shape.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
pub enum BadPlan {
    /// A key the shape needs is missing.
    #[error("the plan has no `{0}`")]
    Missing(String),
    /// A value of the wrong type.
    #[error("`{at}` should be {expected}")]
    WrongType {
        /// Where, as a path (`actions[2].start`).
        at: String,
        /// What it should be.
        expected: &'static str,
    },
    /// Two actions or fluents with one id.
    #[error("the id `{0}` is given twice")]
    DuplicateId(String),
    /// An action or fluent with no `schedule` entry.
    #[error("the schedule has no entry for `{0}`")]
    Unscheduled(String),
}

/// `[lower, upper]` bounds.
pub type Bounds = (i64, i64);

/// An action of the plan.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ActionDoc {
    /// `a1`, ...
    pub id: String,
    /// Operator name.
    pub name: String,
    /// Argument names.
    pub args: Vec<String>,
    /// Printed bounds of the start.
    pub start: Bounds,
    /// Printed bounds of the end.
    pub end: Bounds,
    /// Resource keys and amounts.
    pub uses: Vec<(String, i64)>,
    /// Scheduled start and end.
    pub at: (i64, i64),
}

/// A fluent of the plan.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FluentDoc {
    /// `f1`, ...
    pub id: String,
    /// Its label.
    pub label: String,
    /// Predicate name.
    pub predicate: String,
    /// Argument names.
    pub args: Vec<String>,
    /// `initial`, `observed`, `goal`, ...
    pub origin: String,
    /// Printed bounds of the start.
    pub start: Bounds,
    /// Printed bounds of the end.
    pub end: Bounds,
    /// Resource keys and amounts.
    pub uses: Vec<(String, i64)>,
    /// Printed corner bounds `[x1, x2, y1, y2]`, for spatial fluents.
    pub rect: Option<[Bounds; 4]>,
    /// The placement `[x1, x2, y1, y2]`, for spatial fluents.
    pub placement: Option<[i64; 4]>,
    /// Scheduled start and end.
    pub at: (i64, i64),
}

/// A `placements` entry.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PlacementDoc {
    /// The object.
    pub object: String,
    /// The support it ends on, if named.
    pub support: Option<String>,
    /// `[x1, x2, y1, y2]`, absent for an object taken to a support without geometry.
    pub rect: Option<[i64; 4]>,
    /// Whether the plan moved it.
    pub moved: bool,
    /// The instance (1-based) of its concept's group it is in, if given.
    pub instance: Option<u32>,
}

/// An `instances` entry: the rectangle of one instance of a group at the end.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct InstanceDoc {
    /// The support.
    pub support: String,
    /// The group.
    pub group: String,
    /// Which instance (1-based).
    pub instance: u32,
    /// `[x1, x2, y1, y2]`.
    pub rect: [i64; 4],
}

/// A plan as the JSON gives it.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct PlanDoc {
    /// `plan`, `infeasible` or `timeout`.
    pub status: String,
    /// The horizon.
    pub horizon: i64,
    /// Actions.
    pub actions: Vec<ActionDoc>,
    /// Fluents.
    pub fluents: Vec<FluentDoc>,
    /// Final placements.
    pub placements: Vec<PlacementDoc>,
    /// The instances of groups (absent: none).
    pub instances: Vec<InstanceDoc>,
}

impl ActionDoc {
    /// `a3 place(cup1, table1)`.
    pub fn text(&self) -> String {
        format!("{} {}({})", self.id, self.name, self.args.join(", "))
    }
}

impl FluentDoc {
    /// `f4 on(fork1, table1)`.
    pub fn text(&self) -> String {
        format!("{} {}({})", self.id, self.predicate, self.args.join(", "))
    }
}

fn get<'v>(v: &'v Value, key: &str, at: &str) -> Result<&'v Value, BadPlan> {
    v.get(key).ok_or_else(|| BadPlan::Missing(path(at, key)))
}

fn path(at: &str, key: &str) -> String {
    if at.is_empty() {
        key.to_string()
    } else {
        format!("{at}.{key}")
    }
}

fn int(v: &Value, at: &str) -> Result<i64, BadPlan> {
    v.as_i64().ok_or_else(|| BadPlan::WrongType {
        at: at.to_string(),
        expected: "an integer",
    })
}

fn text(v: &Value, at: &str) -> Result<String, BadPlan> {
    v.as_str()
        .map(str::to_string)
        .ok_or_else(|| BadPlan::WrongType {
            at: at.to_string(),
            expected: "a string",
        })
}

fn array<'v>(v: &'v Value, at: &str) -> Result<&'v Vec<Value>, BadPlan> {
    v.as_array().ok_or_else(|| BadPlan::WrongType {
        at: at.to_string(),
        expected: "an array",
    })
}

fn names(v: &Value, at: &str) -> Result<Vec<String>, BadPlan> {
    array(v, at)?
        .iter()
        .enumerate()
        .map(|(i, x)| text(x, &format!("{at}[{i}]")))
        .collect()
}

fn bounds(v: &Value, at: &str) -> Result<Bounds, BadPlan> {
    match v.as_array().map(Vec::as_slice) {
        Some([lo, hi]) => Ok((int(lo, at)?, int(hi, at)?)),
        _ => Err(BadPlan::WrongType {
            at: at.to_string(),
            expected: "a pair [lower, upper]",
        }),
    }
}

fn uses(v: Option<&Value>, at: &str) -> Result<Vec<(String, i64)>, BadPlan> {
    let Some(v) = v else {
        return Ok(Vec::new());
    };
    let m = v.as_object().ok_or_else(|| BadPlan::WrongType {
        at: at.to_string(),
        expected: "an object of resource amounts",
    })?;
    m.iter()
        .map(|(k, n)| Ok((k.clone(), int(n, &path(at, k))?)))
        .collect()
}

const CORNERS: [&str; 4] = ["x1", "x2", "y1", "y2"];

fn corners<T>(
    v: &Value,
    at: &str,
    each: impl Fn(&Value, &str) -> Result<T, BadPlan>,
) -> Result<[T; 4], BadPlan> {
    let [a, b, c, d] = CORNERS.map(|k| get(v, k, at).and_then(|x| each(x, &path(at, k))));
    Ok([a?, b?, c?, d?])
}

fn schedule(v: &Value, id: &str) -> Result<(i64, i64), BadPlan> {
    let e = v
        .get(id)
        .ok_or_else(|| BadPlan::Unscheduled(id.to_string()))?;
    let at = format!("schedule.{id}");
    Ok((
        int(get(e, "start", &at)?, &path(&at, "start"))?,
        int(get(e, "end", &at)?, &path(&at, "end"))?,
    ))
}

/// Reads the JSON of a plan. A plan with `status` other than `plan` needs nothing else.
pub fn read(v: &Value) -> Result<PlanDoc, BadPlan> {
    if !v.is_object() {
        return Err(BadPlan::WrongType {
            at: "the plan".into(),
            expected: "a JSON object",
        });
    }
    let status = text(get(v, "status", "")?, "status")?;
    if status != "plan" {
        return Ok(PlanDoc {
            status,
            ..PlanDoc::default()
        });
    }
    let horizon = int(get(v, "horizon", "")?, "horizon")?;
    let sched = get(v, "schedule", "")?;
    let mut seen: HashMap<String, ()> = HashMap::new();
    let mut fresh = |id: &str| -> Result<(), BadPlan> {
        match seen.insert(id.to_string(), ()) {
            Some(()) => Err(BadPlan::DuplicateId(id.to_string())),
            None => Ok(()),
        }
    };
    let mut actions = Vec::new();
    for (i, a) in array(get(v, "actions", "")?, "actions")?.iter().enumerate() {
        let at = format!("actions[{i}]");
        let id = text(get(a, "id", &at)?, &path(&at, "id"))?;
        fresh(&id)?;
        actions.push(ActionDoc {
            name: text(get(a, "name", &at)?, &path(&at, "name"))?,
            args: names(get(a, "args", &at)?, &path(&at, "args"))?,
            start: bounds(get(a, "start", &at)?, &path(&at, "start"))?,
            end: bounds(get(a, "end", &at)?, &path(&at, "end"))?,
            uses: uses(a.get("uses"), &path(&at, "uses"))?,
            at: schedule(sched, &id)?,
            id,
        });
    }
    let mut fluents = Vec::new();
    for (i, f) in array(get(v, "fluents", "")?, "fluents")?.iter().enumerate() {
        let at = format!("fluents[{i}]");
        let id = text(get(f, "id", &at)?, &path(&at, "id"))?;
        fresh(&id)?;
        let rect = match f.get("rect") {
            Some(r) => Some(corners(r, &path(&at, "rect"), bounds)?),
            None => None,
        };
        let placement = match f.get("placement") {
            Some(r) => Some(corners(r, &path(&at, "placement"), int)?),
            None => None,
        };
        fluents.push(FluentDoc {
            label: text(get(f, "label", &at)?, &path(&at, "label"))?,
            predicate: text(get(f, "predicate", &at)?, &path(&at, "predicate"))?,
            args: names(get(f, "args", &at)?, &path(&at, "args"))?,
            origin: text(get(f, "origin", &at)?, &path(&at, "origin"))?,
            start: bounds(get(f, "start", &at)?, &path(&at, "start"))?,
            end: bounds(get(f, "end", &at)?, &path(&at, "end"))?,
            uses: uses(f.get("uses"), &path(&at, "uses"))?,
            rect,
            placement,
            at: schedule(sched, &id)?,
            id,
        });
    }
    let mut placements = Vec::new();
    for (i, p) in array(get(v, "placements", "")?, "placements")?
        .iter()
        .enumerate()
    {
        let at = format!("placements[{i}]");
        let rect = if p.get("x1").is_some() {
            Some(corners(p, &at, int)?)
        } else {
            None
        };
        let support = match p.get("support") {
            None | Some(Value::Null) => None,
            Some(s) => Some(text(s, &path(&at, "support"))?),
        };
        placements.push(PlacementDoc {
            object: text(get(p, "object", &at)?, &path(&at, "object"))?,
            support,
            rect,
            moved: get(p, "moved", &at)?
                .as_bool()
                .ok_or_else(|| BadPlan::WrongType {
                    at: path(&at, "moved"),
                    expected: "true or false",
                })?,
            instance: match p.get("instance") {
                None => None,
                Some(k) => Some(instance_number(k, &path(&at, "instance"))?),
            },
        });
    }
    let mut instances = Vec::new();
    let listed = match v.get("instances") {
        None => &[][..],
        Some(list) => array(list, "instances")?,
    };
    for (i, e) in listed.iter().enumerate() {
        let at = format!("instances[{i}]");
        instances.push(InstanceDoc {
            support: text(get(e, "support", &at)?, &path(&at, "support"))?,
            group: text(get(e, "group", &at)?, &path(&at, "group"))?,
            instance: instance_number(get(e, "instance", &at)?, &path(&at, "instance"))?,
            rect: corners(e, &at, int)?,
        });
    }
    Ok(PlanDoc {
        status,
        horizon,
        actions,
        fluents,
        placements,
        instances,
    })
}

/// An instance number: an integer from 1.
fn instance_number(v: &Value, at: &str) -> Result<u32, BadPlan> {
    v.as_u64()
        .filter(|&k| k >= 1)
        .and_then(|k| u32::try_from(k).ok())
        .ok_or_else(|| BadPlan::WrongType {
            at: at.to_string(),
            expected: "an instance number from 1",
        })
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn a_status_other_than_plan_needs_nothing_else() {
        let d = read(&json!({"status": "infeasible", "reason": "x"})).unwrap();
        assert_eq!(d.status, "infeasible");
    }

    #[test]
    fn shapes_that_are_not_a_plan_are_named() {
        assert_eq!(
            read(&json!([1])).unwrap_err().to_string(),
            "`the plan` should be a JSON object"
        );
        assert_eq!(
            read(&json!({"status": "plan"})),
            Err(BadPlan::Missing("horizon".into()))
        );
        let v = json!({"status": "plan", "horizon": 10, "schedule": {}, "placements": [], "fluents": [],
                       "actions": [{"id": "a1", "name": "p", "args": [], "start": [0], "end": [1, 2]}]});
        assert_eq!(
            read(&v),
            Err(BadPlan::WrongType {
                at: "actions[0].start".into(),
                expected: "a pair [lower, upper]"
            })
        );
        let v = json!({"status": "plan", "horizon": 10, "schedule": {}, "placements": [], "fluents": [],
                       "actions": [{"id": "a1", "name": "p", "args": [], "start": [0, 0], "end": [1, 2]}]});
        assert_eq!(read(&v), Err(BadPlan::Unscheduled("a1".into())));
    }
}
