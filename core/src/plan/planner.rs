//! The set-up from a checked program to the planner's state: the common network with the
//! problem's fluents, goals and observations, and what is known of each bounded support.

use crate::backtrack::Backtrack;
use crate::budget::{Budget, Limit};
use crate::id::IdVec;
use crate::model::{LabelConstraint, LabelRef, ObjectId, Program, Usage};
use crate::plan::net::network::{
    Network, NodeId, NodeKind, Origin, SpatialFluent, SupportId, SupportNet,
};
use crate::plan::reasoners::domain;
use crate::scene::{build_layout, every_scene, has_goal, satisfied, scenes};
use crate::spatial::apart::stuck_pair;
use crate::spatial::assign::keep;
use crate::spatial::layout::{Layout, RectVars};
use crate::spatial::repair::{forced, Sighting};
use crate::temporal::allen::Range;
use crate::temporal::stn::Inconsistent;
use crate::temporal::{post, post_unary};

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
    /// places they take is chosen with the repair ([`crate::plan::search::conflict::Resolver::Repair`]'s `places`).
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
    /// How many times a plan may put an object down on a bounded support to pick it up again
    /// ([`crate::plan::reasoners::transit`]; 0: never, [`crate::plan::reasoners::transit::UNLIMITED`]: as often as
    /// the regression allows). Above 0, every bounded support has its layout, the empty ones
    /// too.
    pub transit: u32,
    /// Whether the search jumps back past choices that played no part in a failure
    /// ([`crate::plan::search::run`]); off, it backtracks chronologically. On by default.
    pub backjump: bool,
    /// Whether the search keeps what an exhausted choice proved as a nogood that cuts later
    /// branches making the same decisions ([`crate::plan::search::nogood`]; only when it backjumps). On by
    /// default.
    pub learn: bool,
    /// Set when the search branched on an open goal that was denied the expansions a transit
    /// placement would have given it (none allowed, or [`Planner::transit`] of them made
    /// already): only then can allowing more change the answer.
    pub transit_denied: std::cell::Cell<bool>,
    /// Set when, with no limit on transit placements
    /// ([`crate::plan::reasoners::transit::UNLIMITED`]), the regression left out an action
    /// because it waited its object on the same support already on the chain: a rule that
    /// bounds the search, not one that keeps every plan, so an "infeasible" found with it is
    /// no proof.
    pub transit_cut: std::cell::Cell<bool>,
    /// Set by the search when the plan it found re-places other objects than the first
    /// repair offered on some support (that repair failed): with more transit placements,
    /// a plan may re-place fewer.
    pub later_repair: bool,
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
        Planner::build(program, budget, 0)
    }

    /// As [`Planner::with_budget`], allowing up to `transit` transit placements
    /// ([`Planner::transit`]).
    pub fn build(
        program: &'p Program,
        budget: Budget<'p>,
        transit: u32,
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
        transit: u32,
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
        let all = if transit > 0 {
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
            transit_cut: std::cell::Cell::new(false),
            later_repair: false,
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
