//! Pairs that may still conflict, kept up to date from what changed instead of rescanned.
//!
//! Resource and spatial conflicts are both built from pairs of members (users of a resource
//! instance; spatial fluents on a support) that may still overlap. Whether a pair may overlap
//! only ever goes from yes to no as a branch posts constraints, so each set keeps the pairs
//! found overlapping so far and which members it has paired: [`Network::refresh`] drops
//! the pairs that no longer overlap and pairs each new member with the others. A node's
//! cost is then the pairs still open plus its new members, not every pair of the network.
//! Every change goes to the network's trail, so backtracking restores the sets with the rest.
//!
//! Most open pairs do not even need asking again: a resource pair was found open by two
//! answers of the temporal network, each shown by a solution it keeps ([`Apart::In`]), and
//! such an answer stands while neither member has moved in that solution. A refresh asks
//! again only about pairs with a member that moved since the last one (an undo stamps what it
//! moves back), whose evidence was a search, or that an undo put back.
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

use std::cell::Cell;

use super::chains::Chains;
use super::network::{AskApart, InstanceId, Network, NodeId, SupportId};
use super::pair_table::PairTable;
use crate::id::{Id, IdVec};
use crate::temporal::moves::{Apart, Lane, Tick};
use crate::temporal::sparse::SparseStn;
use crate::temporal::stn::TimePoint;

/// The jobs of the resource instances, kept with the network for its pair sets.
#[derive(Clone, Debug, Default)]
pub struct InstanceJobs {
    /// Per instance: its users' jobs.
    chains: IdVec<InstanceId, Chains>,
    /// Built for every instance at once ([`Chains::build_all`]).
    built: Option<u64>,
    index: super::chains::UserIndex,
    of: IdVec<InstanceId, JobsOf>,
    /// Within one refresh: whether each pair of jobs asked about may overlap, ...
    asked: PairTable<Option<[Apart; 2]>>,
    /// ... and which pairs of jobs have their pair in the set.
    held: PairTable<bool>,
}

/// What the evidence of a user's pairs was about at the last refresh: its job's first and
/// last user, the first and last of them that count, and whether it stood for the job (a user
/// that did not has no pairs, and only that is noted: `NO_USER` for the rest).
type Seen = ((NodeId, NodeId), (NodeId, NodeId), bool);

/// No user (in [`JobsOf::first`] and [`JobsOf::span`]).
const NO_USER: u32 = u32::MAX;

/// No node (in [`Seen`]).
const NO_NODE: NodeId = NodeId::new(u32::MAX);

/// One instance's jobs.
#[derive(Clone, Debug, Default)]
struct JobsOf {
    /// Per user: whether it stands for its job (its first user, by local index, that counts).
    stands: Vec<bool>,
    /// Per user as of the last refresh (what the evidence of its pairs is about, [`Seen`]).
    seen: Vec<Seen>,
    /// Per job: its first and last user that counts, along its chain (local indices;
    /// `NO_USER` if none counts): its span as a conflict sees it.
    span: Vec<(u32, u32)>,
    /// Per job: the start of its span and the end (`None` if no user counts), the points
    /// whether two jobs may overlap is asked about.
    points: Vec<Option<(TimePoint, TimePoint)>>,
    /// Per job: its first user that counts (reused buffer).
    first: Vec<u32>,
    /// Users that stand for a job they did not stand for at the last refresh, or whose job
    /// has other ends (reused buffer).
    entering: Vec<u32>,
    /// Left by a refresh that found the instance with no open pair: its users' and links'
    /// stamps ([`super::network::Instance`]'s `users_changed`, [`Chains::links_changed`]), and
    /// whether each user counted. While all of it holds and no pair is back, the next refresh
    /// would find what this one found, and is skipped ([`Network::is_quiet`]).
    quiet: Option<(u64, u64)>,
    /// Per user, whether it counted (with `quiet`).
    counted: Vec<bool>,
}

/// What the refresh of a quiet resource set must leave as it was (a debug build's check of
/// [`Network::is_quiet`]): how many changes the trail holds, and what the instance's jobs
/// were found to be (who stands for each, what was seen of them, their spans and points).
#[derive(PartialEq)]
struct QuietState {
    trail: usize,
    jobs: Option<JobsFound>,
}

/// [`JobsOf`]'s `stands`, `seen`, `span` and `points`.
type JobsFound = (
    Vec<bool>,
    Vec<Seen>,
    Vec<(u32, u32)>,
    Vec<Option<(TimePoint, TimePoint)>>,
);

/// The open pairs of one set of members (local indices, `a < b`) and how many members have
/// been paired so far.
#[derive(Clone, Debug, Default)]
pub struct PairSet {
    pairs: Vec<(u32, u32)>,
    /// Per pair: what showed it open when it was last looked at.
    evidence: Vec<Evidence>,
    /// Per pair of a resource set: its two job precedences, as far as they have been asked
    /// since the last refresh ([`Network::job_orders`]).
    orders: Vec<[Cell<Order>; 2]>,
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

/// What is known of one of the two job precedences of a resource pair. Asked only when a
/// survey needs it ([`Network::job_orders`]), and kept from refresh to refresh only while a
/// solution the network keeps shows it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Order {
    /// Admissible, shown by a solution the network keeps: it stands while neither the one
    /// job's end nor the other's start moves in it (admissible only ever turns inadmissible
    /// as a branch posts constraints, and the solution keeps showing it).
    Shown(Lane),
    /// Admissible, shown by a search: until the next refresh only.
    Searched,
    /// Not admissible: until the next refresh only.
    Refused,
    /// Not asked since the last refresh.
    Unasked,
}

impl Order {
    fn of(shown: Option<Apart>) -> Order {
        match shown {
            Some(Apart::In(lane)) => Order::Shown(lane),
            Some(Apart::Searched) => Order::Searched,
            None => Order::Refused,
        }
    }
}

/// The two job precedences of each open pair of one resource instance ([`Network::job_orders`]):
/// whether the job of the pair's first user may end before the job of its second starts
/// (side 0), and the other way round (side 1). What a refresh kept or a survey asked since
/// is known; the rest is asked of the temporal network, and remembered until the next
/// refresh when nothing was posted or undone since.
#[derive(Clone, Copy, Debug)]
pub struct JobOrders<'a> {
    net: &'a Network,
    set: &'a PairSet,
    chains: &'a Chains,
    current: bool,
}

impl<'a> JobOrders<'a> {
    /// The network asked.
    pub fn net(&self) -> &'a Network {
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
    /// ([`Network::precedence_slack`]), read from two numbers per user instead of the nodes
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

    /// Each pair with what is known of its two sides without asking ([`JobOrders::known`]).
    pub fn each(&self) -> impl Iterator<Item = (usize, (u32, u32), [Option<bool>; 2])> + '_ {
        self.set
            .pairs
            .iter()
            .zip(&self.set.orders)
            .enumerate()
            .map(|(k, (&pair, cells))| (k, pair, cells.each_ref().map(|c| self.read(c))))
    }

    /// Whether side `side` of pair `k` may be posted, if known without asking.
    pub fn known(&self, k: usize, side: usize) -> Option<bool> {
        self.read(&self.set.orders[k][side])
    }

    /// What `cell` (one of the set's) tells, if it still holds.
    fn read(&self, cell: &Cell<Order>) -> Option<bool> {
        match (self.current, cell.get()) {
            (false, _) | (_, Order::Unasked) => None,
            (true, order) => Some(!matches!(order, Order::Refused)),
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

/// What kept a pair open when it was last looked at.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Evidence {
    /// Both sides of the overlap shown in solutions the temporal network keeps: it stands
    /// while neither member moves in them.
    Lanes(Lane, Lane),
    /// Nothing to trust later (a search's answer, a layout's, or a pair put back by a
    /// restore): asked again at every refresh.
    Ask,
}

impl Evidence {
    fn of(shown: [Apart; 2]) -> Evidence {
        match shown {
            [Apart::In(a), Apart::In(b)] => Evidence::Lanes(a, b),
            _ => Evidence::Ask,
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
}

impl Network {
    fn set_mut(&mut self, r: SetRef) -> &mut PairSet {
        match r {
            SetRef::Resource(i) => &mut self.instances[i].pairs,
            SetRef::Spatial(k) => &mut self.supports[k].pairs,
        }
    }

    fn set(&self, r: SetRef) -> &PairSet {
        match r {
            SetRef::Resource(i) => &self.instances[i].pairs,
            SetRef::Spatial(k) => &self.supports[k].pairs,
        }
    }

    fn members(&self, r: SetRef) -> usize {
        match r {
            SetRef::Resource(i) => self.instances[i].users.len(),
            SetRef::Spatial(k) => self.supports[k].fluents.len(),
        }
    }

    /// May members `a` and `b` of set `r` still conflict? If so, what shows it. The jobs of
    /// a resource set's users are asked about once per refresh (`asked`).
    fn pair_open(
        &self,
        r: SetRef,
        a: u32,
        b: u32,
        asked: &mut PairTable<Option<[Apart; 2]>>,
    ) -> Option<Evidence> {
        match r {
            SetRef::Resource(i) => {
                let users = &self.instances[i].users;
                let (u, v) = (users[a as usize].0, users[b as usize].0);
                if !(self.counts(u) && self.counts(v)) {
                    return None;
                }
                let of = &self.jobs.of[i];
                if !(of.stands[a as usize] && of.stands[b as usize]) {
                    return None; // one pair per pair of jobs, of the users that stand for them
                }
                let jobs = &self.jobs.chains[i];
                let (ja, jb) = (jobs.job(a as usize), jobs.job(b as usize));
                if ja == jb {
                    return None; // one use, its parts meeting
                }
                asked
                    .get_or_put(ja, jb, || self.jobs_overlap_shown(i, a, b))
                    .map(Evidence::of)
            }
            SetRef::Spatial(k) => {
                let s = &self.supports[k];
                let (fa, fb) = (s.fluents[a as usize], s.fluents[b as usize]);
                (fa.object != fb.object
                    && self.counts(fa.node)
                    && self.counts(fb.node)
                    // Space first: most places are pinned, and their bounds decide at once.
                    && s.layout.may_intersect(fa.rect, fb.rect)
                    && self.may_overlap(fa.node, fb.node))
                .then_some(Evidence::Ask)
            }
        }
    }

    /// Does what showed pair `(a, b)` of set `r` open still stand, with nothing moved since
    /// `since` ([`Network::note_member_moves`] done for `r`)?
    fn still_open(&self, r: SetRef, a: u32, b: u32, evidence: Evidence, since: Tick) -> bool {
        let Evidence::Lanes(first, second) = evidence else {
            return false;
        };
        let moves = self.stn.moves();
        matches!(r, SetRef::Resource(_))
            && self.member_moves[a as usize] <= since
            && self.member_moves[b as usize] <= since
            && moves.kept(first, since)
            && moves.kept(second, since)
    }

    /// What shows that the jobs of local users `a` and `b` of instance `i` may overlap (each
    /// from its first user that counts to its last: a goal still open is no use yet), if they
    /// may.
    fn jobs_overlap_shown(&self, i: InstanceId, a: u32, b: u32) -> Option<[Apart; 2]> {
        self.jobs_overlap_by(i, a, b, SparseStn::apart)
    }

    /// As [`Network::jobs_overlap_shown`], each side asked by `ask`.
    fn jobs_overlap_by(&self, i: InstanceId, a: u32, b: u32, ask: AskApart) -> Option<[Apart; 2]> {
        let (of, chains) = (&self.jobs.of[i], &self.jobs.chains[i]);
        let span = |k: u32| *of.points.get(chains.job(k as usize) as usize)?;
        self.spans_overlap_by(span(a)?, span(b)?, ask)
    }

    /// The first and last user that counts of the job of local user `k` of instance `i`, if
    /// one does (as of the last refresh).
    fn counting_span(&self, i: InstanceId, k: usize) -> Option<(NodeId, NodeId)> {
        let of = &self.jobs.of[i];
        let (first, last) = *of.span.get(self.jobs.chains[i].job(k) as usize)?;
        let users = &self.instances[i].users;
        (first != NO_USER).then(|| (users[first as usize].0, users[last as usize].0))
    }

    /// May the users `users` of instance `i` (all at once, pairwise) still conflict: are
    /// they users that count and may each pair of their jobs overlap, as a refresh asks? The
    /// jobs are those of the last refresh (nothing that changes jobs may come between). Asked
    /// after a constraint is posted, of what it may have settled: a path through it is looked
    /// for first ([`SparseStn::apart_after_newest`]).
    pub fn users_may_conflict(&self, i: InstanceId, users: &[NodeId]) -> bool {
        let inst = &self.instances[i];
        let Some(jobs) = self.jobs(i) else {
            return false;
        };
        let local = |u: NodeId| inst.users.iter().position(|&(v, _)| v == u);
        users.iter().enumerate().all(|(k, &u)| {
            users[k + 1..].iter().all(|&v| {
                let (Some(a), Some(b)) = (local(u), local(v)) else {
                    return false;
                };
                self.counts(u)
                    && self.counts(v)
                    && jobs.job(a) != jobs.job(b)
                    && self
                        .jobs_overlap_by(i, a as u32, b as u32, SparseStn::apart_after_newest)
                        .is_some()
            })
        })
    }

    /// Fills `member_moves` for set `r`: when each member's job last moved in a kept
    /// solution (at its ends, or those of its part that counts). A member that is an alias,
    /// that does not stand for its job, or whose job has other ends (or another part that
    /// counts) than at the last refresh counts as always moving: its pairs are asked again
    /// (or go).
    fn note_member_moves(&mut self, r: SetRef) {
        let mut ticks = std::mem::take(&mut self.member_moves);
        ticks.clear();
        if let SetRef::Resource(i) = r {
            let moves = self.stn.moves();
            let of = &self.jobs.of[i];
            let chains = &self.jobs.chains[i];
            let users = &self.instances[i].users;
            ticks.extend((0..users.len()).map(|k| {
                // (One that stands counts: it is no alias.)
                if !of.stands[k] {
                    return Tick::ALWAYS;
                }
                let (first, last) = chains.ends(k);
                let Some(span) = self.counting_span(i, k) else {
                    return Tick::ALWAYS;
                };
                let Some(Some((span_start, span_end))) =
                    of.points.get(chains.job(k) as usize).copied()
                else {
                    return Tick::ALWAYS;
                };
                if of.seen.get(k) != Some(&((first, last), span, true)) {
                    return Tick::ALWAYS;
                }
                // The points its pairs' evidence is about: the job's ends (its orders) and the
                // ends of its part that counts (its overlaps).
                [
                    self.nodes[first].start,
                    self.nodes[last].end,
                    span_start,
                    span_end,
                ]
                .into_iter()
                .map(|p| moves.last_move(p))
                .max()
                .unwrap_or(Tick::ALWAYS)
            }));
        }
        self.member_moves = ticks;
    }

    /// Brings the jobs of instance `i` up to date with the network: which user stands for
    /// each job, each job's part that counts, and which users stand for one they did not
    /// stand for at the last refresh (or for one with other ends).
    fn refresh_jobs(&mut self, i: InstanceId) {
        if self.jobs.of.len() <= i.index() {
            self.jobs.of.resize(i.index() + 1, JobsOf::default());
        }
        let mut of = std::mem::take(&mut self.jobs.of[i]);
        let chains = &self.jobs.chains[i];
        let users = &self.instances[i].users;
        of.first.clear();
        of.first.resize(chains.jobs() as usize, NO_USER);
        for (k, &(u, _)) in users.iter().enumerate() {
            let first = &mut of.first[chains.job(k) as usize];
            if *first == NO_USER && self.counts(u) {
                *first = k as u32;
            }
        }
        of.stands.clear();
        of.stands
            .extend((0..users.len()).map(|k| of.first[chains.job(k) as usize] == k as u32));
        of.span.clear();
        of.span.resize(chains.jobs() as usize, (NO_USER, NO_USER));
        for (k, &(u, _)) in users.iter().enumerate() {
            if !self.counts(u) {
                continue;
            }
            let span = &mut of.span[chains.job(k) as usize];
            let place = |x: u32| chains.place(x as usize);
            if span.0 == NO_USER || place(k as u32) < place(span.0) {
                span.0 = k as u32;
            }
            if span.1 == NO_USER || place(k as u32) > place(span.1) {
                span.1 = k as u32;
            }
        }
        of.points.clear();
        of.points.extend(of.span.iter().map(|&(first, last)| {
            (first != NO_USER).then(|| {
                let node = |k: u32| &self.nodes[users[k as usize].0];
                (node(first).start, node(last).end)
            })
        }));
        self.jobs.of[i] = of;
        // Who stands anew, or for a job with other ends than at the last refresh.
        let mut entering = std::mem::take(&mut self.jobs.of[i].entering);
        entering.clear();
        for k in 0..self.instances[i].users.len() {
            if !self.jobs.of[i].stands[k] {
                continue;
            }
            let now = self
                .counting_span(i, k)
                .map(|span| (self.jobs.chains[i].ends(k), span, true));
            if now.is_none() || self.jobs.of[i].seen.get(k) != now.as_ref() {
                entering.push(k as u32);
            }
        }
        self.jobs.of[i].entering = entering;
    }

    /// Notes what the evidence of instance `i`'s pairs is now about (for a user that does not
    /// stand for its job, only that: it has no pairs, and standing it will be paired anew).
    fn note_job_ends(&mut self, i: InstanceId) {
        let mut seen = std::mem::take(&mut self.jobs.of[i].seen);
        seen.clear();
        let chains = &self.jobs.chains[i];
        let stands = &self.jobs.of[i].stands;
        seen.extend((0..self.instances[i].users.len()).map(|k| {
            if !stands[k] {
                return ((NO_NODE, NO_NODE), (NO_NODE, NO_NODE), false);
            }
            let span = self.counting_span(i, k).unwrap_or((NO_NODE, NO_NODE));
            (chains.ends(k), span, true)
        }));
        self.jobs.of[i].seen = seen;
    }

    /// The jobs of instance `i`'s users as the last refresh found them, if nothing that changes
    /// jobs came since.
    pub fn jobs(&self, i: InstanceId) -> Option<&Chains> {
        let chains = self.jobs.chains.get(i)?;
        (self.jobs.built == Some(self.shape())).then_some(chains)
    }

    /// A node that stands for itself and is settled: not an alias of another, not an open
    /// goal.
    fn counts(&self, n: NodeId) -> bool {
        let node = &self.nodes[n];
        node.alias.is_none() && node.supported
    }

    /// A member that does not count yet but may: an open goal.
    fn waits(&self, r: SetRef, m: u32) -> bool {
        let n = self.member_node(r, m);
        let node = &self.nodes[n];
        node.alias.is_none() && !node.supported
    }

    fn member_node(&self, r: SetRef, m: u32) -> NodeId {
        match r {
            SetRef::Resource(i) => self.instances[i].users[m as usize].0,
            SetRef::Spatial(k) => self.supports[k].fluents[m as usize].node,
        }
    }

    /// Brings every pair set up to date with the network as it is now.
    pub fn refresh(&mut self) {
        // Nothing moves while the sets are refreshed: only questions are asked.
        let since = std::mem::replace(&mut self.refreshed, self.stn.now());
        if self.jobs.built != Some(self.shape()) {
            let mut chains = std::mem::take(&mut self.jobs.chains);
            let mut index = std::mem::take(&mut self.jobs.index);
            Chains::build_all(self, &mut chains, &mut index);
            self.jobs.chains = chains;
            self.jobs.index = index;
            self.jobs.built = Some(self.shape());
        }
        for i in self.instances.keys() {
            self.refresh_set(SetRef::Resource(i), since);
        }
        for k in self.supports.keys() {
            self.refresh_set(SetRef::Spatial(k), since);
        }
    }

    fn refresh_set(&mut self, r: SetRef, since: Tick) {
        let quiet = match r {
            SetRef::Resource(i) => self.is_quiet(i),
            SetRef::Spatial(_) => false,
        };
        // (A debug build refreshes it all the same, to check that nothing comes of it.)
        if quiet && !cfg!(debug_assertions) {
            return;
        }
        let before = (quiet && cfg!(debug_assertions)).then(|| self.quiet_state(r));
        let mut asked = std::mem::take(&mut self.jobs.asked);
        if let SetRef::Resource(i) = r {
            self.refresh_jobs(i);
            asked.begin(self.jobs.chains[i].jobs());
        }
        self.refresh_pairs(r, since, &mut asked);
        match r {
            SetRef::Resource(i) => {
                self.pair_entering(i, &mut asked);
                self.refresh_orders(i, since);
                self.note_job_ends(i);
                self.note_quiet(i);
            }
            SetRef::Spatial(_) => self.pair_new_members(r, &mut asked),
        }
        self.jobs.asked = asked;
        if let Some(before) = before {
            assert!(
                before == self.quiet_state(r),
                "a quiet instance changed in its refresh"
            );
        }
    }

    /// What a refresh of a quiet resource set must leave as it was (for a debug build's
    /// check).
    fn quiet_state(&self, r: SetRef) -> QuietState {
        let of = match r {
            SetRef::Resource(i) => self.jobs.of.get(i),
            SetRef::Spatial(_) => None,
        };
        QuietState {
            trail: self.trail_len(),
            jobs: of.map(|of| {
                (
                    of.stands.clone(),
                    of.seen.clone(),
                    of.span.clone(),
                    of.points.clone(),
                )
            }),
        }
    }

    /// Whether the last refresh of instance `i` left it with no open pair and the next would
    /// find the same: no pair put back, the same users (each counting as it did) and the
    /// same links between them, so the same jobs and no user that stands anew.
    fn is_quiet(&self, i: InstanceId) -> bool {
        let (Some(of), inst) = (self.jobs.of.get(i), &self.instances[i]) else {
            return false;
        };
        of.quiet == Some(self.quiet_key(i))
            && inst.pairs.pairs.is_empty()
            && of.counted.len() == inst.users.len()
            && inst
                .users
                .iter()
                .zip(&of.counted)
                .all(|(&(u, _), &counted)| self.counts(u) == counted)
    }

    /// What instance `i`'s jobs follow from, as stamps: its users' and their links'.
    fn quiet_key(&self, i: InstanceId) -> (u64, u64) {
        (
            self.instances[i].users_changed,
            self.jobs.chains[i].links_changed(),
        )
    }

    /// Leaves what [`Network::is_quiet`] needs if instance `i` has no open pair now.
    fn note_quiet(&mut self, i: InstanceId) {
        let inst = &self.instances[i];
        let mut counted = std::mem::take(&mut self.jobs.of[i].counted);
        counted.clear();
        let quiet = inst.pairs.pairs.is_empty().then(|| {
            counted.extend(inst.users.iter().map(|&(u, _)| self.counts(u)));
            self.quiet_key(i)
        });
        let of = &mut self.jobs.of[i];
        of.counted = counted;
        of.quiet = quiet;
    }

    /// Pairs each user of instance `i` that stands anew for its job (or for one with other
    /// ends) with every other one that stands for a job, where their pair is not in the set.
    fn pair_entering(&mut self, i: InstanceId, asked: &mut PairTable<Option<[Apart; 2]>>) {
        let r = SetRef::Resource(i);
        let of = &mut self.jobs.of[i];
        if of.entering.is_empty() {
            return;
        }
        let entering = std::mem::take(&mut of.entering);
        let mut held = std::mem::take(&mut self.jobs.held);
        let chains = &self.jobs.chains[i];
        held.begin(chains.jobs());
        for &(a, b) in &self.instances[i].pairs.pairs {
            held.get_or_put(chains.job(a as usize), chains.job(b as usize), || true);
        }
        let n = self.instances[i].users.len() as u32;
        for &m in &entering {
            self.push_pair_undo(PairUndo::Entered(i, m));
            for x in 0..n {
                let (of, chains) = (&self.jobs.of[i], &self.jobs.chains[i]);
                if x == m || !of.stands[x as usize] {
                    continue;
                }
                let (jm, jx) = (chains.job(m as usize), chains.job(x as usize));
                if held.get(jm, jx).is_some() {
                    continue;
                }
                if let Some(evidence) = self.pair_open(r, m.min(x), m.max(x), asked) {
                    held.get_or_put(jm, jx, || true);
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
    /// ([`Network::job_orders`]).
    fn refresh_orders(&mut self, i: InstanceId, since: Tick) {
        let set = &self.instances[i].pairs;
        let moves = self.stn.moves();
        for (&(a, b), kept) in set.pairs.iter().zip(&set.orders) {
            let unmoved =
                self.member_moves[a as usize] <= since && self.member_moves[b as usize] <= since;
            for order in kept {
                let stands = match order.get() {
                    Order::Shown(lane) => unmoved && moves.kept(lane, since),
                    _ => false,
                };
                if !stands {
                    order.set(Order::Unasked);
                }
            }
        }
    }

    /// The job precedences of the pairs of instance `i`, whose jobs are `chains`: what is
    /// known of them since the last refresh, and the means to ask the rest.
    pub fn job_orders<'a>(&'a self, i: InstanceId, chains: &'a Chains) -> JobOrders<'a> {
        JobOrders {
            net: self,
            set: &self.instances[i].pairs,
            chains,
            // What is known holds while nothing was posted or undone and the jobs are those
            // of the refresh.
            current: self.stn.now() == self.refreshed
                && self.jobs.built == Some(self.shape())
                && self
                    .jobs
                    .chains
                    .get(i)
                    .is_some_and(|c| std::ptr::eq(c, chains)),
        }
    }

    fn refresh_pairs(&mut self, r: SetRef, since: Tick, asked: &mut PairTable<Option<[Apart; 2]>>) {
        self.note_member_moves(r);
        let mut i = 0;
        while i < self.set(r).pairs.len() {
            let (a, b) = self.set(r).pairs[i];
            let evidence = self.set(r).evidence[i];
            if self.still_open(r, a, b, evidence, since) {
                i += 1;
                continue;
            }
            if let Some(now) = self.pair_open(r, a, b, asked) {
                self.set_mut(r).evidence[i] = now;
                i += 1;
                continue;
            }
            let set = self.set_mut(r);
            set.pairs.swap_remove(i);
            set.evidence.swap_remove(i);
            set.orders.swap_remove(i);
            self.push_pair_undo(PairUndo::Removed(r, i as u32, (a, b)));
        }
    }

    /// Pairs the members of spatial set `r` that are new or counted only since the last
    /// refresh with the others.
    fn pair_new_members(&mut self, r: SetRef, asked: &mut PairTable<Option<[Apart; 2]>>) {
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
                if a == m || self.set(r).waiting[w..].contains(&a) {
                    continue;
                }
                if let Some(evidence) = self.pair_open(r, a, m, asked) {
                    self.add_pair(r, (a.min(m), a.max(m)), evidence);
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
                if let Some(evidence) = self.pair_open(r, a, b, asked) {
                    self.add_pair(r, (a, b), evidence);
                }
            }
        }
        self.set_mut(r).scanned = to;
        self.push_pair_undo(PairUndo::Scanned(r, from));
    }

    fn add_pair(&mut self, r: SetRef, pair: (u32, u32), evidence: Evidence) {
        let set = self.set_mut(r);
        set.pairs.push(pair);
        set.evidence.push(evidence);
        set.orders
            .push([Cell::new(Order::Unasked), Cell::new(Order::Unasked)]);
        self.push_pair_undo(PairUndo::Added(r));
    }

    /// Undoes one pair-set change (called when the network restores).
    pub(super) fn undo_pair(&mut self, u: PairUndo) {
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
                of.quiet = None; // it has a user to pair again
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

#[cfg(test)]
mod tests {
    use crate::backtrack::Backtrack;
    use crate::plan::network::InstanceId;
    use crate::plan::network::NodeId;
    use proptest::prelude::*;

    use super::Order;
    use crate::plan::chains::Chains;
    use crate::plan::fixtures::{holdings, program};
    use crate::plan::network::Origin;
    use crate::plan::Planner;
    use crate::temporal::allen::Range;
    use crate::temporal::stn::TimePoint;

    /// Three holdings of one arm, each `(start lo, start hi)`, ending 50 to 60 after it.
    const TEXT: &str = "resource arm = 1\nconcept thing\n\
        object t0 : thing\nobject t1 : thing\nobject t2 : thing\n\
        fluent h0: holding(t0) [[0,10],[50,70]] uses arm 1\n\
        fluent h1: holding(t1) [[0,10],[50,70]] uses arm 1\n\
        fluent h2: holding(t2) [[0,100],[50,200]] uses arm 1\n";

    fn pairs(p: &Planner) -> Vec<(u32, u32)> {
        let mut v = p.net.instances[InstanceId::new(0)].pairs.pairs().to_vec();
        v.sort();
        v
    }

    #[test]
    fn pairs_follow_the_network_and_undo_with_it() {
        let prog = program(&[("p.spl", TEXT)]);
        let mut p = Planner::new(&prog).unwrap();
        p.net.refresh();
        assert_eq!(pairs(&p), vec![(0, 1), (0, 2), (1, 2)]);
        let m = p.net.save_state();
        p.net.precede(NodeId::new(0), NodeId::new(2)).unwrap();
        p.net.refresh();
        assert_eq!(pairs(&p), vec![(0, 1), (1, 2)]);
        p.net.precede(NodeId::new(1), NodeId::new(2)).unwrap();
        p.net.refresh();
        assert_eq!(pairs(&p), vec![(0, 1)]);
        p.net.restore(m);
        assert_eq!(pairs(&p), vec![(0, 1), (0, 2), (1, 2)]);
        // A refresh after the undo finds the same as a fresh scan.
        p.net.refresh();
        assert_eq!(pairs(&p), vec![(0, 1), (0, 2), (1, 2)]);
    }

    #[test]
    fn an_instance_without_pairs_stays_quiet_until_its_users_change() {
        // Two holdings far apart, and a third that may overlap the first but is an open goal.
        let text = holdings(
            1,
            [
                [(0, 10), (20, 30)],
                [(100, 110), (150, 160)],
                [(0, 10), (20, 30)],
            ],
        );
        let prog = program(&[("p.spl", &text)]);
        let mut p = Planner::new(&prog).unwrap();
        let open = p.net.instances[InstanceId::new(0)].users[2].0;
        p.net.nodes[open].supported = false;
        assert!(!p.net.is_quiet(InstanceId::new(0)), "never refreshed");
        p.net.refresh();
        assert!(pairs(&p).is_empty());
        assert!(p.net.is_quiet(InstanceId::new(0)));
        // Something posted that changes no user: still quiet, and a refresh finds nothing
        // (a debug build refreshes it all the same and checks that nothing changed).
        let (a, b) = (
            p.net.instances[InstanceId::new(0)].users[0].0,
            p.net.instances[InstanceId::new(0)].users[1].0,
        );
        let late = p.net.nodes[b].start;
        p.net.stn.bound(late, Range::new(105, 110)).unwrap();
        p.net.precede(a, b).unwrap();
        assert!(p.net.is_quiet(InstanceId::new(0)));
        p.net.refresh();
        assert!(pairs(&p).is_empty());
        assert!(p.net.is_quiet(InstanceId::new(0)));
        // The open goal settled: it counts now, and pairs with the first.
        let m = p.net.save_state();
        p.net.set_supported(open);
        assert!(
            !p.net.is_quiet(InstanceId::new(0)),
            "a user counts that did not"
        );
        p.net.refresh();
        assert_eq!(pairs(&p), vec![(0, 2)]);
        assert!(!p.net.is_quiet(InstanceId::new(0)), "a pair is open");
        p.net.restore(m);
        p.net.refresh();
        assert!(pairs(&p).is_empty());
        assert!(p.net.is_quiet(InstanceId::new(0)));
        // A new user: not quiet until refreshed.
        let kind = p.net.nodes[a].kind.clone();
        let u = p
            .net
            .add_node(kind, "new".into(), Origin::Effect, None, true);
        let start = p.net.nodes[u].start;
        p.net.stn.bound(start, Range::new(500, 600)).unwrap();
        p.net.add_user(InstanceId::new(0), u, 1);
        assert!(!p.net.is_quiet(InstanceId::new(0)), "a user was added");
        p.net.refresh();
        assert!(pairs(&p).is_empty());
        assert!(p.net.is_quiet(InstanceId::new(0)));
    }

    /// Every pair of users that stand for their jobs (each its job's first user that
    /// counts), of different jobs that may overlap (each from its first user that counts to
    /// its last), found afresh: the jobs built anew and each pair's two spans asked of the
    /// temporal network.
    fn scanned(p: &Planner) -> Vec<(u32, u32)> {
        let inst = &p.net.instances[InstanceId::new(0)];
        let mut jobs = Chains::default();
        jobs.build(&p.net, inst);
        let n = inst.users.len() as u32;
        let counts = |k: u32| {
            let node = &p.net.nodes[inst.users[k as usize].0];
            node.alias.is_none() && node.supported
        };
        // A job as a conflict sees it: from its first user that counts to its last.
        let span = |k: u32| {
            let mut members: Vec<u32> = (0..n)
                .filter(|&x| counts(x) && jobs.job(x as usize) == jobs.job(k as usize))
                .collect();
            members.sort_by_key(|&x| jobs.place(x as usize));
            let (first, last) = (members[0], members[members.len() - 1]);
            let node = |x: u32| &p.net.nodes[inst.users[x as usize].0];
            (node(first).start, node(last).end)
        };
        let stands = |k: u32| {
            counts(k)
                && (0..k).all(|x| !(counts(x) && jobs.job(x as usize) == jobs.job(k as usize)))
        };
        let mut v = Vec::new();
        for b in 0..n {
            for a in 0..b {
                if !(stands(a) && stands(b)) {
                    continue;
                }
                let (sa, sb) = (span(a), span(b));
                let may = |x: (TimePoint, TimePoint), y: (TimePoint, TimePoint)| {
                    !p.net.stn.distance_at_most(x.0, y.1, 0)
                };
                if counts(a)
                    && counts(b)
                    && jobs.job(a as usize) != jobs.job(b as usize)
                    && may(sa, sb)
                    && may(sb, sa)
                {
                    v.push((a, b));
                }
            }
        }
        v.sort_unstable();
        v
    }

    /// A step of [`kept_pairs_are_the_pairs_a_fresh_scan_finds`].
    #[derive(Clone, Debug)]
    enum Step {
        Precede(usize, usize),
        Window(usize, i64, i64),
        /// Holding `k` meets holding `k + 1`: their jobs become one.
        Link(usize),
        /// Holding `k` counts from now on (an open goal settled).
        Support(usize),
        /// A new holding starting in `[lo, lo + w]`, meeting the last one if `.2`.
        AddUser(i64, i64, bool),
        /// A restore and a new holding before the sets are refreshed, as the search tries a
        /// choice's next resolver (the node and its points take ids the undo freed).
        RestoreThenAdd(i64, i64, bool),
        Save,
        /// A precedence posted and the state saved before the sets are refreshed.
        PrecedeThenSave(usize, usize),
        Restore,
    }

    fn step() -> impl Strategy<Value = Step> {
        prop_oneof![
            4 => (0usize..9, 0usize..9).prop_map(|(a, b)| Step::Precede(a, b)),
            4 => (0usize..9, 0i64..300, 0i64..300).prop_map(|(a, lo, w)| Step::Window(a, lo, w)),
            1 => (0usize..8).prop_map(Step::Link),
            1 => (0usize..9).prop_map(Step::Support),
            2 => (0i64..300, 0i64..300, proptest::bool::ANY)
                .prop_map(|(lo, w, link)| Step::AddUser(lo, w, link)),
            2 => (0i64..300, 0i64..300, proptest::bool::ANY)
                .prop_map(|(lo, w, link)| Step::RestoreThenAdd(lo, w, link)),
            1 => Just(Step::Save),
            1 => (0usize..9, 0usize..9).prop_map(|(a, b)| Step::PrecedeThenSave(a, b)),
            2 => Just(Step::Restore),
        ]
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(96))]
        /// Refreshing keeps exactly the pairs a scan of every pair would find, whatever was
        /// posted and undone in between: an open pair kept without being asked again (its
        /// members did not move in the solution that showed it open) is still open.
        #[test]
        fn kept_pairs_are_the_pairs_a_fresh_scan_finds(
            steps in proptest::collection::vec(step(), 1..120),
            links in proptest::collection::vec(proptest::bool::weighted(0.3), 8),
            open in proptest::collection::vec(proptest::bool::weighted(0.2), 9),
        ) {
            let text = holdings(1, [[(0, 400), (0, 500)]; 9]);
            let prog = program(&[("p.spl", &text)]);
            let mut p = Planner::new(&prog).unwrap();
            let users: Vec<NodeId> = p.net.instances[InstanceId::new(0)].users.iter().map(|u| u.0).collect();
            // Some holdings meet the next: jobs of several users, as a pick, its holding and
            // its place are.
            for (k, pair) in users.windows(2).enumerate() {
                if links[k] {
                    let (end, start) =
                        (p.net.nodes[pair[0]].end, p.net.nodes[pair[1]].start);
                    if p.net.stn.constrain(end, start, Range::exact(0)).is_err() {
                        return Ok(());
                    }
                    p.net.note_meets(pair[0], pair[1]);
                }
            }
            // Some are open goals: they count only once settled.
            for (k, &u) in users.iter().enumerate() {
                if open[k] {
                    p.net.nodes[u].supported = false;
                }
            }
            let mut saves = Vec::new();
            p.net.refresh();
            for s in steps {
                // The users as they are now (some made by steps, some undone): indices wrap.
                let users: Vec<NodeId> = p.net.instances[InstanceId::new(0)].users.iter().map(|u| u.0).collect();
                let n = users.len();
                let s = match s {
                    Step::Precede(a, b) => Step::Precede(a % n, b % n),
                    Step::PrecedeThenSave(a, b) => Step::PrecedeThenSave(a % n, b % n),
                    Step::Window(a, lo, w) => Step::Window(a % n, lo, w),
                    Step::Link(k) => Step::Link(k % (n - 1)),
                    Step::Support(k) => Step::Support(k % n),
                    s => s,
                };
                let add = |p: &mut Planner, lo: i64, w: i64, link: bool| {
                    let users: Vec<NodeId> = p.net.instances[InstanceId::new(0)].users.iter().map(|u| u.0).collect();
                    let n = users.len();
                    let kind = p.net.nodes[users[0]].kind.clone();
                    let u = p.net.add_node(kind, "new".into(), Origin::Effect, None, true);
                    let start = p.net.nodes[u].start;
                    let _ = p.net.stn.bound(start, Range::new(lo, lo + w));
                    p.net.add_user(InstanceId::new(0), u, 1);
                    let last = users[n - 1];
                    let (end, start) = (p.net.nodes[last].end, start);
                    if link && p.net.stn.constrain(end, start, Range::exact(0)).is_ok() {
                        p.net.note_meets(last, u);
                    }
                };
                match s {
                    Step::AddUser(lo, w, link) => add(&mut p, lo, w, link),
                    Step::RestoreThenAdd(lo, w, link) => {
                        if let Some(m) = saves.pop() {
                            p.net.restore(m);
                        }
                        add(&mut p, lo, w, link);
                    }
                    Step::Precede(a, b) if a != b => {
                        let _ = p.net.precede(users[a], users[b]);
                    }
                    Step::Precede(..) => {}
                    Step::Link(k) => {
                        let (end, start) =
                            (p.net.nodes[users[k]].end, p.net.nodes[users[k + 1]].start);
                        if p.net.stn.constrain(end, start, Range::exact(0)).is_ok() {
                            p.net.note_meets(users[k], users[k + 1]);
                        }
                    }
                    Step::Support(k) => p.net.set_supported(users[k]),
                    Step::PrecedeThenSave(a, b) => {
                        if a != b {
                            let _ = p.net.precede(users[a], users[b]);
                        }
                        saves.push(p.net.save_state());
                    }
                    Step::Window(a, lo, w) => {
                        let start = p.net.nodes[users[a]].start;
                        let _ = p.net.stn.bound(start, Range::new(lo, lo + w));
                    }
                    Step::Save => saves.push(p.net.save_state()),
                    Step::Restore => {
                        if let Some(m) = saves.pop() {
                            p.net.restore(m);
                        }
                    }
                }
                p.net.refresh();
                let mut kept = pairs(&p);
                kept.dedup();
                prop_assert_eq!(kept, scanned(&p));
                // And each pair's two job precedences are as the network has them now: those
                // the refresh kept, and those asked (twice: the second answer is remembered).
                let set = &p.net.instances[InstanceId::new(0)].pairs;
                let jobs = &p.net.jobs.chains[InstanceId::new(0)];
                let orders = p.net.job_orders(InstanceId::new(0), jobs);
                for (k, &(a, b)) in set.pairs().iter().enumerate() {
                    for (side, (x, y)) in [(a, b), (b, a)].into_iter().enumerate() {
                        let kept = set.orders[k][side].get();
                        let (x, y) = jobs.order(x as usize, y as usize);
                        let (x, y) = (p.net.nodes[x].end, p.net.nodes[y].start);
                        let now = !p.net.stn.distance_at_most(x, y, -1);
                        prop_assert!(matches!(kept, Order::Unasked) || now, "a kept order is admissible");
                        let ends = orders.ends(k, side);
                        prop_assert!(orders.shown(k, side, ends).is_none_or(|shown| shown == now));
                        prop_assert_eq!(orders.ask(k, side, ends), now);
                        prop_assert!(!matches!(set.orders[k][side].get(), Order::Unasked));
                        prop_assert_eq!(orders.known(k, side), Some(now));
                    }
                }
            }
        }
    }
}
