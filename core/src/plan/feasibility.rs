//! Spatial feasibility (Section III-B of the paper): two spatial fluents on one bounded support
//! that may overlap in time may not have intersecting rectangles.
//!
//! A conflict is a pair of fluents of different objects that may overlap in time and whose
//! rectangles may intersect. Resolvers: order them in time (either way, most slack first),
//! or keep them apart in space (one of four sides, most room first). Time comes first, as in
//! the paper: an object waits for its place to be cleared before it is set down there.

use super::conflict::Resolver;
use super::network::{Network, NodeId, SpatialFluent};
use crate::spatial::layout::Side;

/// Calls `f(support, a, b)` for every conflicting pair; stops when `f` returns `false`.
pub fn for_each_conflict(
    net: &Network,
    f: &mut dyn FnMut(usize, &SpatialFluent, &SpatialFluent) -> bool,
) {
    for (k, s) in net.supports.iter().enumerate() {
        for (i, a) in s.fluents.iter().enumerate() {
            if net.nodes[a.node as usize].alias.is_some() {
                continue;
            }
            for b in &s.fluents[i + 1..] {
                if a.object == b.object || net.nodes[b.node as usize].alias.is_some() {
                    continue;
                }
                if net.may_overlap(a.node, b.node)
                    && s.layout.may_intersect(a.rect, b.rect)
                    && !f(k, a, b)
                {
                    return;
                }
            }
        }
    }
}

/// How many resolvers the pair has, and the most room one of them leaves in time.
pub fn score(net: &Network, k: usize, a: &SpatialFluent, b: &SpatialFluent) -> (usize, i64) {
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

/// The resolvers of a conflicting pair: time orders, then sides, each most slack first.
pub fn resolvers(net: &Network, k: usize, a: NodeId, b: NodeId, out: &mut Vec<Resolver>) {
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
    let layout = &net.supports[k].layout;
    let mut sides: Vec<(i64, Side)> = Side::ALL
        .iter()
        .map(|&s| (layout.separation_slack(fa.rect, s, fb.rect), s))
        .filter(|t| t.0 >= 0)
        .collect();
    sides.sort_by_key(|t| std::cmp::Reverse(t.0));
    out.extend(sides.into_iter().map(|(_, side)| Resolver::Separate {
        support: k,
        a: fa.rect,
        side,
        b: fb.rect,
    }));
}
