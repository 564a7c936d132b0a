//! Pairs that may still conflict, kept up to date from what changed instead of rescanned.
//!
//! Resource and spatial conflicts are both built from pairs of members (users of a resource
//! instance; spatial fluents on a support) that may still overlap. Whether a pair may overlap
//! only ever goes from yes to no as a branch posts constraints, so each set keeps the pairs
//! found overlapping so far and which members it has paired: [`PairSets::refresh`] drops
//! the pairs that no longer overlap and pairs each new member with the others. A node's
//! cost is then the pairs still open plus its new members, not every pair of the network.
//! Every change goes to the network's trail, so backtracking restores the sets with the rest.
//!
//! Most open pairs do not even need asking again: a resource pair was found open by two
//! answers of the temporal network, each shown by a solution it keeps ([`crate::temporal::moves::Apart::In`]), and
//! such an answer stands while neither member has moved in that solution. With no restore
//! since the last refresh, an answer also stands when no edge posted since may be on a path
//! short enough to change it (`openings.rs`), whatever moved. A refresh asks again only about
//! the others (and every pair after a restore or one that an undo put back).
//!
//! A resource set's pairs are pairs of jobs ([`super::chains`]: a pick, the holding it
//! achieves and the place that ends it, each meeting the next, are one use of the arm). The
//! resolvers order jobs, and two jobs conflict as soon as their spans may overlap, each from
//! its first user that counts to its last (then some two of their users that count may), so
//! the set keeps one pair per pair of jobs, of the users that
//! stand for them: each job's first user (by local index) that counts. Conflicts come out as
//! they would from every pair of users, the first in the users' order being the one of the
//! users that stand for their jobs; there is one pair to keep where there are nine pairs of
//! users. Jobs change (a `meets` links two, a goal settled joins one), so a user is paired
//! with every other that stands for a job when it comes to stand for its own or its job's
//! ends (or those of its part that counts) change; that pairing is on the trail, and undone it is done again at the next
//! refresh (the users it was about may be gone, and their ids taken by new ones).
//!
//! A goal or precondition still open does not count yet: it may be unified with a fluent
//! that does not use what it declares (its uses then go), so a conflict it is in may vanish by
//! itself, and an order posted for it would outlive it. It waits, and is paired with the
//! others once an action achieves it (or leaves the set's concern as an alias).

mod held;
mod jobs;
mod openings;
mod orders;
mod refresh;
mod set;
#[cfg(test)]
mod tests;

pub use jobs::InstanceJobs;
pub use orders::JobOrders;
pub use set::PairSet;

use std::cell::Cell;

use super::ids::{InstanceId, SupportId};
use crate::backtrack::{Backtrack, Level, Trail};
use crate::id::IdVec;
use crate::temporal::moves::Tick;
use openings::Openings;
use set::{Evidence, Order};

/// The pair sets of the network: one per resource instance, one per bounded support, with
/// the jobs of each instance they are built from and their own trail.
#[derive(Clone, Debug)]
pub struct PairSets {
    /// Per resource instance (as many as the network had instances at the last refresh).
    resource: IdVec<InstanceId, PairSet>,
    /// Per bounded support.
    spatial: IdVec<SupportId, PairSet>,
    /// The jobs of the resource instances as the sets were last refreshed with.
    jobs: InstanceJobs,
    /// When the sets were last brought up to date ([`PairSets::refresh`]). A restore leaves
    /// it: what it moves back is stamped as moving, and the pairs it puts back are asked
    /// about again.
    refreshed: Tick,
    /// Per member of the set being refreshed: when it last moved (reused buffer).
    member_moves: Vec<Tick>,
    /// Per member of the resource set being refreshed: which of the answers kept about its
    /// pairs the edges posted since the last refresh may have changed.
    openings: Openings,
    /// Per member of the resource set being refreshed: whether its pairs may need a look
    /// ([`PairSets::note_untouched`]; empty when every pair does).
    touched: Vec<bool>,
    /// Whether the answers the last refresh kept were about the network as it is now, grown
    /// by what was posted since: no restore went back past that refresh ([`PairUndo::Refreshed`]).
    answers_hold: bool,
    trail: Trail<PairUndo>,
}

impl Default for PairSets {
    fn default() -> Self {
        PairSets {
            resource: IdVec::new(),
            spatial: IdVec::new(),
            jobs: InstanceJobs::default(),
            refreshed: Tick::NEVER,
            member_moves: Vec::new(),
            openings: Openings::default(),
            touched: Vec::new(),
            answers_hold: false,
            trail: Trail::default(),
        }
    }
}

/// Which pair set: a resource instance's or a support's.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SetRef {
    /// Users of resource instance `i`.
    Resource(InstanceId),
    /// Spatial fluents on bounded support `k`.
    Spatial(SupportId),
}

/// One change to a pair set, as the trail keeps it.
#[derive(Clone, Copy, Debug)]
pub enum PairUndo {
    /// A pair was pushed.
    Added(SetRef),
    /// The pair at `index` was swap-removed.
    Removed(SetRef, u32, (u32, u32)),
    /// `scanned` was `old`.
    Scanned(SetRef, u32),
    /// A member was pushed on the waiting list.
    Waits(SetRef),
    /// The waiting member at `index` was swap-removed.
    Paired(SetRef, u32, u32),
    /// User `.1` of instance `.0` was paired with every other that stands for a job: undone,
    /// it is paired again at the next refresh.
    Entered(InstanceId, u32),
    /// A refresh: undone, the network goes back past it, and what it kept holds no more.
    Refreshed,
}

impl PairSets {
    /// The open pairs of resource instance `i` (none before its first refresh).
    pub fn of_instance(&self, i: InstanceId) -> &[(u32, u32)] {
        self.resource.get(i).map_or(&[], |s| s.pairs())
    }

    /// The open pairs of bounded support `k`.
    pub fn of_support(&self, k: SupportId) -> &[(u32, u32)] {
        self.spatial.get(k).map_or(&[], |s| s.pairs())
    }

    /// How many open pairs the resource sets hold.
    pub fn resource_pairs(&self) -> usize {
        self.resource.iter().map(|s| s.pairs().len()).sum()
    }

    fn set_mut(&mut self, r: SetRef) -> &mut PairSet {
        match r {
            SetRef::Resource(i) => &mut self.resource[i],
            SetRef::Spatial(k) => &mut self.spatial[k],
        }
    }

    fn set(&self, r: SetRef) -> &PairSet {
        match r {
            SetRef::Resource(i) => &self.resource[i],
            SetRef::Spatial(k) => &self.spatial[k],
        }
    }

    fn add_pair(&mut self, r: SetRef, pair: (u32, u32), evidence: Evidence) {
        let set = self.set_mut(r);
        set.pairs.push(pair);
        set.evidence.push(evidence);
        set.orders
            .push([Cell::new(Order::Unasked), Cell::new(Order::Unasked)]);
        self.trail.push(PairUndo::Added(r));
    }

    /// Undoes one change of the trail.
    fn undo(&mut self, u: PairUndo) {
        match u {
            PairUndo::Added(r) => {
                let set = self.set_mut(r);
                set.pairs.pop();
                set.evidence.pop();
                set.orders.pop();
            }
            PairUndo::Removed(r, index, pair) => {
                let set = self.set_mut(r);
                unswap(&mut set.pairs, index as usize, pair);
                // Asked again at the next refresh (every pair is, after a restore).
                unswap(&mut set.evidence, index as usize, Evidence::Ask);
                let unasked = [Cell::new(Order::Unasked), Cell::new(Order::Unasked)];
                unswap(&mut set.orders, index as usize, unasked);
            }
            PairUndo::Scanned(r, old) => self.set_mut(r).scanned = old,
            PairUndo::Waits(r) => {
                self.set_mut(r).waiting.pop();
            }
            PairUndo::Paired(r, index, m) => {
                unswap(&mut self.set_mut(r).waiting, index as usize, m);
            }
            PairUndo::Entered(i, k) => {
                let of = &mut self.jobs.of[i];
                if let Some(seen) = of.seen.get_mut(k as usize) {
                    seen.2 = false;
                }
                of.quiet.forget(); // it has a user to pair again
            }
            PairUndo::Refreshed => self.answers_hold = false,
        }
    }
}

impl Backtrack for PairSets {
    fn save_state(&mut self) -> Level {
        self.trail.save_state()
    }

    fn num_saved(&self) -> usize {
        self.trail.num_saved()
    }

    fn restore(&mut self, level: Level) {
        if let Some(to) = self.trail.drop_saves_from(level) {
            while let Some(u) = self.trail.pop_above(to) {
                self.undo(u);
            }
        }
    }
}

/// Undoes `v.swap_remove(index)`, which took `item` out.
fn unswap<T>(v: &mut Vec<T>, index: usize, item: T) {
    if index == v.len() {
        v.push(item);
    } else {
        let moved = std::mem::replace(&mut v[index], item);
        v.push(moved);
    }
}
