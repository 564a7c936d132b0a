//! Spatial feasibility (Section III-B of the paper): two spatial fluents on one bounded support
//! that may overlap in time may not have intersecting rectangles.
//!
//! A conflict is a pair of fluents of different objects that may overlap in time and whose
//! rectangles may intersect. Resolvers: order them in time (either way, most slack first),
//! or keep them apart in space (one of four sides, most room first). Time comes first, as in
//! the paper: an object waits for its place to be cleared before it is set down there.

use crate::plan::net::network::{Network, NodeId, SpatialFluent, SupportId};
use crate::plan::net::reason::Levels;
use crate::plan::search::conflict::Resolver;
use crate::spatial::layout::Side;

/// Calls `f(support, a, b)` for every conflicting pair, in the order of the fluents on each
/// support; stops when `f` returns `false`. The pairs are the open ones the network keeps
/// ([`Network::refresh`] must have run); `order` is scratch space.
pub fn for_each_conflict(
    net: &Network,
    order: &mut Vec<(u32, u32)>,
    f: &mut dyn FnMut(SupportId, &SpatialFluent, &SpatialFluent) -> bool,
) {
    for (k, s) in net.supports.enumerate() {
        order.clear();
        order.extend_from_slice(net.pairs().of_support(k));
        order.sort_unstable();
        for &(a, b) in order.iter() {
            if !f(k, &s.fluents[a as usize], &s.fluents[b as usize]) {
                return;
            }
        }
    }
}

/// How many resolvers the pair has, and the most room one of them leaves in time.
pub fn score(net: &Network, k: SupportId, a: &SpatialFluent, b: &SpatialFluent) -> (usize, i64) {
    let layout = &net.supports[k].layout;
    let times = [
        net.precedence_slack(a.node, b.node),
        net.precedence_slack(b.node, a.node),
    ];
    let count = times.iter().filter(|s| **s >= 0).count()
        + Side::ALL
            .iter()
            .filter(|side| layout.separation_slack(a.rect, **side, b.rect) >= 0)
            .count();
    (count, times[0].max(times[1]))
}

/// Adds to `why` the levels on which it rests that the pair `a`, `b` on support `k` conflicts
/// with no resolvers but the admissible ones: what made and registered the two fluents, and
/// for every time order and side that cannot hold, why not. (In any plan two objects on one
/// support that are there at once are kept apart on some side.) `false` when a reason is not
/// found.
pub fn explain(net: &Network, k: SupportId, a: NodeId, b: NodeId, why: &mut Levels) -> bool {
    let support = &net.supports[k];
    let find = |n: NodeId| support.fluents.iter().position(|f| f.node == n);
    let (Some(ia), Some(ib)) = (find(a), find(b)) else {
        return false;
    };
    for (i, n) in [(ia, a), (ib, b)] {
        net.explain_node(n, why);
        if let Some(&c) = support.fluent_causes.get(i) {
            net.add_cause(c, why);
        }
    }
    let mut found = true;
    for (x, y) in [(a, b), (b, a)] {
        if net.precedence_slack(x, y) < 0 {
            found &= net.explain_no_precedence(x, y, why);
        }
    }
    let (ra, rb) = (support.fluents[ia].rect, support.fluents[ib].rect);
    for side in Side::ALL {
        if support.layout.separation_slack(ra, side, rb) < 0 {
            found &= support
                .layout
                .explain_side(ra, side, rb, &mut |c| net.add_cause(c, why));
        }
    }
    found
}

/// The resolvers of a conflicting pair: time orders, then sides, each most slack first (the
/// side the repair's packing chose before the others).
pub fn resolvers(net: &Network, k: SupportId, a: NodeId, b: NodeId, out: &mut Vec<Resolver>) {
    let find = |n: NodeId| {
        net.supports[k]
            .fluents
            .iter()
            .find(|f| f.node == n)
            .copied()
    };
    let (Some(fa), Some(fb)) = (find(a), find(b)) else {
        return;
    };
    let mut times: Vec<(i64, NodeId, NodeId)> = [(a, b), (b, a)]
        .iter()
        .map(|&(x, y)| (net.precedence_slack(x, y), x, y))
        .filter(|t| t.0 >= 0)
        .collect();
    times.sort_by_key(|t| std::cmp::Reverse(t.0));
    out.extend(
        times
            .into_iter()
            .map(|(_, before, after)| Resolver::Precede { before, after }),
    );
    let support = &net.supports[k];
    let mut sides: Vec<(i64, Side)> = Side::ALL
        .iter()
        .map(|&s| (support.layout.separation_slack(fa.rect, s, fb.rect), s))
        .filter(|t| t.0 >= 0)
        .collect();
    // The side of the packing found for the repair first (it keeps every final place apart
    // at once), then the others by room.
    let hint = support.hint(fa.rect, fb.rect);
    sides.sort_by_key(|t| (Some(t.1) != hint, std::cmp::Reverse(t.0)));
    out.extend(sides.into_iter().map(|(_, side)| Resolver::Separate {
        support: k,
        a: fa.rect,
        side,
        b: fb.rect,
    }));
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::net::network::SupportId;
    use crate::plan::{fixtures::exp1, reasoners::adherence, Planner};

    #[test]
    fn the_cup_and_the_utensils_it_must_wait_for_conflict_and_time_comes_first() {
        let program = exp1();
        let mut p = Planner::new(&program).unwrap();
        adherence::apply(&mut p, SupportId::new(0), &[0, 1], &[], &[], &[]).unwrap();
        // Once an action achieves the cup's placement goal (an open goal does not count yet:
        // it may be unified away).
        let cup_goal = p.net.nodes.position(|n| n.label == "cup").unwrap();
        p.net.set_supported(cup_goal);
        let mut pairs = Vec::new();
        p.net.refresh();
        for_each_conflict(&p.net, &mut Vec::new(), &mut |k, a, b| {
            pairs.push((k, a.node, b.node));
            true
        });
        let fork_obs = p.net.nodes.position(|n| n.label == "fork").unwrap();
        assert!(
            pairs
                .iter()
                .any(|&(_, a, b)| (a, b) == (fork_obs, cup_goal) || (a, b) == (cup_goal, fork_obs)),
            "the cup's place may meet the observed fork: {pairs:?}"
        );
        let mut out = Vec::new();
        resolvers(&p.net, SupportId::new(0), fork_obs, cup_goal, &mut out);
        assert!(
            matches!(out[0], Resolver::Precede { before, after } if before == fork_obs && after == cup_goal),
            "first: the fork leaves before the cup arrives ({:?})",
            out[0]
        );
        assert!(
            out.iter()
                .skip(1)
                .any(|r| matches!(r, Resolver::Separate { .. })),
            "then sides"
        );
        let (count, _) = score(
            &p.net,
            SupportId::new(0),
            &p.net.supports[SupportId::new(0)].fluents[0].clone(),
            &p.net.supports[SupportId::new(0)].fluents[2].clone(),
        );
        assert!(count >= 1);
    }

    #[test]
    fn two_objects_kept_apart_by_the_knowledge_do_not_conflict() {
        let program = exp1();
        let mut p = Planner::new(&program).unwrap();
        adherence::apply(&mut p, SupportId::new(0), &[0, 1], &[], &[], &[]).unwrap();
        let goal = |label: &str| p.net.nodes.position(|n| n.label == label).unwrap();
        let (fork_goal, cup_goal) = (goal("fork_replaced"), goal("cup"));
        let mut found = false;
        p.net.refresh();
        for_each_conflict(&p.net, &mut Vec::new(), &mut |_, a, b| {
            found |= [a.node, b.node].contains(&fork_goal) && [a.node, b.node].contains(&cup_goal);
            true
        });
        assert!(!found, "fork b[10,15] cup: their places never intersect");
    }
}
