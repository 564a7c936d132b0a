//! The backtracking search (Algorithm *Backtrack* of the paper), iterative and complete.
//!
//! Conflict choice (h_conf): first any spatial or resource conflict that nothing resolves (a
//! dead end whatever else is decided); then every support's adherence decision (it creates the
//! placement goals everything else depends on); then any spatial or resource conflict with no
//! resolver left (a dead end: backtrack now) or exactly one (apply it: it is implied); then
//! spatial feasibility, most constrained first; then open goals, fewest resolvers first and the
//! newest on ties; then resource conflicts, least slack first. Resolver order (h_res) is each
//! module's: repairs by size and rigidity, precedences by slack, unifications before
//! expansions.
//!
//! Every resolver is applied to the one network and undone through its trails on backtrack
//! ([`crate::backtrack`]): each choice holds the [`Level`] it saved.
//! The search is deterministic: the same program gives the same plan.

pub mod conflict;
pub mod nogood;

use crate::backtrack::{Backtrack, Level};
use crate::id::Id;
use crate::plan::net::network::{InstanceId, NodeId, NodeKind};
use crate::plan::net::reason::{Levels, Reasons};
use crate::plan::output::extract;
use crate::plan::planner::Planner;
use crate::plan::reasoners::{adherence, causal, feasibility, resource};
use crate::plan::report::{Outcome, Progress, Report, Stats};
use crate::plan::search::conflict::{Conflict, Resolver};
use crate::plan::search::nogood::{Decision, Literal, Nogoods};

/// The reason of an infeasible answer when no dead end was met.
const EXHAUSTED: &str = "no plan: every resolver of every conflict was tried";

/// Scratch space of conflict detection, reused from node to node.
#[derive(Default)]
struct Scratch {
    resource: resource::Scratch,
    order: Vec<(u32, u32)>,
    /// The levels the failure at hand rests on.
    why: Levels,
    /// Another set of levels, for the reason of one implied resolver or negation.
    tmp: Levels,
    /// Conflict selection's: the conflicts with one resolver found, ...
    forced: Vec<Conflict>,
    /// ... the users of the resource conflict with the least room so far, ...
    best_users: Vec<NodeId>,
    /// ... the open goals, one conflict's resolvers, and the grounding of expansions.
    open: Vec<NodeId>,
    resolvers: Vec<Resolver>,
    grounding: causal::Grounding,
}

/// The repairs an adherence decision has not offered yet: those of the size at hand, in order,
/// then each larger size. Each repair's resolvers are listed only when the search reaches
/// it, from the state the decision was made in: the same resolvers, in the same order, as a
/// list made at once.
struct Repairs {
    /// The next size to list.
    size: usize,
    /// The largest size.
    max: usize,
    /// The repairs of the size before `size` not yet offered.
    pending: std::vec::IntoIter<crate::spatial::repair::Repair>,
    /// The parts the repairs are listed by, once the first size is listed (from the layout
    /// at the choice, which each listing starts from again).
    parts: Option<crate::spatial::parts::Parts>,
}

struct Choice {
    /// The network's state when the choice was made, for each resolver to start from.
    level: Level,
    conflict: Conflict,
    resolvers: Vec<Resolver>,
    next: usize,
    /// For an adherence decision: the repairs to offer once these resolvers run out.
    more: Option<Repairs>,
    /// For an adherence decision: whether its first repair's resolvers ran out.
    grown: bool,
    /// The levels the failures of its branches so far rest on, its own left out.
    failed: Levels,
    /// How many nodes the network had when the choice was made (they outlive its branches).
    nodes: usize,
}

/// What a choice's vectors are made of, kept for the next choice.
#[derive(Default)]
struct Spare {
    resolvers: Vec<Resolver>,
    failed: Levels,
}

enum Selection {
    /// No conflict left.
    Done,
    /// Branch on this conflict.
    Pick(Conflict),
    /// Conflicts with exactly one resolver each: they are implied.
    Forced(Vec<(Conflict, Resolver)>),
    /// A conflict with no resolver: this node fails.
    DeadEnd(Conflict),
}

/// Searches from the planner's initial network, within its budget.
///
/// A failure (a conflict with no resolver, a resolver that cannot be posted, a choice whose
/// resolvers all failed) comes with the set of decision levels it rests on ([`Levels`]: from
/// the causes of the temporal edges that make the resolvers impossible, and of the nodes and
/// uses that make the conflict; every level so far where no finer reason is known). The
/// search goes back to the deepest of them, past choices that played no part (their other
/// resolvers would fail the same way), and a choice whose resolvers all failed fails for the
/// union of its branches' reasons: conflict-directed backjumping. An exhausted choice whose
/// reason rests on constraints alone is kept as a nogood ([`crate::plan::search::nogood`]) that cuts any
/// later branch making the same decisions ([`Planner::learn`]). With [`Planner::backjump`]
/// off every failure rests on every level: chronological backtracking.
pub fn run(p: &mut Planner) -> Report {
    let mut stats = Stats::default();
    let mut stack: Vec<Choice> = Vec::new();
    let mut buf = Scratch::default();
    let mut spare: Vec<Spare> = Vec::new();
    let mut nogoods = Nogoods::default();
    // Every dead end met, by description: the most frequent one explains an infeasible answer.
    let mut dead_ends: Vec<(String, u32)> = Vec::new();
    let mut note = |p: &Planner, c: &Conflict| {
        let d = describe(p, c);
        match dead_ends.iter_mut().find(|(k, _)| *k == d) {
            Some((_, n)) => *n += 1,
            None => dead_ends.push((d, 1)),
        }
    };
    let finish = |outcome, mut stats: Stats, nogoods: &Nogoods| {
        stats.nogoods = nogoods.learnt;
        stats.cut = nogoods.pruned;
        Report { outcome, stats }
    };
    // How far the search got, for a run that stops: the depth and the choice at the top.
    let progress = |p: &Planner, stack: &[Choice]| Progress {
        depth: stack.len(),
        open: stack.last().map(|c| name(p, &c.conflict)),
    };
    loop {
        if let Some(limit) = p.budget.exceeded(p.net.stn.len(), p.net.stn.bytes()) {
            return finish(
                Outcome::Stopped(limit, progress(p, &stack)),
                stats,
                &nogoods,
            );
        }
        let depth = stack.len() as u32;
        p.net.set_cause(Reasons::decision(depth));
        // Whether the node fails, the reason then in `buf.why`.
        let mut failing = false;
        match settle(p, &mut buf, &stack) {
            Next::Done => {
                stats.settled = settled(p, &stack);
                p.later_repair = stack
                    .iter()
                    .any(|c| matches!(c.conflict, Conflict::Adherence { .. }) && c.grown);
                return finish(Outcome::Plan(extract::extract(p)), stats, &nogoods);
            }
            Next::DeadEnd(c) if stack.is_empty() => {
                return finish(
                    Outcome::Infeasible {
                        reason: describe(p, &c),
                    },
                    stats,
                    &nogoods,
                );
            }
            Next::DeadEnd(c) => {
                note(p, &c);
                failing = true;
            }
            Next::Pick(conflict) => {
                let nodes = p.net.nodes.len();
                let level = p.net.save_state();
                nogoods.save_state();
                let mut parts = spare.pop().unwrap_or_default();
                parts.resolvers.clear();
                parts.failed.clear();
                let more = generate(p, &conflict, &mut parts.resolvers, None, &mut buf.resource);
                if parts.resolvers.is_empty() {
                    note(p, &conflict);
                }
                stack.push(Choice {
                    level,
                    conflict,
                    resolvers: parts.resolvers,
                    next: 0,
                    more,
                    grown: false,
                    failed: parts.failed,
                    nodes,
                });
            }
        }
        // Try the next resolver of the deepest choice the failure (if any) leaves; go back
        // while none applies.
        loop {
            // Before anything is declared exhausted: a list cut short by the time limit proves
            // nothing.
            if let Some(limit) = p.budget.exceeded(p.net.stn.len(), p.net.stn.bytes()) {
                return finish(
                    Outcome::Stopped(limit, progress(p, &stack)),
                    stats,
                    &nogoods,
                );
            }
            if failing {
                failing = false;
                let Some(h) = buf.why.max() else {
                    // It rests on no decision: no plan at all (every choice is abandoned).
                    stats.backtracks += stack.len() as u64;
                    let reason = dead_ends
                        .iter()
                        .max_by_key(|(_, n)| *n)
                        .map_or_else(|| EXHAUSTED.into(), |(d, _)| d.clone());
                    return finish(Outcome::Infeasible { reason }, stats, &nogoods);
                };
                while stack.len() > h as usize {
                    let Some(done) = stack.pop() else { break };
                    stats.backtracks += 1;
                    spare.push(Spare {
                        resolvers: done.resolvers,
                        failed: done.failed,
                    });
                }
                nogoods.restore(Level::new(stack.len()));
                buf.why.remove(h);
                if let Some(top) = stack.last_mut() {
                    top.failed.union_with(&buf.why);
                }
            }
            let level = stack.len() as u32;
            let Some(top) = stack.last_mut() else {
                return finish(
                    Outcome::Infeasible {
                        reason: EXHAUSTED.into(),
                    },
                    stats,
                    &nogoods,
                );
            };
            p.net.rewind(top.level);
            if top.next == top.resolvers.len() && top.more.is_some() {
                // An adherence decision offers its next repair only now.
                let conflict = top.conflict.clone();
                let more = top.more.take();
                let mut fresh = std::mem::take(&mut top.resolvers);
                fresh.clear();
                let more = generate(p, &conflict, &mut fresh, more, &mut buf.resource);
                if let Some(t) = stack.last_mut() {
                    t.resolvers = fresh;
                    t.next = 0;
                    t.more = more;
                    t.grown = true;
                }
                continue;
            }
            if top.next == top.resolvers.len() {
                // Every branch failed: the choice fails for what they rested on and for what
                // made its conflict with these resolvers only (the network is as it was when
                // they were listed), all of it above this level.
                buf.why.clear();
                buf.why.union_with(&top.failed);
                let (choice, above) = stack
                    .split_last()
                    .map_or((None, &[][..]), |(c, a)| (Some(c), a));
                if let Some(choice) = choice {
                    explain_conflict(p, &choice.conflict, above, &mut buf.resource, &mut buf.why);
                }
                buf.why.remove(level);
                if p.backjump && p.learn && !buf.why.is_tainted() {
                    learn(&mut nogoods, &stack, &buf.why);
                }
                failing = true;
                continue;
            }
            let r = top.resolvers[top.next].clone();
            // The resolvers tried before this one failed: when they are constraints, their
            // negations hold in every plan left to find (the branches become disjoint), for
            // the reasons those branches failed.
            buf.tmp.clear();
            buf.tmp.union_with(&top.failed);
            buf.tmp.insert(level);
            let refuted_cause = p.net.derive(&buf.tmp);
            p.net.set_cause(refuted_cause);
            let refuted: Result<(), _> = top.resolvers[..top.next]
                .iter()
                .try_for_each(|q| negate(p, q));
            top.next += 1;
            stats.nodes += 1;
            p.net.set_cause(Reasons::decision(level));
            match refuted.map(|()| apply(p, &r)) {
                Ok(Ok(())) => {
                    buf.why.clear();
                    if !nogoods.violated(stack.len(), |i| decision(&stack[i]), &mut buf.why) {
                        break;
                    }
                    // The decisions of a nogood, made again: fails for where they were made
                    // and for what refuted the resolvers their choices tried before.
                    for l in buf.why.iter().collect::<Vec<_>>() {
                        buf.why.union_with(&stack[l as usize - 1].failed);
                    }
                }
                Ok(Err(e)) => {
                    // The resolver cannot be posted: for the reason of the refused constraint
                    // where its network can say, else for everything so far.
                    buf.why.clear();
                    buf.why.insert(level);
                    if !(p.backjump && explain_refusal(p, &r, &e, &mut buf.why)) {
                        buf.why.insert_up_to(level);
                    }
                }
                Err(_) => {
                    buf.why.clear();
                    buf.why.insert_up_to(level);
                }
            }
            failing = true;
        }
    }
}

/// The decision the choice has made: the resolver applied and those tried before it.
fn decision(c: &Choice) -> Decision<'_> {
    let made = c.next.saturating_sub(1);
    Decision {
        resolver: &c.resolvers[made],
        tried: &c.resolvers[..made],
    }
}

/// Keeps as a nogood the decisions at the levels `why` (an untainted reason: no plan makes
/// them all), valid while every node they name means what it means now.
fn learn(nogoods: &mut Nogoods, stack: &[Choice], why: &Levels) {
    let mut anchor = 0;
    let mut literals = Vec::new();
    for l in why.iter() {
        let Some(i) = (l as usize).checked_sub(1).filter(|&i| i < stack.len()) else {
            return;
        };
        let d = decision(&stack[i]);
        for r in std::iter::once(d.resolver).chain(d.tried) {
            anchor = anchor.max(anchor_of(r, i, stack));
        }
        literals.push(Literal {
            resolver: d.resolver.clone(),
            negated: d.tried.to_vec(),
        });
    }
    nogoods.learn(literals, anchor);
}

/// The first choice before which everything resolver `r` of the choice at index `at` names
/// existed: nodes by the network's count at each choice; rectangles conservatively `at`.
fn anchor_of(r: &Resolver, at: usize, stack: &[Choice]) -> usize {
    let since = |n: NodeId| {
        stack[..=at]
            .iter()
            .position(|c| c.nodes > n.index())
            .unwrap_or(at)
    };
    match r {
        Resolver::Precede { before, after } => since(*before).max(since(*after)),
        Resolver::Unify { goal, with } => since(*goal).max(since(*with)),
        Resolver::Expand { goal, .. } => since(*goal),
        Resolver::Separate { .. } => at,
        Resolver::Repair { .. } => 0,
    }
}

/// Adds to `why` the levels on which it rests that conflict `c` is there and has no
/// resolvers but those it lists now: every level of `above` (the choices so far), unless it is
/// known more
/// precisely (a resource conflict: [`resource::explain`]; an open goal: [`causal::explain`];
/// two objects that may meet: [`feasibility::explain`]) and the planner backjumps.
fn explain_conflict(
    p: &Planner,
    c: &Conflict,
    above: &[Choice],
    scratch: &mut resource::Scratch,
    why: &mut Levels,
) {
    let depth = above.len() as u32;
    let known = p.backjump
        && match c {
            Conflict::Resource { instance, users } => {
                resource::explain(&p.net, *instance, users, scratch, why)
            }
            Conflict::Causal { goal } => {
                let mut levels = above
                    .iter()
                    .enumerate()
                    .map(|(i, choice)| (i as u32 + 1, &choice.conflict));
                causal::explain(p, *goal, &mut levels, why)
            }
            Conflict::Spatial { support, a, b } => {
                feasibility::explain(&p.net, *support, *a, *b, why)
            }
            Conflict::Adherence { .. } => false,
        };
    if !known {
        why.insert_up_to(depth);
    }
}

/// Adds to `why` the levels why resolver `r` could not be posted (`e`: the constraint
/// refused), where it is a single constraint whose network can say: a precedence or a
/// unification (the temporal path its refused edge would close), a side (the layout's path).
/// `false` for the others (expansions and repairs post several kinds of constraints).
fn explain_refusal(
    p: &Planner,
    r: &Resolver,
    e: &crate::temporal::stn::Inconsistent,
    why: &mut Levels,
) -> bool {
    match r {
        Resolver::Precede { .. } | Resolver::Unify { .. } => p.net.explain_refusal(e, why),
        Resolver::Separate {
            support,
            a,
            side,
            b,
        } => {
            let net = &p.net;
            net.supports[*support]
                .layout
                .explain_side(*a, *side, *b, &mut |c| net.add_cause(c, why))
        }
        _ => false,
    }
}

/// The conflicts the final path settled, by kind.
fn settled(p: &Planner, stack: &[Choice]) -> crate::plan::report::Settled {
    let mut s = crate::plan::report::Settled {
        implied: p.net.implied(),
        ..Default::default()
    };
    for c in stack {
        match c.conflict {
            Conflict::Adherence { .. } => s.adherence += 1,
            Conflict::Spatial { .. } => s.spatial += 1,
            Conflict::Causal { .. } => s.causal += 1,
            Conflict::Resource { .. } => s.resource += 1,
        }
    }
    s
}

/// What a node comes to once its implied resolvers are applied.
enum Next {
    Done,
    Pick(Conflict),
    /// A dead end, for the levels in the scratch's `why`.
    DeadEnd(Conflict),
}

/// Applies implied resolvers (conflicts with exactly one resolver) until a real choice, a
/// dead end, or a plan: they are propagation, not choices, and the current node's saved level undoes
/// them. Each is posted for the reasons its alternatives were impossible (`depth`: the levels
/// so far).
fn settle(p: &mut Planner, buf: &mut Scratch, stack: &[Choice]) -> Next {
    let depth = stack.len() as u32;
    loop {
        p.net.refresh();
        match select(p, buf) {
            Selection::Forced(implied) => {
                // Found in one scan; each is re-checked, as an earlier one may have settled it
                // (the first needs no check: nothing was posted since the scan).
                let mut posted = false;
                for (c, r) in implied {
                    if !posted || still_conflicts(&p.net, &c) {
                        posted = true;
                        buf.tmp.clear();
                        explain_conflict(p, &c, stack, &mut buf.resource, &mut buf.tmp);
                        let cause = p.net.derive(&buf.tmp);
                        p.net.set_cause(cause);
                        let posted = apply(p, &r);
                        p.net.set_cause(Reasons::decision(depth));
                        if let Err(e) = posted {
                            buf.why.clear();
                            buf.why.union_with(&buf.tmp);
                            if !(p.backjump && explain_refusal(p, &r, &e, &mut buf.why)) {
                                buf.why.insert_up_to(depth);
                            }
                            return Next::DeadEnd(c);
                        }
                        p.net.note_implied();
                    }
                }
            }
            Selection::Done => return Next::Done,
            Selection::Pick(c) => return Next::Pick(c),
            Selection::DeadEnd(c) => {
                buf.why.clear();
                explain_conflict(p, &c, stack, &mut buf.resource, &mut buf.why);
                return Next::DeadEnd(c);
            }
        }
    }
}

/// Fills `out` with the conflict's resolvers; for adherence, those of the next repair of
/// `more` (default: from the smallest size possible) that has any. Returns the repairs left
/// to offer, if any.
fn generate(
    p: &mut Planner,
    c: &Conflict,
    out: &mut Vec<Resolver>,
    more: Option<Repairs>,
    scratch: &mut resource::Scratch,
) -> Option<Repairs> {
    match c {
        Conflict::Adherence { support } => {
            let k = *support;
            let mut left = more.unwrap_or_else(|| Repairs {
                size: adherence::min_size(p, k),
                max: adherence::max_size(p, k),
                pending: Vec::new().into_iter(),
                parts: None,
            });
            // Skip repairs with no resolver, and sizes with no repair at all.
            loop {
                if let Some(r) = left.pending.next() {
                    adherence::resolvers_of(p, k, &r, out);
                    if !out.is_empty() {
                        return Some(left);
                    }
                } else if left.size <= left.max && p.budget.out_of_time().is_none() {
                    let parts = match left.parts.as_mut() {
                        Some(parts) => parts,
                        None => left.parts.insert(adherence::parts(p, k).ok()?),
                    };
                    left.pending = adherence::repairs(p, k, parts, left.size).into_iter();
                    left.size += 1;
                } else {
                    return None;
                }
            }
        }
        Conflict::Spatial { support, a, b } => {
            feasibility::resolvers(&p.net, *support, *a, *b, out);
            None
        }
        Conflict::Causal { goal } => {
            causal::resolvers(p, *goal, out);
            None
        }
        Conflict::Resource { instance, users } => {
            resource::resolvers(&p.net, *instance, users, scratch, out);
            None
        }
    }
}

fn apply(p: &mut Planner, r: &Resolver) -> Result<(), crate::temporal::stn::Inconsistent> {
    match r {
        Resolver::Repair {
            support,
            moved,
            sides,
            places,
            apart,
        } => adherence::apply(p, *support, moved, sides, places, apart),
        Resolver::Precede { before, after } => p.net.precede(*before, *after),
        Resolver::Separate {
            support,
            a,
            side,
            b,
        } => p.net.supports[*support].layout.separate(*a, *side, *b),
        Resolver::Unify { goal, with } => causal::unify(p, *goal, *with),
        Resolver::Expand {
            goal,
            op,
            effect,
            args,
        } => causal::expand(p, *goal, *op, *effect, args),
    }
}

/// Posts the negation of a resolver that is a single constraint (a precedence, a side); the
/// others (repairs, unifications, expansions) have none and post nothing.
fn negate(p: &mut Planner, r: &Resolver) -> Result<(), crate::temporal::stn::Inconsistent> {
    use crate::temporal::allen::Range;
    let after_strictly = Range::at_least(1);
    match r {
        Resolver::Precede { before, after } => {
            // not (before.end <= after.start): before.end − after.start >= 1
            let (be, as_) = (p.net.nodes[*before].end, p.net.nodes[*after].start);
            p.net.stn.constrain(as_, be, after_strictly)
        }
        Resolver::Separate {
            support,
            a,
            side,
            b,
        } => p.net.supports[*support].layout.exclude(*a, *side, *b),
        _ => Ok(()),
    }
}

/// Which conflict to branch on next.
fn select(p: &Planner, buf: &mut Scratch) -> Selection {
    if let Some(support) = adherence::undecided(p) {
        // A conflict that nothing resolves now stays so whatever is decided (every resolver
        // only adds constraints): fail here, not once under every repair of every support.
        if let Some(c) = dead_end(p, buf) {
            return Selection::DeadEnd(c);
        }
        return Selection::Pick(Conflict::Adherence { support });
    }
    let mut dead: Option<Conflict> = None;
    let forced = &mut buf.forced;
    forced.clear();
    let mut best_spatial: Option<((usize, i64), Conflict)> = None;
    feasibility::for_each_conflict(&p.net, &mut buf.order, &mut |k, a, b| {
        let (count, slack) = feasibility::score(&p.net, k, a, b);
        let c = Conflict::Spatial {
            support: k,
            a: a.node,
            b: b.node,
        };
        if count == 0 {
            dead = Some(c);
            return false;
        }
        if count == 1 {
            forced.push(c.clone());
        }
        if best_spatial
            .as_ref()
            .is_none_or(|(key, _)| (count, slack) < *key)
        {
            best_spatial = Some(((count, slack), c));
        }
        true
    });
    if let Some(c) = dead {
        return Selection::DeadEnd(c);
    }
    // The resource conflict with the least room (its users in `best_users`) is chosen only
    // when nothing else is left.
    let mut best_resource: Option<(i64, InstanceId)> = None;
    let best_users = &mut buf.best_users;
    let best = best_spatial.is_none() && causal::open_goals(p).next().is_none();
    resource::for_each_scored(
        &p.net,
        &mut buf.resource,
        best,
        &mut |instance, users, count, slack| {
            if count <= 1 {
                let c = Conflict::Resource {
                    instance,
                    users: users.to_vec(),
                };
                if count == 0 {
                    dead = Some(c);
                    return false;
                }
                forced.push(c);
            }
            if best_resource.is_none_or(|(s, _)| slack < s) {
                best_resource = Some((slack, instance));
                best_users.clear();
                best_users.extend_from_slice(users);
            }
            true
        },
    );
    if let Some(c) = dead {
        return Selection::DeadEnd(c);
    }
    if !buf.forced.is_empty() {
        let mut implied = Vec::with_capacity(buf.forced.len());
        let one = &mut buf.resolvers;
        for c in buf.forced.drain(..) {
            one.clear();
            match &c {
                Conflict::Spatial { support, a, b } => {
                    feasibility::resolvers(&p.net, *support, *a, *b, one)
                }
                Conflict::Resource { instance, users } => {
                    resource::resolvers(&p.net, *instance, users, &mut buf.resource, one)
                }
                _ => {}
            }
            match one.pop() {
                Some(r) => implied.push((c, r)),
                // (The drain drops the rest: the buffer is empty for the next node.)
                None => return Selection::DeadEnd(c),
            }
        }
        // Tightest first: a precedence with little room often implies the looser ones after it
        // (a new action after the last of a chain is after all of it), which then need no edge.
        implied.sort_by_key(|(_, r)| room(&p.net, r));
        return Selection::Forced(implied);
    }
    if let Some((_, c)) = best_spatial {
        return Selection::Pick(c);
    }
    // Open goals: the one with the fewest resolvers first (fail first), the newest on ties
    // (it completes the chain of regression at hand). One with a single resolver cannot be
    // beaten: stop looking.
    let mut best_goal: Option<(usize, NodeId)> = None;
    buf.open.clear();
    buf.open.extend(causal::open_goals(p));
    let mut pass = causal::Pass::new(p, &mut buf.grounding);
    for &goal in buf.open.iter().rev() {
        let n = pass.count_resolvers(goal);
        if best_goal.is_none_or(|(m, _)| n < m) {
            best_goal = Some((n, goal));
        }
        if n <= 1 {
            break;
        }
    }
    if let Some((_, goal)) = best_goal {
        return Selection::Pick(Conflict::Causal { goal });
    }
    if let Some((_, instance)) = best_resource {
        return Selection::Pick(Conflict::Resource {
            instance,
            users: buf.best_users.clone(),
        });
    }
    Selection::Done
}

/// A spatial or resource conflict with no resolver, if there is one.
fn dead_end(p: &Planner, buf: &mut Scratch) -> Option<Conflict> {
    let mut dead = None;
    feasibility::for_each_conflict(&p.net, &mut buf.order, &mut |k, a, b| {
        if feasibility::score(&p.net, k, a, b).0 > 0 {
            return true;
        }
        dead = Some(Conflict::Spatial {
            support: k,
            a: a.node,
            b: b.node,
        });
        false
    });
    if dead.is_none() {
        resource::for_each_scored(
            &p.net,
            &mut buf.resource,
            false,
            &mut |instance, users, count, _| {
                if count > 0 {
                    return true;
                }
                dead = Some(Conflict::Resource {
                    instance,
                    users: users.to_vec(),
                });
                false
            },
        );
    }
    dead
}

/// The room a resolver leaves (its slack), for ordering implied resolvers.
fn room(net: &crate::plan::net::network::Network, r: &Resolver) -> i64 {
    match r {
        Resolver::Precede { before, after } => net.precedence_slack(*before, *after),
        Resolver::Separate {
            support,
            a,
            side,
            b,
        } => net.supports[*support]
            .layout
            .separation_slack(*a, *side, *b),
        _ => i64::MAX,
    }
}

/// Does the conflict still hold in the network as it is now?
fn still_conflicts(net: &crate::plan::net::network::Network, c: &Conflict) -> bool {
    match c {
        Conflict::Spatial { support, a, b } => {
            let s = &net.supports[*support];
            let rect = |n: NodeId| s.fluents.iter().find(|f| f.node == n).map(|f| f.rect);
            match (rect(*a), rect(*b)) {
                (Some(ra), Some(rb)) => net.may_overlap(*a, *b) && s.layout.may_intersect(ra, rb),
                _ => false,
            }
        }
        Conflict::Resource { instance, users } => net.users_may_conflict(*instance, users),
        _ => true,
    }
}

/// A node as a person reads it: `pick(fork1, table1)`, `holding(cup1)`.
pub fn node_text(p: &Planner, n: NodeId) -> String {
    let program = p.program;
    match &p.net.nodes[n].kind {
        NodeKind::Fluent(atom) => program.atom_text(atom),
        NodeKind::Action { op, args } => {
            let names: Vec<&str> = args
                .iter()
                .map(|o| program.objects[o.ix()].name.as_str())
                .collect();
            format!("{}({})", program.operators[op.ix()].name, names.join(", "))
        }
    }
}

/// One line naming the conflict that could not be resolved.
fn describe(p: &Planner, c: &Conflict) -> String {
    let what = name(p, c);
    match c {
        Conflict::Adherence { support } => {
            let s = &p.program.objects[p.net.supports[*support].support.ix()].name;
            format!("{what}: no re-placement of the movable objects seen on {s} gives a layout that a plan can reach")
        }
        Conflict::Spatial { .. } => {
            format!("{what} can be neither apart in space nor one after the other")
        }
        Conflict::Causal { goal } => format!(
            "causal: nothing in the domain can achieve {}",
            node_text(p, *goal)
        ),
        Conflict::Resource { .. } => format!("{what}, and no ordering of them is possible"),
    }
}

/// What a conflict is about, in a few words: "adherence on table1", "resource arm (capacity 1)
/// is over-used by a and b".
fn name(p: &Planner, c: &Conflict) -> String {
    let program = p.program;
    match c {
        Conflict::Adherence { support } => {
            let s = &program.objects[p.net.supports[*support].support.ix()].name;
            format!("adherence on {s}")
        }
        Conflict::Spatial { support, a, b } => {
            let s = &program.objects[p.net.supports[*support].support.ix()].name;
            format!(
                "spatial feasibility on {s}: {} and {}",
                node_text(p, *a),
                node_text(p, *b)
            )
        }
        Conflict::Causal { goal } => format!("causal: {}", node_text(p, *goal)),
        Conflict::Resource { instance, users } => {
            let inst = &p.net.instances[*instance];
            let key = program.instance_key(inst.resource, &inst.args);
            let who: Vec<String> = users.iter().map(|u| node_text(p, *u)).collect();
            format!(
                "resource {key} (capacity {}) is over-used by {}",
                inst.capacity,
                who.join(" and ")
            )
        }
    }
}
