//! A read-only view of the network's parts but its pair sets: what the pair sets and the
//! jobs are computed from, and the questions about nodes every reasoner asks.

use crate::id::IdVec;
use crate::plan::net::ids::{InstanceId, NodeId, SupportId};
use crate::plan::net::node::{Instance, Node, SupportNet};
use crate::plan::net::reason::{Levels, Reasons};
use crate::temporal::moves::{Apart, Tick};
use crate::temporal::sparse::SparseStn;
use crate::temporal::stn::{Cause, TimePoint};

/// One of the temporal network's ways to ask whether `t(y) − t(x) > k` may hold
/// ([`SparseStn::apart`], [`SparseStn::apart_after_newest`]).
pub type AskApart = fn(&SparseStn, TimePoint, TimePoint, i64) -> Option<Apart>;

/// The network's time, nodes, instances, supports, `meets` and reasons, borrowed together
/// ([`crate::plan::net::network::Network::view`]).
#[derive(Clone, Copy, Debug)]
pub struct NetView<'a> {
    /// Time.
    pub stn: &'a SparseStn,
    /// Fluents and actions.
    pub nodes: &'a IdVec<NodeId, Node>,
    /// Resource instances.
    pub instances: &'a IdVec<InstanceId, Instance>,
    /// Bounded supports.
    pub supports: &'a IdVec<SupportId, SupportNet>,
    pub(super) meets: &'a [(NodeId, NodeId, Cause)],
    pub(super) reasons: &'a Reasons,
    pub(super) jobs_changed: Tick,
}

impl<'a> NetView<'a> {
    /// The horizon.
    pub fn horizon(self) -> i64 {
        self.stn.horizon()
    }

    /// The tick of the last change to what the resource jobs are made of
    /// ([`crate::plan::net::network::Network::jobs_changed`]).
    pub fn jobs_changed(self) -> Tick {
        self.jobs_changed
    }

    /// Every `meets` recorded on the way to this state, with what posted it.
    pub fn meets(self) -> &'a [(NodeId, NodeId, Cause)] {
        self.meets
    }

    /// A node that stands for itself and is settled: not an alias of another, not an open
    /// goal.
    pub fn counts(self, n: NodeId) -> bool {
        let node = &self.nodes[n];
        node.alias.is_none() && node.supported
    }

    /// Adds to `out` the levels on which node `n` counts as itself: what made it, and, for a
    /// goal or precondition settled by the search, what settled it (another resolver would
    /// have made it an alias).
    pub fn explain_node(self, n: NodeId, out: &mut Levels) {
        let node = &self.nodes[n];
        self.reasons.add_to(node.cause, out);
        if node.supported {
            self.reasons.add_to(node.supported_cause, out);
        }
    }

    /// Adds to `out` the levels that make `n` stand for [`NetView::root`]`(n)`: the
    /// unifications on the way.
    pub fn explain_root(self, mut n: NodeId, out: &mut Levels) {
        while let Some(a) = self.nodes[n].alias {
            self.reasons.add_to(self.nodes[n].alias_cause, out);
            n = a;
        }
    }

    /// The node a node stands for (itself, or what it was unified with).
    pub fn root(self, mut n: NodeId) -> NodeId {
        while let Some(a) = self.nodes[n].alias {
            n = a;
        }
        n
    }

    /// Can the intervals of `a` and `b` overlap (each starts before the other ends)?
    pub fn may_overlap(self, a: NodeId, b: NodeId) -> bool {
        self.overlap_shown(a, b).is_some()
    }

    /// As [`NetView::may_overlap`], with what shows each side of it: `a` may start before `b`
    /// ends, and `b` before `a` ends. `None` when they cannot overlap.
    pub fn overlap_shown(self, a: NodeId, b: NodeId) -> Option<[Apart; 2]> {
        let (a, b) = (&self.nodes[a], &self.nodes[b]);
        self.spans_overlap_shown((a.start, a.end), (b.start, b.end))
    }

    /// As [`NetView::overlap_shown`], for the spans from `a.0` to `a.1` and from `b.0` to
    /// `b.1`.
    pub fn spans_overlap_shown(
        self,
        a: (TimePoint, TimePoint),
        b: (TimePoint, TimePoint),
    ) -> Option<[Apart; 2]> {
        self.spans_overlap_by(a, b, SparseStn::apart)
    }

    /// As [`NetView::spans_overlap_shown`], each side asked by `ask`.
    pub fn spans_overlap_by(
        self,
        a: (TimePoint, TimePoint),
        b: (TimePoint, TimePoint),
        ask: AskApart,
    ) -> Option<[Apart; 2]> {
        let first = ask(self.stn, a.0, b.1, 0)?;
        Some([first, ask(self.stn, b.0, a.1, 0)?])
    }

    /// The room `a` before `b` (a ends no later than b starts) would leave: the longest
    /// `b.start - a.end` may be as the bounds tell it ([`SparseStn::room`]:
    /// `ub(b.start) − lb(a.end)`, the slack of Cesta, Oddi and Smith). Negative: impossible.
    ///
    /// Nothing comes after a fluent that must last to the horizon: `b` would be an instant at
    /// the horizon, holding for no time at all, so that order is no way out of a conflict.
    pub fn precedence_slack(self, a: NodeId, b: NodeId) -> i64 {
        let (ae, bs) = (self.nodes[a].end, self.nodes[b].start);
        if self.stn.lower(ae) >= self.stn.horizon() || self.stn.distance_at_most(ae, bs, -1) {
            return -1;
        }
        self.stn.upper(bs) - self.stn.lower(ae)
    }

    /// Adds the levels of cause `c` to `out`.
    pub fn add_cause(self, c: Cause, out: &mut Levels) {
        self.reasons.add_to(c, out);
    }
}
