//! The planner (Section IV of the paper): a backtracking search over conflicts and resolvers
//! on one common network of time, space, resources and causality.
//!
//! - [`planner`]: the set-up from a checked program to the common network;
//! - [`net`]: the common constraint network and the caches kept with it (pair sets, jobs,
//!   job orders, slacks, the fluent index, the reasons of what was posted);
//! - [`reasoners`]: the paper's reasoners (causal, resource, spatial feasibility, adherence,
//!   transit placements), each finding its conflicts and their resolvers;
//! - [`search`]: conflicts and resolvers, which conflict next, backtracking, nogoods;
//! - [`output`]: most-centred placements, the schedule, the plan as data and as JSON;
//! - [`report`]: what a run reports.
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

#[cfg(test)]
pub(crate) mod fixtures;
pub mod net;
pub mod output;
pub mod planner;
pub mod reasoners;
pub mod report;
pub mod search;

use std::time::{Duration, Instant};

use crate::budget::{Budget, Interrupt, Limit};
use crate::model::Program;
pub use output::extract::Plan;
pub use planner::{Planner, SetupError, SupportInfo};
use reasoners::{domain, transit};
pub use report::{Outcome, Progress, Report, Settled, Stats};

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

/// Plans `program`.
pub fn plan(program: &Program, options: &Options) -> Report {
    plan_interruptible(program, options, None)
}

/// As [`plan`], asking `interrupt` wherever the time limit is looked at: a run on the thread
/// that takes a robot's inputs in takes them in meanwhile, and is cancelled
/// ([`Outcome::Stopped`] with [`crate::budget::Limit::Cancelled`]) when they make it moot.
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
    // The report, and what the search noted for the next limit ([`Noted`]).
    let run = |transit: u32| match Planner::build_in(
        program,
        std::borrow::Cow::Borrowed(domain),
        options.budget(started, interrupt),
        transit,
    ) {
        Ok(mut planner) => {
            planner.backjump = !options.chronological;
            planner.learn = !options.forget;
            let report = search::run(&mut planner);
            let noted = Noted {
                denied: planner.transit_denied.get(),
                cut: planner.transit_cut.get(),
                later: planner.later_repair,
            };
            (report, noted)
        }
        Err(e) => {
            let report = Report {
                outcome: outcome(e),
                stats: Stats::default(),
            };
            (report, Noted::default())
        }
    };
    // With no transit placement first, then with at most 1, 2, ... of them ([`next_limit`]).
    // A plan that takes the first repair offered on every support re-places as few objects
    // as any plan can: found with the fewest transit placements that allow it, it is the plan
    // (the paper's experiments keep theirs, with none). Otherwise a larger limit may give a
    // plan that re-places fewer, or a plan at all; but only if the search branched on some
    // goal that the limit denied an expansion (else every branch fails with more allowed as
    // it failed with these). Under a finite limit an object may wait on one support any
    // number of times (the limit bounds the regress), so each of these searches is complete
    // for its limit.
    let (mut report, mut noted) = run(0);
    let mut spent = report.stats;
    let mut limit = 0;
    let transit = allows_transit(program);
    while let Some(next) = next_limit(limit, &report, &noted).filter(|_| transit) {
        limit = next;
        tracing::debug!(limit, "searching with more transit placements");
        let (r, n) = run(limit);
        add_search(&mut spent, &r.stats);
        let stopped = matches!(r.outcome, Outcome::Stopped(..));
        let better = match (&r.outcome, &report.outcome) {
            (Outcome::Plan(a), Outcome::Plan(b)) => {
                (a.replaced(), a.transits()) < (b.replaced(), b.transits())
            }
            (Outcome::Plan(_), _) => true,
            // Stopped or infeasible: the plan so far stands.
            (_, Outcome::Plan(_)) => false,
            // No plan either way: the answer with more allowed is the one to give.
            _ => true,
        };
        noted.denied = n.denied;
        noted.cut = n.cut;
        if better {
            report = r;
            noted.later = n.later;
        }
        if stopped {
            break;
        }
    }
    // "Infeasible" is a proof only if more transit placements could not help: none possible,
    // or no goal was denied one, or the search with no limit cut no wait it could have made.
    if matches!(report.outcome, Outcome::Infeasible { .. }) && transit && noted.cut {
        let most = DEEPENING;
        report.outcome = Outcome::Stopped(Limit::Transit { most }, Progress::default());
    }
    report.stats.nodes = spent.nodes;
    report.stats.backtracks = spent.backtracks;
    report.stats.nogoods = spent.nogoods;
    report.stats.cut = spent.cut;
    report.stats.micros = started.elapsed().as_micros() as u64;
    report
}

/// What a search noted that says whether one with more transit placements may do better.
#[derive(Clone, Copy, Debug, Default)]
struct Noted {
    /// It branched on a goal that its limit denied a transit placement
    /// ([`Planner::transit_denied`]).
    denied: bool,
    /// With no limit, it left out a second wait of an object on a support
    /// ([`Planner::transit_cut`]).
    cut: bool,
    /// Its plan re-places other objects than the first repair offered somewhere
    /// ([`Planner::later_repair`]).
    later: bool,
}

/// The limit on transit placements to search with after one with `limit` (the best answer so
/// far `report`, what the last search noted `noted`), if any: 1, 2, …, [`DEEPENING`] one by one,
/// then no limit. With no limit the regression bounds itself: an object waits at most once on
/// a support per chain (`causal::on_regression_chain`). That finds most plans that need more
/// at once, but it is no proof that there is none: where it cut a wait, a run with no plan
/// ends undecided ([`Limit::Transit`]). A plan found with no limit that makes more transit
/// placements than [`DEEPENING`] + 1 is checked against every limit below its own, each search
/// complete for its limit, so that the plan kept makes the fewest.
fn next_limit(limit: u32, report: &Report, noted: &Noted) -> Option<u32> {
    match &report.outcome {
        Outcome::Stopped(..) => None,
        // The first repair everywhere, with the fewest transit placements up to this limit.
        Outcome::Plan(p) if !noted.later => {
            let fewer = if limit == transit::UNLIMITED {
                DEEPENING + 1
            } else {
                limit + 1
            };
            (limit >= DEEPENING && (fewer as usize) < p.transits()).then_some(fewer)
        }
        // Infeasible, or a plan that a larger limit may better.
        _ => match limit {
            l if l < DEEPENING => noted.denied.then_some(l + 1),
            DEEPENING => noted.denied.then_some(transit::UNLIMITED),
            _ => None,
        },
    }
}

/// How many transit placements [`plan`] allows one by one, each search complete for its
/// limit, before it allows any number.
const DEEPENING: u32 = 4;

/// Adds the search counts of `more` to `to`.
fn add_search(to: &mut Stats, more: &Stats) {
    to.nodes += more.nodes;
    to.backtracks += more.backtracks;
    to.nogoods += more.nogoods;
    to.cut += more.cut;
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
        && (0..program.objects.len())
            .any(|o| program.is_bounded_support(crate::model::ObjectId(o as u32)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::budget::Limit;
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
    fn the_limits_deepen_one_by_one_then_go_and_stop_where_no_more_can_help() {
        let none = Report {
            outcome: Outcome::Infeasible {
                reason: String::new(),
            },
            stats: Stats::default(),
        };
        let noted = |denied, cut| Noted {
            denied,
            cut,
            later: false,
        };
        for l in 0..DEEPENING {
            assert_eq!(next_limit(l, &none, &noted(true, false)), Some(l + 1));
            assert_eq!(
                next_limit(l, &none, &noted(false, false)),
                None,
                "none denied"
            );
        }
        let (denied, quiet) = (noted(true, false), noted(false, false));
        assert_eq!(
            next_limit(DEEPENING, &none, &denied),
            Some(transit::UNLIMITED)
        );
        assert_eq!(next_limit(DEEPENING, &none, &quiet), None);
        // With no limit, nothing is denied; a cut wait makes the answer undecided, not a
        // larger search.
        assert_eq!(
            next_limit(transit::UNLIMITED, &none, &noted(false, true)),
            None
        );
        let stopped = Report {
            outcome: Outcome::Stopped(Limit::Time, Progress::default()),
            stats: Stats::default(),
        };
        assert_eq!(next_limit(0, &stopped, &denied), None, "out of time");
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
