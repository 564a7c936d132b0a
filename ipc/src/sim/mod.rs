//! Simulated perception and control processes, for demos, tests and benchmarks.
//!
//! - [`perception`] publishes what is on each table at a rate, with noise, from a simulated
//!   world that follows the plans control carries out;
//! - [`control`] executes plans in simulated time and reports each action's start and end;
//! - [`record`] keeps what control did in one file, the simulated world both follow.

pub mod control;
pub mod perception;
pub mod record;

use spatula_core::model::{ObjectId, OperatorId, Program};

use crate::PlannedAction;

/// The ground action a planned action names, if the domain has it.
pub fn ground_action(program: &Program, a: &PlannedAction) -> Option<(OperatorId, Vec<ObjectId>)> {
    let name = a.name.as_str().ok()?;
    let op = program.operators.iter().position(|o| o.name == name)?;
    let args = a
        .args()
        .iter()
        .map(|n| n.as_str().ok().and_then(|s| program.object(s)))
        .collect::<Option<Vec<_>>>()?;
    Some((OperatorId(op as u32), args))
}

/// `name(arg, ...)` of a planned action.
pub fn action_text(a: &PlannedAction) -> String {
    let args: Vec<&str> = a.args().iter().map(|n| n.as_str().unwrap_or("?")).collect();
    format!("{}({})", a.name.as_str().unwrap_or("?"), args.join(", "))
}

/// Wall-clock nanoseconds since the Unix epoch (comparable across processes of one machine).
pub fn now_ns() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos() as u64)
}
