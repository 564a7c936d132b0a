//! The job precedences of a resource instance's open pairs, as a survey asks them.

use std::cell::Cell;

use super::set::{Order, PairSet};
use super::PairSets;
use crate::plan::net::chains::Chains;
use crate::plan::net::ids::{InstanceId, NodeId};
use crate::plan::net::view::NetView;
use crate::temporal::stn::TimePoint;

/// The two job precedences of each open pair of one resource instance ([`PairSets::job_orders`]):
/// whether the job of the pair's first user may end before the job of its second starts
/// (side 0), and the other way round (side 1). What a refresh kept or a survey asked since
/// is known; the rest is asked of the temporal network, and remembered until the next
/// refresh when nothing was posted or undone since.
#[derive(Clone, Copy, Debug)]
pub struct JobOrders<'a> {
    net: NetView<'a>,
    set: &'a PairSet,
    chains: &'a Chains,
    current: bool,
}

impl<'a> JobOrders<'a> {
    /// The network asked.
    pub fn net(&self) -> NetView<'a> {
        self.net
    }

    /// The open pairs (local indices).
    pub fn pairs(&self) -> &'a [(u32, u32)] {
        &self.set.pairs
    }

    /// The two users side `side` of pair `k` orders: the last of the one job, the first of
    /// the other.
    pub fn ends(&self, k: usize, side: usize) -> (NodeId, NodeId) {
        self.ends_of(self.set.pairs[k], side)
    }

    /// As [`JobOrders::ends`], for the pair `(a, b)`.
    fn ends_of(&self, (a, b): (u32, u32), side: usize) -> (NodeId, NodeId) {
        let (before, after) = if side == 0 { (a, b) } else { (b, a) };
        self.chains.order(before as usize, after as usize)
    }

    /// Per user (local index) of the instance, into `out`: the earliest its job may end
    /// (`None` when not before the horizon) and the latest it may start. Side `(a, b)` of a
    /// pair then leaves `latest start of b − earliest end of a` if it may be posted
    /// ([`NetView::precedence_slack`]), read from two numbers per user instead of the nodes
    /// and the network's bounds for every pair.
    pub fn job_bounds(&self, out: &mut Vec<(Option<i64>, i64)>) {
        let (stn, nodes, h) = (&self.net.stn, &self.net.nodes, self.net.horizon());
        out.clear();
        out.extend((0..self.chains.users()).map(|k| {
            let (first, last) = self.chains.ends(k);
            let end = stn.lower(nodes[last].end);
            ((end < h).then_some(end), stn.upper(nodes[first].start))
        }));
    }

    /// Whether side `side` of pair `k` may be posted: known, or asked.
    #[inline]
    pub fn admissible(&self, k: usize, side: usize) -> bool {
        match self.known(k, side) {
            Some(known) => known,
            None => self.ask(k, side, self.ends(k, side)),
        }
    }

    /// Whether side `side` of pair `k` may be posted, if known without asking.
    #[inline]
    pub fn known(&self, k: usize, side: usize) -> Option<bool> {
        self.read(&self.set.orders[k][side])
    }

    /// What `cell` (one of the set's) tells, if it still holds.
    #[inline]
    fn read(&self, cell: &Cell<Order>) -> Option<bool> {
        if !self.current {
            return None;
        }
        match cell.get() {
            Order::Unasked => None,
            Order::Refused => Some(false),
            Order::Shown(_) | Order::Searched => Some(true),
        }
    }

    /// Whether side `side` of pair `k`, whose users are `ends` ([`JobOrders::ends`]), may be
    /// posted, if the bounds or a kept solution show it (no search).
    pub fn shown(&self, k: usize, side: usize, ends: (NodeId, NodeId)) -> Option<bool> {
        if let Some(known) = self.known(k, side) {
            return Some(known);
        }
        let (x, y) = self.points(ends);
        let order = Order::of(self.net.stn.apart_shown(x, y, -1)?);
        Some(self.keep(k, side, order))
    }

    /// Whether side `side` of pair `k`, whose users are `ends` ([`JobOrders::ends`]), may be
    /// posted, asked if not known.
    pub fn ask(&self, k: usize, side: usize, ends: (NodeId, NodeId)) -> bool {
        if let Some(known) = self.known(k, side) {
            return known;
        }
        let (x, y) = self.points(ends);
        let order = Order::of(self.net.stn.apart(x, y, -1));
        self.keep(k, side, order)
    }

    /// The end of the one job and the start of the other.
    fn points(&self, (x, y): (NodeId, NodeId)) -> (TimePoint, TimePoint) {
        let nodes = &self.net.nodes;
        (nodes[x].end, nodes[y].start)
    }

    fn keep(&self, k: usize, side: usize, order: Order) -> bool {
        if self.current {
            self.set.orders[k][side].set(order);
        }
        !matches!(order, Order::Refused)
    }
}

impl PairSets {
    /// The job precedences of the pairs of instance `i`, whose jobs are `chains`: what is
    /// known of them since the last refresh, and the means to ask the rest.
    pub fn job_orders<'a>(
        &'a self,
        net: NetView<'a>,
        i: InstanceId,
        chains: &'a Chains,
    ) -> JobOrders<'a> {
        JobOrders {
            net,
            set: &self.resource[i],
            chains,
            // What is known holds while nothing was posted or undone and the jobs are those
            // of the refresh.
            current: net.stn.now() == self.refreshed
                && self
                    .jobs
                    .built
                    .get(net.jobs_changed())
                    .and_then(|all| all.get(i))
                    .is_some_and(|c| std::ptr::eq(c, chains)),
        }
    }
}
