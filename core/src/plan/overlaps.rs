//! Pairs that may still conflict, kept up to date from what changed instead of rescanned.
//!
//! Resource and spatial conflicts are both built from pairs of members (users of a resource
//! instance; spatial fluents on a support) that may still overlap. Whether a pair may overlap
//! only ever goes from yes to no as a branch posts constraints, so each set keeps the pairs
//! found overlapping so far and how many members it has looked at: [`Network::refresh`] drops
//! the pairs that no longer overlap and pairs each new member with the older ones. A node's
//! cost is then the pairs still open plus its new members, not every pair of the network.
//! Every change goes to the network's trail, so backtracking restores the sets with the rest.
//!
//! A goal or precondition still open does not count yet: it may be unified with a fluent
//! that does not use what it declares (its uses then go), so a conflict it is in may vanish by
//! itself, and an order posted for it would outlive it. It waits, and is paired with the
//! others once an action achieves it (or leaves the set's concern as an alias).

use super::network::{Network, NodeId};

/// The open pairs of one set of members (local indices, `a < b`) and how many members have
/// been paired so far.
#[derive(Clone, Debug, Default)]
pub struct PairSet {
    pairs: Vec<(u32, u32)>,
    scanned: u32,
    /// Members scanned while open (unsupported goals), not paired yet.
    waiting: Vec<u32>,
}

impl PairSet {
    /// The pairs that may still overlap, as local member indices.
    pub fn pairs(&self) -> &[(u32, u32)] {
        &self.pairs
    }

    /// Whether members `a` and `b` (local indices) form an open pair.
    pub fn contains(&self, a: u32, b: u32) -> bool {
        let key = (a.min(b), a.max(b));
        self.pairs.contains(&key)
    }
}

/// Which pair set: a resource instance's or a support's.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SetRef {
    /// Users of resource instance `i`.
    Resource(u32),
    /// Spatial fluents on bounded support `k`.
    Spatial(u32),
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
}

impl Network {
    fn set_mut(&mut self, r: SetRef) -> &mut PairSet {
        match r {
            SetRef::Resource(i) => &mut self.instances[i as usize].pairs,
            SetRef::Spatial(k) => &mut self.supports[k as usize].pairs,
        }
    }

    fn set(&self, r: SetRef) -> &PairSet {
        match r {
            SetRef::Resource(i) => &self.instances[i as usize].pairs,
            SetRef::Spatial(k) => &self.supports[k as usize].pairs,
        }
    }

    fn members(&self, r: SetRef) -> usize {
        match r {
            SetRef::Resource(i) => self.instances[i as usize].users.len(),
            SetRef::Spatial(k) => self.supports[k as usize].fluents.len(),
        }
    }

    /// May members `a` and `b` of set `r` still conflict?
    fn pair_open(&self, r: SetRef, a: u32, b: u32) -> bool {
        match r {
            SetRef::Resource(i) => {
                let users = &self.instances[i as usize].users;
                let (u, v) = (users[a as usize].0, users[b as usize].0);
                self.counts(u) && self.counts(v) && self.may_overlap(u, v)
            }
            SetRef::Spatial(k) => {
                let s = &self.supports[k as usize];
                let (fa, fb) = (s.fluents[a as usize], s.fluents[b as usize]);
                fa.object != fb.object
                    && self.counts(fa.node)
                    && self.counts(fb.node)
                    // Space first: most places are pinned, and their bounds decide at once.
                    && s.layout.may_intersect(fa.rect, fb.rect)
                    && self.may_overlap(fa.node, fb.node)
            }
        }
    }

    /// A node that stands for itself and is settled: not an alias of another, not an open
    /// goal.
    fn counts(&self, n: NodeId) -> bool {
        let node = &self.nodes[n as usize];
        node.alias.is_none() && node.supported
    }

    /// A member that does not count yet but may: an open goal.
    fn waits(&self, r: SetRef, m: u32) -> bool {
        let n = self.member_node(r, m);
        let node = &self.nodes[n as usize];
        node.alias.is_none() && !node.supported
    }

    fn member_node(&self, r: SetRef, m: u32) -> NodeId {
        match r {
            SetRef::Resource(i) => self.instances[i as usize].users[m as usize].0,
            SetRef::Spatial(k) => self.supports[k as usize].fluents[m as usize].node,
        }
    }

    /// Brings every pair set up to date with the network as it is now.
    pub fn refresh(&mut self) {
        for i in 0..self.instances.len() {
            self.refresh_set(SetRef::Resource(i as u32));
        }
        for k in 0..self.supports.len() {
            self.refresh_set(SetRef::Spatial(k as u32));
        }
    }

    fn refresh_set(&mut self, r: SetRef) {
        let mut i = 0;
        while i < self.set(r).pairs.len() {
            let (a, b) = self.set(r).pairs[i];
            if self.pair_open(r, a, b) {
                i += 1;
                continue;
            }
            self.set_mut(r).pairs.swap_remove(i);
            self.push_pair_undo(PairUndo::Removed(r, i as u32, (a, b)));
        }
        // Members that waited and count now: paired with every member scanned so far
        // (another one that counts only now, once).
        let mut w = 0;
        while w < self.set(r).waiting.len() {
            let m = self.set(r).waiting[w];
            if self.waits(r, m) {
                w += 1;
                continue;
            }
            self.set_mut(r).waiting.swap_remove(w);
            self.push_pair_undo(PairUndo::Paired(r, w as u32, m));
            for a in 0..self.set(r).scanned {
                if a != m && !self.set(r).waiting[w..].contains(&a) && self.pair_open(r, a, m) {
                    self.set_mut(r).pairs.push((a.min(m), a.max(m)));
                    self.push_pair_undo(PairUndo::Added(r));
                }
            }
        }
        let (from, to) = (self.set(r).scanned, self.members(r) as u32);
        if from == to {
            return;
        }
        for b in from..to {
            if self.waits(r, b) {
                self.set_mut(r).waiting.push(b);
                self.push_pair_undo(PairUndo::Waits(r));
                continue;
            }
            for a in 0..b {
                if self.pair_open(r, a, b) {
                    self.set_mut(r).pairs.push((a, b));
                    self.push_pair_undo(PairUndo::Added(r));
                }
            }
        }
        self.set_mut(r).scanned = to;
        self.push_pair_undo(PairUndo::Scanned(r, from));
    }

    /// Undoes one pair-set change (called by [`Network::restore`]).
    pub(super) fn undo_pair(&mut self, u: PairUndo) {
        match u {
            PairUndo::Added(r) => {
                self.set_mut(r).pairs.pop();
            }
            PairUndo::Removed(r, index, pair) => {
                unswap(&mut self.set_mut(r).pairs, index as usize, pair);
            }
            PairUndo::Scanned(r, old) => self.set_mut(r).scanned = old,
            PairUndo::Waits(r) => {
                self.set_mut(r).waiting.pop();
            }
            PairUndo::Paired(r, index, m) => {
                unswap(&mut self.set_mut(r).waiting, index as usize, m);
            }
        }
    }
}

/// Undoes `v.swap_remove(index)`, which took `item` out.
fn unswap<T: Copy>(v: &mut Vec<T>, index: usize, item: T) {
    if index == v.len() {
        v.push(item);
    } else {
        let moved = v[index];
        v[index] = item;
        v.push(moved);
    }
}

#[cfg(test)]
mod tests {
    use crate::plan::fixtures::program;
    use crate::plan::Planner;

    /// Three holdings of one arm, each `(start lo, start hi)`, ending 50 to 60 after it.
    const TEXT: &str = "resource arm = 1\nconcept thing\n\
        object t0 : thing\nobject t1 : thing\nobject t2 : thing\n\
        fluent h0: holding(t0) [[0,10],[50,70]] uses arm 1\n\
        fluent h1: holding(t1) [[0,10],[50,70]] uses arm 1\n\
        fluent h2: holding(t2) [[0,100],[50,200]] uses arm 1\n";

    fn pairs(p: &Planner) -> Vec<(u32, u32)> {
        let mut v = p.net.instances[0].pairs.pairs().to_vec();
        v.sort();
        v
    }

    #[test]
    fn pairs_follow_the_network_and_undo_with_it() {
        let prog = program(&[("p.spl", TEXT)]);
        let mut p = Planner::new(&prog).unwrap();
        p.net.refresh();
        assert_eq!(pairs(&p), vec![(0, 1), (0, 2), (1, 2)]);
        let m = p.net.mark();
        p.net.precede(0, 2).unwrap();
        p.net.refresh();
        assert_eq!(pairs(&p), vec![(0, 1), (1, 2)]);
        p.net.precede(1, 2).unwrap();
        p.net.refresh();
        assert_eq!(pairs(&p), vec![(0, 1)]);
        p.net.restore(m);
        assert_eq!(pairs(&p), vec![(0, 1), (0, 2), (1, 2)]);
        // A refresh after the undo finds the same as a fresh scan.
        p.net.refresh();
        assert_eq!(pairs(&p), vec![(0, 1), (0, 2), (1, 2)]);
    }
}
