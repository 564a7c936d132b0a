//! Bringing the pair sets up to date: pairs that no longer overlap dropped, new members
//! paired, users that stand anew for their jobs paired with the others.

use super::set::{Evidence, Order, PairSet};
use super::{PairSets, PairUndo, SetRef};
use crate::plan::net::chains::Chains;
use crate::plan::net::ids::{InstanceId, NodeId};
use crate::plan::net::pair_table::PairTable;
use crate::plan::net::view::NetView;
use crate::temporal::moves::{Apart, Tick};

impl PairSets {
    fn members(&self, net: NetView<'_>, r: SetRef) -> usize {
        match r {
            SetRef::Resource(i) => net.instances[i].users.len(),
            SetRef::Spatial(k) => net.supports[k].fluents.len(),
        }
    }

    /// May members `a` and `b` of set `r` still conflict? If so, what shows it. The jobs of
    /// a resource set's users are asked about once per refresh (`asked`).
    fn pair_open(
        &self,
        net: NetView<'_>,
        r: SetRef,
        a: u32,
        b: u32,
        asked: &mut PairTable<Option<[Apart; 2]>>,
    ) -> Option<Evidence> {
        match r {
            SetRef::Resource(i) => {
                let users = &net.instances[i].users;
                let (u, v) = (users[a as usize].0, users[b as usize].0);
                if !(net.counts(u) && net.counts(v)) {
                    return None;
                }
                let of = &self.jobs.of[i];
                if !(of.stands[a as usize] && of.stands[b as usize]) {
                    return None; // one pair per pair of jobs, of the users that stand for them
                }
                let jobs = &self.jobs.chains()[i];
                let (ja, jb) = (jobs.job(a as usize), jobs.job(b as usize));
                if ja == jb {
                    return None; // one use, its parts meeting
                }
                asked
                    .get_or_put(ja, jb, || self.jobs_overlap_shown(net, i, a, b))
                    .map(Evidence::of)
            }
            SetRef::Spatial(k) => {
                let s = &net.supports[k];
                let (fa, fb) = (s.fluents[a as usize], s.fluents[b as usize]);
                (fa.object != fb.object
                    && net.counts(fa.node)
                    && net.counts(fb.node)
                    // Space first: most places are pinned, and their bounds decide at once.
                    && s.layout.may_intersect(fa.rect, fb.rect)
                    && net.may_overlap(fa.node, fb.node))
                .then_some(Evidence::Ask)
            }
        }
    }

    /// Does what showed pair `(a, b)` of set `r` open still stand, with nothing moved since
    /// `since` ([`PairSets::note_member_moves`] done for `r`)?
    fn still_open(
        &self,
        net: NetView<'_>,
        r: SetRef,
        a: u32,
        b: u32,
        evidence: Evidence,
        since: Tick,
    ) -> bool {
        let Evidence::Lanes(first, second) = evidence else {
            return false;
        };
        let moves = net.stn.moves();
        matches!(r, SetRef::Resource(_))
            && self.member_moves[a as usize] <= since
            && self.member_moves[b as usize] <= since
            && moves.kept(first, since)
            && moves.kept(second, since)
    }

    /// Notes, for resource set `r` (after [`PairSets::note_member_moves`] and the openings),
    /// which members' pairs may need a look: where no restore came since the last refresh, no
    /// witness was scattered afresh and the new edges were few enough to mark, a pair of two
    /// members that have not moved and are [settled](Openings::settled) would be found open
    /// as it was by the same evidence, and each of its orders as it was: it needs none.
    fn note_untouched(&mut self, net: NetView<'_>, r: SetRef, since: Tick) {
        let mut touched = std::mem::take(&mut self.touched);
        touched.clear();
        // (After a restore, or past the edges marked, every pair needs a look: no flags.)
        if matches!(r, SetRef::Resource(_))
            && self.openings.usable()
            && net.stn.moves().all_kept(since)
        {
            let openings = &self.openings;
            touched.extend(
                self.member_moves
                    .iter()
                    .enumerate()
                    .map(|(m, &moved)| moved > since || !openings.settled(m as u32)),
            );
        }
        self.touched = touched;
    }

    /// Whether the pair of members `a` and `b` needs no look ([`PairSets::note_untouched`]).
    #[inline]
    fn untouched(&self, a: u32, b: u32) -> bool {
        !self.touched.is_empty() && !self.touched[a as usize] && !self.touched[b as usize]
    }

    /// A member that does not count yet but may: an open goal.
    fn waits(&self, net: NetView<'_>, r: SetRef, m: u32) -> bool {
        let n = self.member_node(net, r, m);
        let node = &net.nodes[n];
        node.alias.is_none() && !node.supported
    }

    fn member_node(&self, net: NetView<'_>, r: SetRef, m: u32) -> NodeId {
        match r {
            SetRef::Resource(i) => net.instances[i].users[m as usize].0,
            SetRef::Spatial(k) => net.supports[k].fluents[m as usize].node,
        }
    }

    /// Brings every pair set up to date with the network as it is now.
    pub fn refresh(&mut self, net: NetView<'_>) {
        // Nothing moves while the sets are refreshed: only questions are asked.
        let since = std::mem::replace(&mut self.refreshed, net.stn.now());
        self.trail.push(PairUndo::Refreshed);
        let index = &mut self.jobs.index;
        self.jobs
            .built
            .ensure(net.jobs_changed(), |all| Chains::build_all(net, all, index));
        // A set per instance and support; one of an instance undone since is empty again
        // (its changes were undone with it), ready for the next instance of that id.
        if self.resource.len() < net.instances.len() {
            self.resource
                .resize(net.instances.len(), PairSet::default());
        }
        if self.spatial.len() < net.supports.len() {
            self.spatial.resize(net.supports.len(), PairSet::default());
        }
        for i in net.instances.keys() {
            self.refresh_set(net, SetRef::Resource(i), since);
        }
        for k in net.supports.keys() {
            self.refresh_set(net, SetRef::Spatial(k), since);
        }
        self.answers_hold = true;
    }

    fn refresh_set(&mut self, net: NetView<'_>, r: SetRef, since: Tick) {
        let quiet = match r {
            SetRef::Resource(i) => self.is_quiet(net, i),
            SetRef::Spatial(_) => false,
        };
        // (A debug build refreshes it all the same, to check that nothing comes of it.)
        if quiet && !cfg!(debug_assertions) {
            return;
        }
        let before = (quiet && cfg!(debug_assertions)).then(|| self.quiet_state(r));
        let mut asked = std::mem::take(&mut self.jobs.asked);
        if let SetRef::Resource(i) = r {
            self.refresh_jobs(net, i);
            asked.begin(self.jobs.chains()[i].jobs());
        }
        self.refresh_pairs(net, r, since, &mut asked);
        match r {
            SetRef::Resource(i) => {
                self.pair_entering(net, i, &mut asked);
                self.refresh_orders(net, i, since);
                self.note_job_ends(net, i);
                self.note_quiet(net, i);
            }
            SetRef::Spatial(_) => self.pair_new_members(net, r, &mut asked),
        }
        self.jobs.asked = asked;
        if let Some(before) = before {
            assert!(
                before == self.quiet_state(r),
                "a quiet instance changed in its refresh"
            );
        }
    }

    /// Pairs each user of instance `i` that stands anew for its job (or for one with other
    /// ends) with every other one that stands for a job, where their pair is not in the set.
    fn pair_entering(
        &mut self,
        net: NetView<'_>,
        i: InstanceId,
        asked: &mut PairTable<Option<[Apart; 2]>>,
    ) {
        let r = SetRef::Resource(i);
        let of = &mut self.jobs.of[i];
        if of.entering.is_empty() {
            return;
        }
        let entering = std::mem::take(&mut of.entering);
        let mut held = std::mem::take(&mut self.jobs.held);
        let chains = &self.jobs.chains()[i];
        let jobs = entering.iter().map(|&m| chains.job(m as usize));
        held.begin(chains.jobs() as usize, jobs);
        for &(a, b) in &self.resource[i].pairs {
            held.put(chains.job(a as usize), chains.job(b as usize));
        }
        let n = net.instances[i].users.len() as u32;
        for &m in &entering {
            self.trail.push(PairUndo::Entered(i, m));
            for x in 0..n {
                let (of, chains) = (&self.jobs.of[i], &self.jobs.chains()[i]);
                if x == m || !of.stands[x as usize] {
                    continue;
                }
                let (jm, jx) = (chains.job(m as usize), chains.job(x as usize));
                if held.get(jm, jx) {
                    continue;
                }
                if let Some(evidence) = self.pair_open(net, r, m.min(x), m.max(x), asked) {
                    held.put(jm, jx);
                    self.add_pair(r, (m.min(x), m.max(x)), evidence);
                }
            }
        }
        self.jobs.held = held;
        self.jobs.of[i].entering = entering;
    }

    /// Forgets what no longer stands of the two job precedences of every pair of instance
    /// `i`: one shown by a kept solution in which neither of its points has moved since
    /// `since` stands; the others are asked again when a survey needs them
    /// ([`PairSets::job_orders`]).
    fn refresh_orders(&mut self, net: NetView<'_>, i: InstanceId, since: Tick) {
        let set = &self.resource[i];
        let moves = net.stn.moves();
        for (&(a, b), kept) in set.pairs.iter().zip(&set.orders) {
            if self.untouched(a, b) {
                continue;
            }
            let unmoved =
                self.member_moves[a as usize] <= since && self.member_moves[b as usize] <= since;
            for (side, order) in kept.iter().enumerate() {
                let (before, after) = if side == 0 { (a, b) } else { (b, a) };
                let now = match order.get() {
                    Order::Shown(lane) if unmoved && moves.kept(lane, since) => continue,
                    Order::Unasked => None,
                    o => self.openings.order_now(
                        net.stn,
                        (before, after),
                        !matches!(o, Order::Refused),
                        unmoved,
                    ),
                };
                order.set(match now {
                    Some(true) => Order::Searched,
                    Some(false) => Order::Refused,
                    None => Order::Unasked,
                });
            }
        }
    }

    fn refresh_pairs(
        &mut self,
        net: NetView<'_>,
        r: SetRef,
        since: Tick,
        asked: &mut PairTable<Option<[Apart; 2]>>,
    ) {
        self.note_member_moves(net, r);
        if let SetRef::Resource(i) = r {
            self.note_openings(net, i, since);
        }
        self.note_untouched(net, r, since);
        let mut i = 0;
        while i < self.set(r).pairs.len() {
            let (a, b) = self.set(r).pairs[i];
            if self.untouched(a, b) {
                i += 1;
                continue; // open as it was, its orders as they were
            }
            let evidence = self.set(r).evidence[i];
            if self.still_open(net, r, a, b, evidence, since) {
                i += 1;
                continue;
            }
            let unmoved =
                || self.member_moves[a as usize] <= since && self.member_moves[b as usize] <= since;
            if matches!(r, SetRef::Resource(_))
                && self.openings.still_overlap(net.stn, a, b, unmoved())
            {
                // Open as it was, though no kept solution may show it any more.
                self.set_mut(r).evidence[i] = Evidence::Ask;
                i += 1;
                continue;
            }
            if let Some(now) = self.pair_open(net, r, a, b, asked) {
                self.set_mut(r).evidence[i] = now;
                i += 1;
                continue;
            }
            let set = self.set_mut(r);
            set.pairs.swap_remove(i);
            set.evidence.swap_remove(i);
            set.orders.swap_remove(i);
            self.trail.push(PairUndo::Removed(r, i as u32, (a, b)));
        }
    }

    /// Pairs the members of spatial set `r` that are new or counted only since the last
    /// refresh with the others.
    fn pair_new_members(
        &mut self,
        net: NetView<'_>,
        r: SetRef,
        asked: &mut PairTable<Option<[Apart; 2]>>,
    ) {
        // Members that waited and count now: paired with every member scanned so far
        // (another one that counts only now, once).
        let mut w = 0;
        while w < self.set(r).waiting.len() {
            let m = self.set(r).waiting[w];
            if self.waits(net, r, m) {
                w += 1;
                continue;
            }
            self.set_mut(r).waiting.swap_remove(w);
            self.trail.push(PairUndo::Paired(r, w as u32, m));
            for a in 0..self.set(r).scanned {
                if a == m || self.set(r).waiting[w..].contains(&a) {
                    continue;
                }
                if let Some(evidence) = self.pair_open(net, r, a, m, asked) {
                    self.add_pair(r, (a.min(m), a.max(m)), evidence);
                }
            }
        }
        let (from, to) = (self.set(r).scanned, self.members(net, r) as u32);
        if from == to {
            return;
        }
        for b in from..to {
            if self.waits(net, r, b) {
                self.set_mut(r).waiting.push(b);
                self.trail.push(PairUndo::Waits(r));
                continue;
            }
            for a in 0..b {
                if let Some(evidence) = self.pair_open(net, r, a, b, asked) {
                    self.add_pair(r, (a, b), evidence);
                }
            }
        }
        self.set_mut(r).scanned = to;
        self.trail.push(PairUndo::Scanned(r, from));
    }
}
