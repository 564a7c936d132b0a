//! What a run reports: its outcome, its effort, and its progress while it runs.

use super::output::extract::Plan;
use crate::budget::Limit;

/// Search effort.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Stats {
    /// Resolvers tried (search nodes).
    pub nodes: u64,
    /// Choice points abandoned.
    pub backtracks: u64,
    /// Wall time of planning, in microseconds.
    pub micros: u64,
    /// The conflicts settled on the way to the plan (the final path of the search).
    pub settled: Settled,
    /// Nogoods learnt ([`crate::plan::search::nogood`]).
    pub nogoods: u64,
    /// Branches a nogood cut.
    pub cut: u64,
}

/// How many conflicts of each kind the plan's path settled by a choice, and how many more were
/// implied (one resolver left: applied as propagation).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Settled {
    /// Adherence decisions (one per bounded support).
    pub adherence: u32,
    /// Spatial feasibility choices.
    pub spatial: u32,
    /// Open goals and preconditions supported by a choice.
    pub causal: u32,
    /// Resource conflicts ordered by a choice.
    pub resource: u32,
    /// Conflicts with a single resolver, applied without a choice.
    pub implied: u32,
}

impl std::fmt::Display for Settled {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} adherence, {} spatial, {} causal, {} resource conflicts chosen, {} implied",
            self.adherence, self.spatial, self.causal, self.resource, self.implied
        )
    }
}

/// How planning ended.
#[derive(Clone, Debug)]
pub enum Outcome {
    /// A feasible plan.
    Plan(Plan),
    /// The search proved that no plan exists.
    Infeasible {
        /// One line naming the conflict that could not be resolved.
        reason: String,
    },
    /// A limit (time, cancellation, size: [`Limit`]) was reached before a plan was found or
    /// refuted, and how far the search had got.
    Stopped(Limit, Progress),
}

/// How far a run that stopped had got.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Progress {
    /// Choices on the search's stack (0: in set-up, or at the first conflict).
    pub depth: usize,
    /// The conflict of the deepest choice, in a few words (`None`: none yet).
    pub open: Option<String>,
}

impl std::fmt::Display for Progress {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.open {
            None if self.depth == 0 => write!(f, "before the first choice"),
            None => write!(f, "at depth {}", self.depth),
            Some(open) => write!(f, "at depth {}, deciding {open}", self.depth),
        }
    }
}

/// The outcome and the effort it took.
#[derive(Clone, Debug)]
pub struct Report {
    /// Plan, infeasible or timeout.
    pub outcome: Outcome,
    /// Search effort.
    pub stats: Stats,
}
