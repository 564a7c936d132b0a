//! The planner (Section IV of the paper): a backtracking search over conflicts and resolvers
//! on one common network of time, space, resources and causality.
//!
//! - [`network`]: the common constraint network and its trail;
//! - [`conflict`]: conflicts and resolvers;
//! - [`adherence`], [`feasibility`], [`causal`], [`resource`]: each finds its conflicts and
//!   their resolvers, and applies a resolver;
//! - [`search`]: which conflict next, which resolver first, backtracking;
//! - [`extract`]: most-centred placements, the schedule, the plan as data;
//! - [`json`]: the plan as the JSON of the CLI spec.
//!
//! ```
//! use spatula_core::lang::{read, Source};
//! use spatula_core::plan::{plan, Options, Outcome};
//! let src = Source::new("tiny.spl", "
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
//! ");
//! let program = read(&[src]).unwrap();
//! let report = plan(&program, &Options::default());
//! let Outcome::Plan(p) = &report.outcome else { panic!("no plan") };
//! assert_eq!(p.actions.len(), 1);
//! assert_eq!(p.actions[0].name, "wave");
//! ```

pub mod adherence;
pub mod causal;
pub mod chains;
pub mod conflict;
pub mod domain;
pub mod extract;
pub mod feasibility;
#[cfg(test)]
pub(crate) mod fixtures;
pub mod fluent_index;
pub mod job_pairs;
pub mod json;
pub mod network;
pub mod nogood;
pub mod pair_table;
pub mod pairs;
pub mod reason;
pub mod resource;
pub mod search;
pub mod slacks;
pub mod transit;

use crate::backtrack::Backtrack;
use std::time::{Duration, Instant};

use crate::budget::{Budget, Interrupt, Limit};
use crate::id::IdVec;
use crate::model::ObjectId;
use crate::model::{LabelConstraint, LabelRef, Program, Usage};
use crate::scene::{build_layout, every_scene, has_goal, satisfied, scenes};
use crate::spatial::apart::stuck_pair;
use crate::spatial::assign::keep;
use crate::spatial::layout::{Layout, RectVars};
use crate::spatial::repair::{forced, Sighting};
use crate::temporal::allen::Range;
use crate::temporal::stn::Inconsistent;
use crate::temporal::{post, post_unary};
pub use extract::Plan;
use network::{Network, NodeId, NodeKind, Origin, SpatialFluent, SupportId, SupportNet};

/// How to plan.
#[derive(Clone, Debug, Default)]
pub struct Options {
    /// Stop with [`Outcome::Stopped`] after this long, counted from the start of
    /// [`plan`] (set-up and repair enumeration included).
    pub timeout: Option<Duration>,
    /// Stop with [`Outcome::Stopped`] as soon as this flag is set (by another thread: a newer
    /// input made the run moot, or the process is asked to end). It is checked wherever the
    /// time limit is, in set-up and between search nodes; `None` never cancels.
    pub cancel: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
    /// Stop with [`Outcome::Stopped`] when the temporal network and its undo trail hold more
    /// bytes than this; `None`: [`crate::budget::DEFAULT_MEMORY`].
    pub memory: Option<usize>,
    /// Backtrack chronologically instead of jumping back past choices that played no part in
    /// a failure ([`Planner::backjump`]): the same plan, found in as many nodes or more. For
    /// comparisons and tests.
    pub chronological: bool,
    /// Jump back, but keep no nogoods ([`Planner::learn`]): later branches may repeat what a
    /// failure proved. For comparisons and tests.
    pub forget: bool,
}

impl Options {
    /// The budget of a run that started at `started`, asking `interrupt` too if given.
    pub fn budget<'a>(&self, started: Instant, interrupt: Option<Interrupt<'a>>) -> Budget<'a> {
        Budget {
            deadline: self.timeout.map(|t| started + t),
            cancel: self.cancel.clone(),
            interrupt,
            memory: self.memory.unwrap_or(crate::budget::DEFAULT_MEMORY),
        }
    }
}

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
    /// Nogoods learnt ([`nogood`]).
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

/// What the planner knows of one bounded support beyond its network: the objects seen there
/// that a plan may keep or re-place (objects that a goal takes elsewhere are left out).
#[derive(Clone, Debug)]
pub struct SupportInfo {
    /// The sightings that take part in adherence.
    pub sightings: Vec<Sighting>,
    /// The observation node of each sighting.
    pub nodes: Vec<NodeId>,
    /// Sightings that no layout can keep: every repair re-places them.
    pub forced: Vec<usize>,
    /// The places of everything on the support at the end of any plan (every sighting's
    /// object, kept or re-placed, and the goals placed there): all pairwise apart in a plan.
    /// Where the support holds two instances of a group or more, a sighting of its concept
    /// has its first instance's place here and a goal the rectangle of its fluent: which
    /// places they take is chosen with the repair ([`conflict::Resolver::Repair`]'s `places`).
    pub finals: Vec<RectVars>,
    /// The object of each of `finals`.
    pub final_objects: Vec<ObjectId>,
}

/// A planning problem being searched: the program, the common network, and per-support facts.
pub struct Planner<'p> {
    /// The program.
    pub program: &'p Program,
    /// The common network.
    pub net: Network,
    /// Per bounded support (the same ids as `net.supports`).
    pub supports: IdVec<SupportId, SupportInfo>,
    /// When the run must stop (enumerations that may take long look at it too).
    pub budget: Budget<'p>,
    /// What the operators tell: which preconditions each ends, which predicates a goal's
    /// regression may bring (read for this run, or once for the domain).
    pub domain: std::borrow::Cow<'p, domain::Domain>,
    /// Whether an action may put an object down on a bounded support to pick it up again
    /// ([`transit`]); every bounded support then has its layout, the empty ones too.
    pub transit: bool,
    /// Whether the search jumps back past choices that played no part in a failure
    /// ([`search::run`]); off, it backtracks chronologically. On by default.
    pub backjump: bool,
    /// Whether the search keeps what an exhausted choice proved as a nogood that cuts later
    /// branches making the same decisions ([`nogood`]; only when it backjumps). On by
    /// default.
    pub learn: bool,
    /// Set when, transit placements not allowed, an open goal was denied the expansions a
    /// transit placement would have given it: only then can allowing them change the answer.
    pub transit_denied: std::cell::Cell<bool>,
}

/// Why the initial network could not be built.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum SetupError {
    /// The problem is inconsistent before any search (the reason in one line).
    #[error("{0}")]
    Inconsistent(String),
    /// A limit was reached while building it.
    #[error("{0}")]
    Stopped(Limit),
}

/// Why goal `on(obj, support)` cannot be met: `obj`'s concept belongs to a group that
/// `support` holds no instance of, so it has no place there.
fn no_place(program: &Program, obj: ObjectId, support: ObjectId) -> String {
    let concept = program.concept_of(obj);
    let group = concept
        .group
        .map_or("?", |g| program.concepts[g.ix()].name.as_str());
    format!(
        "`{}` (a `{}`, of group `{group}`) has no place on `{}`, which holds no `{group}`",
        program.objects[obj.ix()].name,
        concept.name,
        program.objects[support.ix()].name
    )
}

/// Plans `program`.
pub fn plan(program: &Program, options: &Options) -> Report {
    plan_interruptible(program, options, None)
}

/// As [`plan`], asking `interrupt` wherever the time limit is looked at: a run on the thread
/// that takes a robot's inputs in takes them in meanwhile, and is cancelled
/// ([`Outcome::Stopped`] with [`Limit::Cancelled`]) when they make it moot.
pub fn plan_interruptible(
    program: &Program,
    options: &Options,
    interrupt: Option<Interrupt<'_>>,
) -> Report {
    plan_in(program, None, options, interrupt)
}

/// As [`plan_interruptible`], with what `program`'s operators tell already read
/// ([`domain::Domain::of`], once for every problem of the domain); read again if `domain`
/// is `None` or does not [fit](domain::Domain::fits) the program.
pub fn plan_in(
    program: &Program,
    domain: Option<&domain::Domain>,
    options: &Options,
    interrupt: Option<Interrupt<'_>>,
) -> Report {
    let started = Instant::now();
    let read;
    let domain = match domain.filter(|d| d.fits(program)) {
        Some(d) => d,
        None => {
            read = domain::Domain::of(program);
            &read
        }
    };
    let outcome = |e| match e {
        SetupError::Inconsistent(reason) => Outcome::Infeasible { reason },
        SetupError::Stopped(limit) => Outcome::Stopped(limit, Progress::default()),
    };
    // The report, and whether transit placements were denied somewhere.
    let run = |transit: bool| match Planner::build_in(
        program,
        std::borrow::Cow::Borrowed(domain),
        options.budget(started, interrupt),
        transit,
    ) {
        Ok(mut planner) => {
            planner.backjump = !options.chronological;
            planner.learn = !options.forget;
            let report = search::run(&mut planner);
            (report, planner.transit_denied.get())
        }
        Err(e) => {
            let report = Report {
                outcome: outcome(e),
                stats: Stats::default(),
            };
            (report, false)
        }
    };
    // Without transit placements first: where a plan exists with the unbounded supports only,
    // it is the plan (the paper's experiments keep theirs). Only a proof that there is none
    // lets objects be put down in transit on a bounded support, and only if the proof denied
    // some goal an expansion for want of them (else the search with them is the same search).
    let (mut report, denied) = run(false);
    if matches!(report.outcome, Outcome::Infeasible { .. }) && denied && allows_transit(program) {
        let first = report.stats;
        tracing::debug!(
            nodes = first.nodes,
            "no plan without transit placements; searching with them"
        );
        report = run(true).0;
        report.stats.nodes += first.nodes;
        report.stats.backtracks += first.backtracks;
        report.stats.nogoods += first.nogoods;
        report.stats.cut += first.cut;
    }
    report.stats.micros = started.elapsed().as_micros() as u64;
    report
}

/// Whether a transit placement could serve a plan of `program`: some operator achieves `on` and
/// some support is bounded.
fn allows_transit(program: &Program) -> bool {
    let on = program.on;
    let achieves_on = program
        .operators
        .iter()
        .any(|op| op.achieves.iter().any(|e| Some(e.predicate) == on));
    achieves_on
        && (0..program.objects.len()).any(|o| program.is_bounded_support(ObjectId(o as u32)))
}

impl<'p> Planner<'p> {
    /// The initial network: every fluent and goal of the problem, their constraints, and one
    /// layout per bounded support. Fails (with the reason) when that alone is inconsistent.
    pub fn new(program: &'p Program) -> Result<Planner<'p>, SetupError> {
        Planner::with_budget(program, Budget::default())
    }

    /// As [`Planner::new`], within `budget` (which the search then keeps to).
    pub fn with_budget(
        program: &'p Program,
        budget: Budget<'p>,
    ) -> Result<Planner<'p>, SetupError> {
        Planner::build(program, budget, false)
    }

    /// As [`Planner::with_budget`], allowing transit placements when `transit` is set.
    pub fn build(
        program: &'p Program,
        budget: Budget<'p>,
        transit: bool,
    ) -> Result<Planner<'p>, SetupError> {
        let domain = std::borrow::Cow::Owned(domain::Domain::of(program));
        Planner::build_in(program, domain, budget, transit)
    }

    /// As [`Planner::build`], with what the operators tell already read: `domain` must be
    /// [`domain::Domain::of`] a program of the same domain.
    pub fn build_in(
        program: &'p Program,
        domain: std::borrow::Cow<'p, domain::Domain>,
        budget: Budget<'p>,
        transit: bool,
    ) -> Result<Planner<'p>, SetupError> {
        debug_assert!(domain.fits(program), "a domain read from another program");
        use SetupError::Inconsistent;
        // Two points per fluent and goal, the origin, and room for the search.
        let points = 1 + 2 * (program.fluents.len() + program.goals.len());
        // The network takes some hundred bytes per point, its edges and trail aside.
        if let Some(limit) = budget.exceeded(points, points.saturating_mul(128)) {
            return Err(SetupError::Stopped(limit));
        }
        let stopped = |b: &Budget| {
            b.out_of_time()
                .map_or(Ok(()), |l| Err(SetupError::Stopped(l)))
        };
        let mut nets = Vec::new();
        let mut sightings_all = Vec::new();
        let all = if transit {
            every_scene(program)
        } else {
            scenes(program)
        };
        for scene in all {
            stopped(&budget)?;
            let empty = scene.observed.is_empty() && scene.goals.is_empty();
            // An empty support is there for transit placements only, which no knowledge binds.
            let built = if empty {
                Layout::bare(program, scene.support).map(|l| (l, Vec::new()))
            } else {
                build_layout(program, &scene)
            };
            let name = &program.objects[scene.support.ix()].name;
            let (layout, sightings) = built.map_err(|_| {
                Inconsistent(if empty {
                    format!("`{name}` cannot lie within `space` at its size and its `at`")
                } else {
                    format!(
                        "the knowledge or the observations on `{name}` are inconsistent in themselves"
                    )
                })
            })?;
            nets.push(SupportNet {
                support: scene.support,
                layout,
                fluents: Vec::new(),
                fluent_causes: Vec::new(),
                hints: Vec::new(),
            });
            sightings_all.push((scene, sightings));
        }
        let mut planner = Planner {
            program,
            net: Network::new(program, nets),
            supports: IdVec::new(),
            budget,
            domain,
            transit,
            backjump: true,
            learn: true,
            transit_denied: std::cell::Cell::new(false),
        };
        let h = program.horizon;
        let bad = |what: &str, label: &str| {
            Inconsistent(format!("the bounds of {what} `{label}` cannot hold"))
        };
        let mut label_nodes = Vec::new();
        for f in &program.fluents {
            stopped(&planner.budget)?;
            let spatial = program.spatial_args(&f.atom);
            let observed =
                f.at.is_some() && spatial.is_some_and(|(_, s)| program.is_bounded_support(s));
            let origin = if observed {
                Origin::Observed
            } else {
                Origin::Initial
            };
            let n = planner
                .add_problem_fluent(f, origin)
                .map_err(|_| bad("fluent", &f.label))?;
            label_nodes.push(n);
        }
        for (gi, g) in program.goals.iter().enumerate() {
            stopped(&planner.budget)?;
            let n = planner
                .add_problem_fluent(g, Origin::Goal)
                .map_err(|_| bad("goal", &g.label))?;
            if satisfied(program, gi) {
                // Already true: the goal is its observation (an alias of it), and the object
                // an observation like any other, kept or re-placed on this support by adherence.
                let seen = program.spatial_args(&g.atom).and_then(|place| {
                    program.fluents.iter().position(|f| {
                        f.at.is_some() && program.spatial_args(&f.atom) == Some(place)
                    })
                });
                if let Some(fi) = seen {
                    planner.net.unify(n, label_nodes[fi]).map_err(|_| {
                        Inconsistent(format!("goal `{}` cannot be its own observation", g.label))
                    })?;
                }
                label_nodes.push(n);
                continue;
            }
            // A goal holds at the end of the plan.
            let end = planner.net.nodes[n].end;
            planner.net.stn.bound(end, Range::exact(h)).map_err(|_| {
                Inconsistent(format!("goal `{}` cannot hold until the horizon", g.label))
            })?;
            label_nodes.push(n);
        }
        for c in &program.constraints {
            stopped(&planner.budget)?;
            let node = |r: &LabelRef| match r {
                LabelRef::Fluent(i) => label_nodes[*i],
                LabelRef::Goal(i) => label_nodes[program.fluents.len() + *i],
            };
            let iv = |n: NodeId, net: &Network| (net.nodes[n].start, net.nodes[n].end);
            let ok = match c {
                LabelConstraint::Relation(a, rel, b) => {
                    let (a, b) = (iv(node(a), &planner.net), iv(node(b), &planner.net));
                    post(&mut planner.net.stn, rel, a, b).is_ok()
                }
                LabelConstraint::Unary(kind, a, range) => {
                    let (s, e) = iv(node(a), &planner.net);
                    post_unary(&mut planner.net.stn, *kind, s, e, *range).is_ok()
                }
            };
            if !ok {
                return Err(Inconsistent(
                    "the problem's `constraint` lines are inconsistent".into(),
                ));
            }
        }
        // Spatial fluents and adherence facts per support.
        for (scene, sightings) in sightings_all {
            let k = planner.supports.next_key();
            let mut info = SupportInfo {
                sightings: Vec::new(),
                nodes: Vec::new(),
                forced: Vec::new(),
                finals: Vec::new(),
                final_objects: Vec::new(),
            };
            for (&(fi, obj), s) in scene.observed.iter().zip(&sightings) {
                let node = label_nodes[fi];
                planner.net.add_spatial(
                    k,
                    SpatialFluent {
                        node,
                        object: obj,
                        rect: s.rect,
                    },
                );
                if !has_goal(program, obj) {
                    info.sightings.push(*s);
                    info.nodes.push(node);
                }
            }
            info.finals = info.sightings.iter().map(|s| s.place).collect();
            info.final_objects = info.sightings.iter().map(|s| s.object).collect();
            for &(gi, obj) in &scene.goals {
                let node = label_nodes[program.fluents.len() + gi];
                let concept = program.objects[obj.ix()].concept;
                let layout = &mut planner.net.supports[k].layout;
                let rect = match layout.places_of(concept) {
                    // Only a concept of a group the support does not hold has no place.
                    [] => return Err(Inconsistent(no_place(program, obj, scene.support))),
                    [place] => *place,
                    // Which instance's place it takes is chosen with the support's adherence.
                    _ => layout.add_rect(),
                };
                planner.net.add_spatial(
                    k,
                    SpatialFluent {
                        node,
                        object: obj,
                        rect,
                    },
                );
                if !info.finals.contains(&rect) {
                    info.finals.push(rect);
                    info.final_objects.push(obj);
                }
            }
            info.forced = forced(
                &mut planner.net.supports[k].layout,
                &info.sightings,
                &planner.budget,
            )
            .map_err(SetupError::Stopped)?;
            planner.final_layout_exists(k, &info)?;
            planner.supports.push(info);
        }
        Ok(planner)
    }

    fn add_problem_fluent(
        &mut self,
        f: &crate::model::FluentDef,
        origin: Origin,
    ) -> Result<NodeId, Inconsistent> {
        let supported = origin != Origin::Goal;
        let n = self.net.add_node(
            NodeKind::Fluent(f.atom.clone()),
            f.label.clone(),
            origin,
            None,
            supported,
        );
        let (s, e) = (self.net.nodes[n].start, self.net.nodes[n].end);
        self.net.stn.bound(s, f.start)?;
        self.net.stn.bound(e, f.end)?;
        self.add_uses(n, &f.uses);
        Ok(n)
    }

    /// Refutes, before any search, a support where two of the final places cannot be kept
    /// apart even with every movable object re-placed (keeping an object only adds
    /// constraints). A pair at a time: cheap for any number of objects.
    fn final_layout_exists(&mut self, k: SupportId, info: &SupportInfo) -> Result<(), SetupError> {
        if self.program.on.is_none() {
            return Ok(());
        }
        let name = &self.program.objects[self.net.supports[k].support.ix()].name;
        let layout = &mut self.net.supports[k].layout;
        let cp = layout.save_state();
        // The objects that cannot be re-placed stay where they were seen.
        let unmovable: Vec<usize> = (0..info.sightings.len())
            .filter(|&i| !info.sightings[i].movable)
            .collect();
        let pinned = keep(layout, &info.sightings, &unmovable, &self.budget).is_some();
        // Places an object is sure to take: its concept has one (an instance's is chosen).
        let sure: Vec<usize> = (0..info.finals.len())
            .filter(|&i| {
                let concept = self.program.objects[info.final_objects[i].ix()].concept;
                layout.places_of(concept).len() == 1
            })
            .collect();
        let rects: Vec<RectVars> = sure.iter().map(|&i| info.finals[i]).collect();
        // An unmovable object that breaks the knowledge is reported by adherence.
        let stuck = if pinned {
            stuck_pair(layout, &rects).map(|(a, b)| (sure[a], sure[b]))
        } else {
            None
        };
        layout.restore(cp);
        let Some((i, j)) = stuck else {
            return Ok(());
        };
        let object = |i: usize| &self.program.objects[info.final_objects[i].ix()].name;
        Err(SetupError::Inconsistent(format!(
            "spatial feasibility on {name}: {} and {} both end on {name}, and the knowledge \
             makes their places intersect",
            object(i),
            object(j)
        )))
    }

    /// Registers ground usages of node `n`.
    pub fn add_uses(&mut self, n: NodeId, uses: &[Usage]) {
        for u in uses {
            let i = self.net.instance(self.program, u.resource, &u.args);
            self.net.add_user(i, n, u.amount);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::fixtures::program;

    fn actions(text: &str) -> Vec<String> {
        let p = program(&[
            ("g5.spl", include_str!("../../../examples/domains/g5.spl")),
            (
                "right.spl",
                include_str!("../../../examples/domains/layout-right.spl"),
            ),
            ("p.spl", text),
        ]);
        match plan(&p, &Options::default()).outcome {
            Outcome::Plan(plan) => plan
                .actions
                .iter()
                .map(|a| format!("{}({})", a.name, a.args.join(", ")))
                .collect(),
            other => panic!("expected a plan: {other:?}"),
        }
    }

    const SEEN: &str = "object fork1 : fork\nobject knife1 : knife\nobject cup1 : cup\n\
        fluent fork: on(fork1, table1) [[0,0],[1,inf)] at [10,14] x [10,26] uses located(fork1) 1\n\
        fluent knife: on(knife1, table1) [[0,0],[1,inf)] at [32,36] x [10,26] uses located(knife1) 1\n\
        goal cup: on(cup1, table1)\n";

    #[test]
    fn a_goal_already_seen_true_moves_its_object_only_if_the_layout_needs_it() {
        // The cup seen where the knowledge allows it: only the knife moves.
        let kept = format!("{SEEN}fluent cupo: on(cup1, table1) [[0,0],[1,inf)] at [25,30] x [14,20] uses located(cup1) 1\n");
        assert_eq!(
            actions(&kept),
            ["pick(knife1, table1)", "place(knife1, table1)"]
        );
        // The cup seen in a corner the knowledge forbids: it is re-placed too.
        let corner = format!("{SEEN}fluent cupo: on(cup1, table1) [[0,0],[1,inf)] at [45,51] x [45,51] uses located(cup1) 1\n");
        let acts = actions(&corner);
        assert!(
            acts.contains(&"place(cup1, table1)".to_string()),
            "{acts:?}"
        );
    }

    fn plain_fluents(n: usize) -> Program {
        let mut text = String::from("horizon 1000\nspace 100\nconcept thing\n");
        for i in 0..n {
            text.push_str(&format!(
                "object o{i} : thing\nfluent f{i}: p(o{i}) [[0,0],[1,inf)]\n"
            ));
        }
        program(&[("p.spl", &text)])
    }

    #[test]
    fn the_time_limit_holds_from_the_first_instruction() {
        // A limit that has run out before planning starts ends the run in set-up, before
        // any search node.
        let report = plan(
            &plain_fluents(10),
            &Options {
                timeout: Some(Duration::ZERO),
                ..Options::default()
            },
        );
        assert!(
            matches!(report.outcome, Outcome::Stopped(Limit::Time, _)),
            "{:?}",
            report.outcome
        );
        assert_eq!(report.stats.nodes, 0);
    }

    #[test]
    fn a_network_too_large_is_refused_before_it_is_allocated() {
        let report = plan(&plain_fluents(5000), &Options::default());
        match report.outcome {
            Outcome::Stopped(Limit::Size { points, limit }, _) => {
                assert!(points > limit, "{points} ≤ {limit}");
            }
            other => panic!("expected a size limit: {other:?}"),
        }
        // Below the limit the same kind of problem plans (nothing to do).
        let small = plan(&plain_fluents(100), &Options::default());
        assert!(
            matches!(small.outcome, Outcome::Plan(_)),
            "{:?}",
            small.outcome
        );
    }

    #[test]
    fn the_memory_limit_holds_in_set_up() {
        // 1000 fluents need a 2001-point network (some 250 KB): refused under 64 KiB before
        // it is built.
        let small = Options {
            memory: Some(64 << 10),
            ..Options::default()
        };
        let report = plan(&plain_fluents(1000), &small);
        assert!(
            matches!(report.outcome, Outcome::Stopped(Limit::Memory { .. }, _)),
            "{:?}",
            report.outcome
        );
    }

    #[test]
    fn refuted_orderings_are_not_explored_again_with_two_arms() {
        // The tidy-up with two arms: the orderings of three users of the arms are not
        // exclusive, and without posting the negation of a refuted one the search re-explored
        // the same schedules (33 609 nodes); with it, well under a thousand.
        let g5 = include_str!("../../../examples/domains/g5.spl")
            .replace("resource arm = 1", "resource arm = 2");
        let p = program(&[
            ("g5.spl", &g5),
            (
                "right.spl",
                include_str!("../../../examples/domains/layout-right.spl"),
            ),
            (
                "tidy.spl",
                include_str!("../../../examples/domains/tidy.spl"),
            ),
        ]);
        let report = plan(&p, &Options::default());
        assert!(matches!(report.outcome, Outcome::Plan(_)));
        assert!(
            report.stats.nodes < 1000,
            "{} search nodes",
            report.stats.nodes
        );
    }
}
