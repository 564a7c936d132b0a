//! # spatula-validate
//!
//! A plan certificate for Spatula, like VAL for PDDL or varisat's proof checker: it reads a plan
//! in the JSON of `docs/cli.md` and the parsed program, and checks the plan with plain arithmetic
//! on its schedule and placements. It shares no reasoning with the planner: it takes the
//! program from `spatula-core` as data only, reduces Allen's relations to difference constraints
//! from the language's table itself ([`allen`]), and where it needs a layout it solves its own
//! small simple temporal problem per axis ([`stp`]).
//!
//! The principal types: [`validate`] gives a [`Report`] of [`Violation`]s (failures as data,
//! each printing as one sentence), or [`BadPlan`] for JSON that is not a plan.
//!
//! ```
//! use spatula_lang::{read, Source};
//! let program = read(&[Source::new("p.spl", "
//!     resource arm = 1
//!     operator wave(?who)
//!       duration [2, inf)
//!       uses arm 1
//!       achieves g: greeted(?who)
//!       this meets g
//!     end
//!     concept person
//!     object ann : person
//!     goal hello: greeted(ann)
//! ")]).unwrap();
//! let plan = serde_json::json!({
//!     "status": "plan", "horizon": 100000,
//!     "actions": [{"id": "a1", "name": "wave", "args": ["ann"], "start": [0, 99998],
//!                  "end": [2, 100000], "uses": {"arm": 1}}],
//!     "fluents": [{"id": "f1", "label": "hello", "predicate": "greeted", "args": ["ann"],
//!                  "origin": "goal", "start": [2, 100000], "end": [100000, 100000], "uses": {}}],
//!     "schedule": {"a1": {"start": 0, "end": 2}, "f1": {"start": 2, "end": 100000}},
//!     "placements": []
//! });
//! let report = spatula_validate::validate(&program, &plan).unwrap();
//! assert!(report.is_valid(), "{:?}", report.violations);
//! ```
//!
//! Checks, each failing as its own [`Violation`] variant:
//! - the status; every action a ground operator of the program with its `uses`; every time
//!   within the printed bounds, in `[0, horizon]`, starts before ends ([`schedule`]);
//! - for each action, a choice of fluents for its `requires`/`achieves` labels under which its
//!   relations and durations hold; effects claimed by one action only; every fluent a problem
//!   fluent (with its declared bounds and `at`) or an effect; goals met; `constraint` lines
//!   ([`causal`], [`problem`]);
//! - resource use at every instant ([`resources`]);
//! - placements inside their support, of an allowed size, never intersecting another object's
//!   while both are there ([`space`]);
//! - the final placements: truthful `moved` flags, unmoved objects where they were seen, `fixed`
//!   objects unmoved, the general spatial knowledge ([`finals`]);
//! - the fewest objects re-placed, by its own enumeration ([`fewest`]); an enumeration that
//!   exceeds its budget is reported as [`Undecided`], never passed;
//! - then no more transit placements than moves of its own need to reach the same final
//!   layouts ([`waits`]: a refutation, not a proof of the fewest).

#![warn(missing_docs)]

pub mod allen;
pub mod causal;
mod ctx;
pub mod doc;
pub mod fewest;
pub mod finals;
pub mod layout;
pub mod problem;
pub mod reach;
pub mod resources;
pub mod schedule;
pub mod space;
pub mod stp;
mod violation;
pub mod waits;

use std::fmt;

use spatula_lang::model::Program;

pub use doc::BadPlan;
pub use violation::{Line, Violation};

/// How to validate.
#[derive(Clone, Debug)]
pub struct Options {
    /// The names of the program's source files, in the order read (for `file:line` in messages).
    pub files: Vec<String>,
    /// How many layout solves the fewest-objects enumeration may spend per support.
    pub budget: u64,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            files: Vec::new(),
            budget: 200_000,
        }
    }
}

/// A check the certificate could not finish: the plan is neither accepted nor rejected by it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Undecided {
    /// The bounded support.
    pub support: String,
    /// Why.
    pub reason: String,
}

impl fmt::Display for Undecided {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "undecided on {}: {} (the plan is not certified)",
            self.support, self.reason
        )
    }
}

/// What the certificate found.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Report {
    /// Every violation, in the order of the checks.
    pub violations: Vec<Violation>,
    /// Checks that ran out of budget.
    pub undecided: Vec<Undecided>,
}

impl Report {
    /// Whether the plan is certified: no violation and nothing undecided.
    pub fn is_valid(&self) -> bool {
        self.violations.is_empty() && self.undecided.is_empty()
    }
}

/// Validates `plan` (the JSON `spatula plan --json` prints) against `program`.
pub fn validate(program: &Program, plan: &serde_json::Value) -> Result<Report, BadPlan> {
    validate_with(program, plan, &Options::default())
}

/// [`validate`] with options.
pub fn validate_with(
    program: &Program,
    plan: &serde_json::Value,
    options: &Options,
) -> Result<Report, BadPlan> {
    let doc = doc::read(plan)?;
    if doc.status != "plan" {
        return Ok(Report {
            violations: vec![Violation::NotAPlan { status: doc.status }],
            undecided: Vec::new(),
        });
    }
    let mut cx = ctx::Ctx::new(program, &doc, &options.files);
    schedule::check(&mut cx);
    problem::match_fluents(&mut cx);
    causal::check(&mut cx);
    problem::check_goals(&mut cx);
    problem::check_constraints(&mut cx);
    resources::check(&mut cx);
    space::check(&mut cx);
    let finals = finals::check(&mut cx);
    let mut undecided = Vec::new();
    if cx.out.is_empty() {
        undecided = fewest::check(&mut cx, &finals, options.budget);
    }
    if cx.out.is_empty() {
        waits::check(&mut cx, &finals);
    }
    tracing::debug!(
        violations = cx.out.len(),
        undecided = undecided.len(),
        "validated"
    );
    Ok(Report {
        violations: cx.out,
        undecided,
    })
}
