//! Causal feasibility by goal regression (Section III-D of the paper).
//!
//! An open goal or precondition is settled by *unification* with a fluent of the same ground
//! atom already in the network (the two become one fluent), or by *expansion*: a ground
//! operator whose effect is the goal. The operator's variables are bound by matching that
//! effect; variables the effect leaves free are ground over the objects that can fill their
//! places (what the network's fluents hold at that argument position, and every support for
//! the support of `on`).
//!
//! Guard against infinite regress: an expansion may not repeat a ground action that is already
//! on its own chain of regression (the action it serves, the action that one serves, ...). The
//! same operator may still be used again for other arguments, and the same ground action again
//! on another chain. Intermediate placements on a bounded support are invented only when the
//! planner allows transit placements ([`transit`]): otherwise a precondition `on(x, s)` with `s`
//! bounded is settled only by unification, with an observation or a goal the layout already
//! accounts for.

use crate::model::{Arg, GroundAtom, ObjectId, OperatorId, Part, Usage, UsageTemplate};
use crate::plan::net::network::{NodeId, NodeKind, Origin};
use crate::plan::net::reason::Levels;
use crate::plan::search::conflict::Resolver;
use crate::plan::{planner::Planner, reasoners::transit};
use crate::temporal::allen::{End, Range};
use crate::temporal::stn::Inconsistent;
use crate::temporal::{post, post_unary};

/// The open goals, in the order they entered the network.
pub fn open_goals<'a>(p: &'a Planner<'_>) -> impl Iterator<Item = NodeId> + 'a {
    p.net
        .nodes
        .enumerate()
        .filter(|(_, n)| !n.supported && n.alias.is_none())
        .map(|(i, _)| i)
}

fn atom_of<'a>(p: &'a Planner<'_>, n: NodeId) -> Option<&'a GroundAtom> {
    match &p.net.nodes[n].kind {
        NodeKind::Fluent(a) => Some(a),
        NodeKind::Action { .. } => None,
    }
}

/// A resolver of an open goal as [`resolvers`] and [`Pass::count_resolvers`] find it, its
/// arguments borrowed.
#[derive(Clone, Copy, Debug)]
pub enum Found<'a> {
    /// Unify the goal with fluent `with`.
    Unify {
        /// The fluent.
        with: NodeId,
    },
    /// Add `op(args)` for its effect `effect`.
    Expand {
        /// The operator.
        op: OperatorId,
        /// Which of its effects is the goal.
        effect: usize,
        /// Its arguments.
        args: &'a [ObjectId],
    },
}

impl Found<'_> {
    /// The resolver of `goal` it stands for.
    pub fn resolver(self, goal: NodeId) -> Resolver {
        match self {
            Found::Unify { with } => Resolver::Unify { goal, with },
            Found::Expand { op, effect, args } => Resolver::Expand {
                goal,
                op,
                effect,
                args: args.to_vec(),
            },
        }
    }
}

/// What a [`Pass`] works in, kept from pass to pass so that it allocates nothing.
#[derive(Clone, Debug, Default)]
pub struct Grounding {
    binding: Vec<Option<ObjectId>>,
    domains: Vec<Vec<ObjectId>>,
    pick: Vec<usize>,
    args: Vec<ObjectId>,
    /// What each operator's parameters may be, as far as the pass asked ([`Pass`]).
    known: Candidates,
}

/// The [`candidates`] of operators' parameters found in one [`Pass`]: each is a scan of the
/// network's nodes, and the goals of one look at the planner ask the same ones.
#[derive(Clone, Debug, Default)]
struct Candidates {
    /// Operator, parameter, and where its objects lie in `objects`.
    found: Vec<(OperatorId, usize, usize, usize)>,
    objects: Vec<ObjectId>,
    /// Per object: whether it is a candidate of the parameter being found.
    seen: Vec<bool>,
}

impl Candidates {
    /// The candidates of parameter `k` of `op` (into `out`): found before in this pass, or
    /// found now.
    fn fill(&mut self, p: &Planner, op: OperatorId, k: usize, out: &mut Vec<ObjectId>) {
        if let Some(&(_, _, from, to)) = self.found.iter().find(|f| (f.0, f.1) == (op, k)) {
            out.extend_from_slice(&self.objects[from..to]);
            return;
        }
        let start = out.len();
        candidates(p, op, k, out, &mut self.seen);
        let from = self.objects.len();
        self.objects.extend_from_slice(&out[start..]);
        self.found.push((op, k, from, self.objects.len()));
    }
}

/// One look at the planner's open goals, asking about each the resolvers it has: what each
/// operator's parameters may be is found once for all the goals asked about. It borrows the
/// planner, so nothing can change while it lives: what it found holds.
pub struct Pass<'a, 'p> {
    p: &'a Planner<'p>,
    g: &'a mut Grounding,
}

impl<'a, 'p> Pass<'a, 'p> {
    /// A pass over `p`, working in `g` (what a pass before found is forgotten).
    pub fn new(p: &'a Planner<'p>, g: &'a mut Grounding) -> Pass<'a, 'p> {
        g.known.found.clear();
        g.known.objects.clear();
        Pass { p, g }
    }

    /// How many resolvers open goal `goal` has (what [`resolvers`] would list).
    pub fn count_resolvers(&mut self, goal: NodeId) -> usize {
        let mut n = 0;
        each_resolver(self, goal, &mut |_| n += 1);
        n
    }
}

/// Every resolver of open goal `goal`, unifications first (oldest fluent first), then
/// expansions (operators in declaration order, arguments in object order): the branches of
/// the search on it. Notes in [`Planner::transit_denied`] when the limit on transit
/// placements took some away ([`transit::denied`]); counting them ([`Pass::count_resolvers`]) does
/// not, since only a goal branched on can make the search with a larger limit another one.
pub fn resolvers(p: &Planner, goal: NodeId, out: &mut Vec<Resolver>) {
    if transit::denied(p, goal) {
        p.transit_denied.set(true);
    }
    let mut g = Grounding::default();
    each_resolver(&mut Pass::new(p, &mut g), goal, &mut |r| {
        out.push(r.resolver(goal));
    });
}

/// Calls `f` with every resolver of open goal `goal`, in the order of [`resolvers`].
fn each_resolver(pass: &mut Pass<'_, '_>, goal: NodeId, f: &mut dyn FnMut(Found<'_>)) {
    let (p, g) = (pass.p, &mut *pass.g);
    let Some(atom) = atom_of(p, goal) else { return };
    debug_assert!(
        p.net.fluents_of(atom).eq(p
            .net
            .nodes
            .enumerate()
            .filter(|(_, n)| matches!(&n.kind, NodeKind::Fluent(a) if a == atom))
            .map(|(i, _)| i)),
        "the index of fluents by atom is a scan of the nodes"
    );
    for i in p.net.fluents_of(atom) {
        if i != goal && p.net.nodes[i].alias.is_none() && p.net.may_be_equal(goal, i) {
            f(Found::Unify { with: i });
        }
    }
    if transit::denied(p, goal) {
        return;
    }
    for (oi, op) in p.program.operators.iter().enumerate() {
        for (ei, eff) in op.achieves.iter().enumerate() {
            if eff.predicate != atom.predicate || eff.args.len() != atom.args.len() {
                continue;
            }
            let binding = &mut g.binding;
            binding.clear();
            binding.resize(op.params.len(), None);
            let matches = eff.args.iter().zip(&atom.args).all(|(a, v)| match a {
                Arg::Const(c) => c == v,
                Arg::Param(k) => match binding[*k] {
                    Some(b) => b == *v,
                    None => {
                        binding[*k] = Some(*v);
                        true
                    }
                },
            });
            if !matches {
                continue;
            }
            let op_id = OperatorId(oi as u32);
            let params = op.params.len();
            if g.domains.len() < params {
                g.domains.resize_with(params, Vec::new);
            }
            let domains = &mut g.domains[..params];
            for (k, d) in domains.iter_mut().enumerate() {
                d.clear();
                match g.binding[k] {
                    Some(v) => d.push(v),
                    None => g.known.fill(p, op_id, k, d),
                }
            }
            if domains.iter().any(|d| d.is_empty()) {
                continue;
            }
            // Every combination of the domains, first parameter slowest (an odometer).
            let pick = &mut g.pick;
            pick.clear();
            pick.resize(params, 0);
            'combos: loop {
                g.args.clear();
                g.args
                    .extend(pick.iter().zip(domains.iter()).map(|(&i, d)| d[i]));
                let args = &g.args[..];
                if !on_regression_chain(p, goal, op_id, args)
                    && !idle(p, op_id, args)
                    && !moves_fixed(p, op_id, args)
                {
                    f(Found::Expand {
                        op: op_id,
                        effect: ei,
                        args,
                    });
                }
                let mut k = params;
                loop {
                    if k == 0 {
                        break 'combos;
                    }
                    k -= 1;
                    pick[k] += 1;
                    if pick[k] < domains[k].len() {
                        continue 'combos;
                    }
                    pick[k] = 0;
                }
            }
        }
    }
}

/// Adds to `why` the levels on which it rests that open goal `goal` is there and has no
/// resolvers but those [`resolvers`] lists: what made the goal, for every other fluent of its
/// atom the unification that made it an alias or why it cannot be the goal's interval, and
/// every choice in `above` (the choices above, by level) that, decided otherwise, might have
/// brought a fluent to unify with or to draw arguments from ([`crate::plan::reasoners::domain::Reach`]). `false` when a
/// reason is not found.
pub fn explain(
    p: &Planner,
    goal: NodeId,
    above: &mut dyn Iterator<Item = (u32, &crate::plan::search::conflict::Conflict)>,
    why: &mut Levels,
) -> bool {
    use crate::plan::search::conflict::Conflict;
    let Some(atom) = atom_of(p, goal) else {
        return false;
    };
    // Other decisions may bring the goal a fluent: true along this path only.
    why.taint();
    p.net.add_cause(p.net.nodes[goal].cause, why);
    let predicate = atom.predicate.ix();
    let mut depth = 0;
    for (level, c) in above {
        depth = level;
        let matters = match c {
            Conflict::Causal { goal: g } => atom_of(p, *g)
                .is_none_or(|a| p.domain.reach.may_matter(a.predicate.ix(), predicate)),
            // A repair makes placement goals `on(x, s)`.
            Conflict::Adherence { .. } => p
                .program
                .on
                .is_none_or(|on| p.domain.reach.may_matter(on.ix(), predicate)),
            // Orders and sides make no fluent.
            Conflict::Spatial { .. } | Conflict::Resource { .. } => false,
        };
        if matters {
            why.insert(level);
        }
    }
    if why.covers(depth) {
        // Every level is in already and the reason is tainted: the fluents could add nothing
        // (`above` gives every level from 1 to `depth`, and nothing in the network was posted
        // deeper), nor could their not being found (the caller would add every level so far).
        return true;
    }
    let mut found = true;
    for i in p.net.fluents_of(atom).filter(|&i| i != goal) {
        let n = &p.net.nodes[i];
        if n.alias.is_some() {
            p.net.add_cause(n.alias_cause, why);
        } else if !p.net.may_be_equal(goal, i) {
            found &= p.net.explain_not_equal(goal, i, why);
        }
    }
    found
}

/// Objects that can fill parameter `k` of operator `op`: those found at the same argument
/// position of the network's fluents with the predicate of a precondition using `k`, plus
/// every support where `k` is the support of `on`; every object if nothing says (into `out`,
/// sorted, without repeats).
fn candidates(
    p: &Planner,
    op: OperatorId,
    k: usize,
    out: &mut Vec<ObjectId>,
    seen: &mut Vec<bool>,
) {
    let def = &p.program.operators[op.ix()];
    let objects = p.program.objects.len();
    // Marked, then listed in object order: sorted and each once, with no sort.
    seen.clear();
    seen.resize(objects, false);
    let mut mark = |o: ObjectId| {
        if let Some(s) = seen.get_mut(o.ix()) {
            *s = true;
        }
    };
    let mut constrained = false;
    for t in &def.requires {
        for (pos, a) in t.args.iter().enumerate() {
            if *a != Arg::Param(k) {
                continue;
            }
            constrained = true;
            if Some(t.predicate) == p.program.on && pos == 1 {
                (0..objects)
                    .map(|o| ObjectId(o as u32))
                    .filter(|&o| p.program.is_support(o))
                    .for_each(&mut mark);
            }
            for n in &p.net.nodes {
                if let (NodeKind::Fluent(atom), None) = (&n.kind, n.alias) {
                    if atom.predicate == t.predicate {
                        if let Some(&o) = atom.args.get(pos) {
                            mark(o);
                        }
                    }
                }
            }
        }
    }
    if !constrained {
        seen.iter_mut().for_each(|s| *s = true);
    }
    out.extend(
        (0..objects)
            .filter(|&o| seen[o])
            .map(|o| ObjectId(o as u32)),
    );
}

/// Does `op(args)` achieve nothing new: one of its effects is one of its own preconditions
/// (`move(table1, table1)`)?
fn idle(p: &Planner, op: OperatorId, args: &[ObjectId]) -> bool {
    let def = &p.program.operators[op.ix()];
    def.achieves.iter().any(|e| {
        def.requires
            .iter()
            .any(|r| r.predicate == e.predicate && ground(&r.args, args) == ground(&e.args, args))
    })
}

/// Would `op(args)` take a `fixed` object from where it is (end a precondition `on(x, _)` with
/// `x` fixed)? A plan never re-places a fixed object.
fn moves_fixed(p: &Planner, op: OperatorId, args: &[ObjectId]) -> bool {
    let def = &p.program.operators[op.ix()];
    def.requires.iter().enumerate().any(|(k, r)| {
        Some(r.predicate) == p.program.on
            && p.domain.ends.ends[op.ix()].get(k).copied().unwrap_or(false)
            && ground(&r.args, args)
                .first()
                .is_some_and(|&o| p.program.concept_of(o).kind == crate::model::ConceptKind::Fixed)
    })
}

/// Is the ground action `op(args)` already on the regression chain above `goal`?
///
/// Above a transit placement (the goal's own, or one the chain passes through), the object
/// was put down and is taken up again, so the same `pick(b1, table1)` may take it from where
/// it was seen and, later, from where it waited on the same table; and the same
/// `place(cup1, table1)` may put the cup down in transit and, later, in its place. Between two
/// transit placements of a chain no action repeats. What bounds the regress across them:
/// - with a finite [`Planner::transit`], the limit itself (each transit placement counts
///   against it), so nothing above a transit placement counts: an object may wait on the same
///   support as often as the limit allows, again and again;
/// - with [`transit::UNLIMITED`], a transit-bringing action never repeats on one chain (an
///   object waits at most once on a support per chain), and only those count above one.
fn on_regression_chain(p: &Planner, goal: NodeId, op: OperatorId, args: &[ObjectId]) -> bool {
    let limited = p.transit < transit::UNLIMITED;
    let mut past_transit = transit::target(p, goal).is_some();
    let mut cur = p.net.nodes[goal].parent;
    while let Some(action) = cur {
        if past_transit && limited {
            return false;
        }
        let node = &p.net.nodes[action];
        let served = node.parent.map(|f| p.net.nodes[f].origin);
        if let NodeKind::Action { op: o, args: a } = &node.kind {
            if *o == op && a == args && (!past_transit || served == Some(Origin::Transit)) {
                if past_transit {
                    p.transit_cut.set(true); // a second wait, left out unproven
                }
                return true;
            }
        }
        past_transit |= served == Some(Origin::Transit);
        // The action's parent is the fluent it serves; that fluent's parent is the next action.
        cur = node.parent.and_then(|f| p.net.nodes[f].parent);
    }
    false
}

fn ground(args: &[Arg], binding: &[ObjectId]) -> Vec<ObjectId> {
    args.iter()
        .map(|a| match a {
            Arg::Const(c) => *c,
            Arg::Param(k) => binding[*k],
        })
        .collect()
}

fn ground_uses(uses: &[UsageTemplate], binding: &[ObjectId]) -> Vec<Usage> {
    uses.iter()
        .map(|u| Usage {
            resource: u.resource,
            args: ground(&u.args, binding),
            amount: u.amount,
        })
        .collect()
}

/// Adds the ground action `op(args)` whose effect `effect` is `goal`: the action, its
/// preconditions (open), its other effects, their resource usage and the operator's
/// constraints.
pub fn expand(
    p: &mut Planner,
    goal: NodeId,
    op: OperatorId,
    effect: usize,
    args: &[ObjectId],
) -> Result<(), Inconsistent> {
    let program = p.program;
    let def = &program.operators[op.ix()];
    let action = p.net.add_node(
        NodeKind::Action {
            op,
            args: args.to_vec(),
        },
        def.name.clone(),
        Origin::Action,
        Some(goal),
        true,
    );
    let uses = ground_uses(&def.uses, args);
    p.add_uses(action, &uses);
    // A part of the operator, ground with `args`, as a fluent node of the action.
    let fluent = |p: &mut Planner, t: &crate::model::FluentTemplate, origin, supported| {
        let atom = GroundAtom {
            predicate: t.predicate,
            args: ground(&t.args, args),
        };
        let kind = NodeKind::Fluent(atom);
        p.net
            .add_node(kind, t.label.clone(), origin, Some(action), supported)
    };
    let requires: Vec<NodeId> = def
        .requires
        .iter()
        .map(|t| fluent(p, t, Origin::Precondition, false))
        .collect();
    let mut achieves = Vec::with_capacity(def.achieves.len());
    for (i, t) in def.achieves.iter().enumerate() {
        let uses = ground_uses(&t.uses, args);
        let n = if i == effect {
            p.net.set_supported(goal);
            // The goal takes the effect's usage, but for what it already declares.
            for u in &uses {
                let inst = p.net.instance(program, u.resource, &u.args);
                let declared = p.net.instances[inst].users.iter().any(|(n, _)| *n == goal);
                if !declared {
                    p.net.add_user(inst, goal, u.amount);
                }
            }
            goal
        } else {
            let n = fluent(p, t, Origin::Effect, true);
            p.add_uses(n, &uses);
            n
        };
        achieves.push(n);
    }
    // A precondition on a bounded support that this action brings: a transit placement.
    transit::place(p, goal)?;
    let node = |part: Part| match part {
        Part::This => action,
        Part::Requires(k) => requires[k],
        Part::Achieves(k) => achieves[k],
    };
    let interval = |p: &Planner, n: NodeId| (p.net.nodes[n].start, p.net.nodes[n].end);
    for (a, rel, b) in &def.relations {
        let (na, nb) = (node(*a), node(*b));
        let (ia, ib) = (interval(p, na), interval(p, nb));
        post(&mut p.net.stn, rel, ia, ib)?;
        for d in rel.differences() {
            if d.range == Range::exact(0) {
                match (d.x, d.y) {
                    (End::AEnd, End::BStart) | (End::BStart, End::AEnd) => p.net.note_meets(na, nb),
                    (End::BEnd, End::AStart) | (End::AStart, End::BEnd) => p.net.note_meets(nb, na),
                    _ => {}
                }
            }
        }
    }
    for (kind, part, range) in &def.unary {
        let (s, e) = interval(p, node(*part));
        post_unary(&mut p.net.stn, *kind, s, e, *range)?;
    }
    Ok(())
}

/// Settles `goal` as the fluent `with`.
pub fn unify(p: &mut Planner, goal: NodeId, with: NodeId) -> Result<(), Inconsistent> {
    p.net.unify(goal, with)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::{fixtures::exp1, reasoners::adherence, Planner};

    /// The node labelled `label`.
    fn node(p: &Planner, label: &str) -> NodeId {
        p.net.nodes.position(|n| n.label == label).unwrap()
    }

    /// The open goal labelled `label`.
    fn open(p: &Planner, label: &str) -> NodeId {
        open_goals(p)
            .find(|&g| p.net.nodes[g].label == label)
            .unwrap()
    }

    /// Experiment 1 with the repair of the fork and the knife applied, and the fork's new
    /// place brought by its first expansion (a place, whose holding is open).
    fn fork_brought(program: &crate::model::Program) -> Planner<'_> {
        let mut p = Planner::new(program).unwrap();
        adherence::apply(
            &mut p,
            crate::plan::net::network::SupportId::new(0),
            &[0, 1],
            &[],
            &[],
            &[],
        )
        .unwrap();
        let fork_goal = node(&p, "fork_replaced");
        expand_first(&mut p, fork_goal);
        p
    }

    /// Applies the first expansion among `goal`'s resolvers.
    fn expand_first(p: &mut Planner, goal: NodeId) {
        let mut out = Vec::new();
        resolvers(p, goal, &mut out);
        let Some(Resolver::Expand {
            op, effect, args, ..
        }) = out
            .into_iter()
            .find(|r| matches!(r, Resolver::Expand { .. }))
        else {
            panic!("no expansion for the goal")
        };
        expand(p, goal, op, effect, &args).unwrap();
    }

    #[test]
    fn a_goal_is_expanded_by_the_operator_whose_effect_it_is() {
        let program = exp1();
        let mut p = Planner::new(&program).unwrap();
        let cup = node(&p, "cup");
        let mut out = Vec::new();
        resolvers(&p, cup, &mut out);
        let expansions: Vec<String> = out
            .iter()
            .filter_map(|r| match r {
                Resolver::Expand { op, args, .. } => Some(format!(
                    "{}{:?}",
                    program.operators[op.ix()].name,
                    args.iter()
                        .map(|a| program.objects[a.ix()].name.as_str())
                        .collect::<Vec<_>>()
                )),
                _ => None,
            })
            .collect();
        assert_eq!(expansions, ["place[\"cup1\", \"table1\"]"]);
        expand_first(&mut p, cup);
        // The precondition holding(cup1) unifies with the initial holding first.
        let holding = open(&p, "h");
        let mut out = Vec::new();
        resolvers(&p, holding, &mut out);
        assert_eq!(
            out[0],
            Resolver::Unify {
                goal: holding,
                with: node(&p, "held")
            }
        );
        assert!(out[1..]
            .iter()
            .all(|r| matches!(r, Resolver::Expand { .. })));
    }

    /// One pass asked about every open goal, in turn and again, counts what a listing made
    /// afresh for each lists: the candidates it keeps are those a fresh scan finds.
    #[test]
    fn one_pass_over_the_goals_counts_what_fresh_listings_list() {
        let program = exp1();
        let p = fork_brought(&program);
        let goals: Vec<NodeId> = open_goals(&p).collect();
        assert!(goals.len() >= 2, "{goals:?}");
        let fresh: Vec<usize> = goals
            .iter()
            .map(|&g| {
                let mut out = Vec::new();
                resolvers(&p, g, &mut out);
                out.len()
            })
            .collect();
        assert!(fresh.iter().any(|&n| n > 1), "{fresh:?}");
        let mut g = Grounding::default();
        let mut pass = Pass::new(&p, &mut g);
        for _ in 0..2 {
            let counted: Vec<usize> = goals.iter().map(|&n| pass.count_resolvers(n)).collect();
            assert_eq!(counted, fresh);
        }
    }

    #[test]
    fn an_observed_placement_is_only_unified_never_invented() {
        let program = exp1();
        // The fork's new place is reached by a place, which needs a pick of the fork…
        let mut p = fork_brought(&program);
        let holding = open(&p, "h");
        expand_first(&mut p, holding);
        // …whose on(fork1, table1) precondition can only be what was seen.
        let on = open(&p, "o");
        let mut out = Vec::new();
        resolvers(&p, on, &mut out);
        assert!(!out.is_empty());
        assert!(
            out.iter().all(|r| matches!(r, Resolver::Unify { .. })),
            "{out:?}"
        );
    }

    #[test]
    fn a_ground_action_does_not_repeat_on_its_own_regression_chain() {
        let program = exp1();
        let mut p = Planner::new(&program).unwrap();
        let cup = node(&p, "cup");
        let place = program
            .operators
            .iter()
            .position(|o| o.name == "place")
            .unwrap();
        let pick = program
            .operators
            .iter()
            .position(|o| o.name == "pick")
            .unwrap();
        let (cup1, table1, tray1) = (
            program.object("cup1").unwrap(),
            program.object("table1").unwrap(),
            program.object("tray1").unwrap(),
        );
        expand(&mut p, cup, OperatorId(place as u32), 0, &[cup1, table1]).unwrap();
        let h = open_goals(&p).last().unwrap();
        expand(&mut p, h, OperatorId(pick as u32), 0, &[cup1, tray1]).unwrap();
        let on_tray = open_goals(&p).last().unwrap();
        expand(&mut p, on_tray, OperatorId(place as u32), 0, &[cup1, tray1]).unwrap();
        let h2 = open_goals(&p).last().unwrap();
        let mut out = Vec::new();
        resolvers(&p, h2, &mut out);
        let repeats = out.iter().any(|r| matches!(r, Resolver::Expand { op, args, .. } if op.ix() == pick && args == &vec![cup1, tray1]));
        assert!(!repeats, "pick(cup1, tray1) is already on this chain");
        let other = out.iter().any(|r| matches!(r, Resolver::Expand { op, args, .. } if op.ix() == pick && args == &vec![cup1, table1]));
        assert!(
            other,
            "the same operator with other arguments is still offered"
        );
    }

    #[test]
    fn a_fixed_object_is_never_taken_from_where_it_is() {
        let program = crate::plan::fixtures::program(&[
            ("g5.spl", include_str!("../../../../examples/domains/g5.spl")),
            ("left.spl", include_str!("../../../../examples/domains/layout-left.spl")),
            (
                "lamp.spl",
                "concept lamp fixed\nsize lamp [4,4] x [4,4]\nobject lamp1 : lamp\n\
                 fluent lamp: on(lamp1, table1) [[0,0],[1,inf)] at [22,26] x [15,19] uses located(lamp1) 1\n\
                 goal l: on(lamp1, tray1)\n",
            ),
        ]);
        let report = crate::plan::plan(&program, &crate::plan::Options::default());
        match report.outcome {
            crate::plan::Outcome::Infeasible { reason } => {
                assert!(reason.contains("holding(lamp1)"), "{reason}")
            }
            other => panic!("a fixed lamp cannot be moved to the tray: {other:?}"),
        }
    }

    #[test]
    fn an_action_whose_effect_is_its_own_precondition_is_never_offered() {
        let program = crate::plan::fixtures::exp5();
        let p = Planner::new(&program).unwrap();
        let mv = program
            .operators
            .iter()
            .position(|o| o.name == "move")
            .unwrap();
        let (t1, t2) = (
            program.object("table1").unwrap(),
            program.object("table2").unwrap(),
        );
        assert!(idle(&p, OperatorId(mv as u32), &[t1, t1]));
        assert!(!idle(&p, OperatorId(mv as u32), &[t1, t2]));
    }
}
