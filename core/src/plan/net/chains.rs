//! Chains of resource users that meet: one job on the resource.
//!
//! A robot's arm is used by the pick, then by the holding it achieves, then by the place that
//! ends it, each meeting the next: one continuous use, one *job*. A conflict between parts of
//! jobs (the place of one object, the holding of another, the pick of a third) is a conflict
//! between the jobs, and ordering two parts (one place before another place) does not take
//! their jobs apart: the search would resolve the same clash once per pair of parts. So the
//! resource resolvers order jobs: the last part of one before the first part of the other.
//!
//! This loses no plan. A job uses the same amount throughout its span, so the resource's usage
//! is that of the jobs; a critical set of jobs pairwise overlaps in the network, and in any
//! plan some two of them do not overlap (intervals that pairwise overlap share a point, where
//! together they would over-use the resource), so one of them ends before the other starts:
//! one of the job precedences holds in every plan.
//!
//! Users `u` and `v` of one instance are linked when they use the same amount, an operator
//! says that `u` meets `v` (the network records every `meets` it posts, [`crate::plan::net::network::Network::meets`]),
//! `v` is the only user `u` meets and `u` the only one that meets `v`. Unified fluents stand
//! for the fluent they were unified with. `O(n + links)` per instance.

use crate::id::{Id, IdVec};
use crate::memo::Memo;
use crate::plan::net::ids::{InstanceId, NodeId};
use crate::plan::net::node::Instance;
use crate::plan::net::reason::Levels;
use crate::plan::net::view::NetView;
use crate::temporal::moves::Tick;

/// The chains of one instance's users: for each user (by local index) the first and last
/// user of its chain. Keeps its buffers from call to call.
#[derive(Clone, Debug, Default)]
pub struct Chains {
    /// Per network node: its local index among the users being linked, or `NONE`.
    local: IdVec<NodeId, u32>,
    /// The user that follows each (local index), or `NONE`.
    next: Vec<u32>,
    /// How many users each follows.
    preds: Vec<u32>,
    /// Whether a user meets two others.
    forked: Vec<bool>,
    /// Per local index: first and last user of its chain.
    ends: Vec<(NodeId, NodeId)>,
    /// Per local index: its job's number, dense from 0 ([`Chains::job`]).
    job: Vec<u32>,
    /// Per local index: its place along its chain, from 0 ([`Chains::place`]).
    place: Vec<u32>,
    /// How many jobs there are.
    jobs: u32,
    /// The links of the build before (`next` as it was), to tell whether a build changed them.
    before: Vec<u32>,
    /// The network's [`NetView::jobs_changed`] at the last build that gave other links than
    /// the one before it ([`Chains::links_changed`]).
    links_changed: Tick,
}

const NONE: u32 = u32::MAX;

/// Per network node, the instances it is a user of and its local index in each (a node that
/// is an alias is none's): what [`Chains::build_all`] looks the two ends of a `meets` up in.
#[derive(Clone, Debug, Default)]
pub struct UserIndex {
    /// `start[n]..start[n + 1]` into `at`, per node `n`.
    start: Vec<u32>,
    /// `(instance, local index)`.
    at: Vec<(InstanceId, u32)>,
    /// Where each node's list is being filled.
    fill: Vec<u32>,
}

impl UserIndex {
    fn fill(&mut self, net: NetView<'_>) {
        let nodes = net.nodes.len();
        self.start.clear();
        self.start.resize(nodes + 1, 0);
        let users = || {
            net.instances.enumerate().flat_map(|(i, inst)| {
                inst.users
                    .iter()
                    .enumerate()
                    .filter(|(_, &(u, _))| net.nodes[u].alias.is_none())
                    .map(move |(k, &(u, _))| (u, i, k as u32))
            })
        };
        for (u, _, _) in users() {
            self.start[u.index() + 1] += 1;
        }
        for n in 0..nodes {
            self.start[n + 1] += self.start[n];
        }
        self.at.clear();
        self.at
            .resize(self.start[nodes] as usize, (InstanceId::new(0), 0));
        self.fill.clear();
        self.fill.extend_from_slice(&self.start[..nodes]);
        for (u, i, k) in users() {
            self.at[self.fill[u.index()] as usize] = (i, k);
            self.fill[u.index()] += 1;
        }
    }

    /// Whether `(i, k)` is node `n`'s last use of instance `i`.
    fn last_use(&self, n: NodeId, i: InstanceId, k: u32) -> bool {
        !self.of(n).iter().any(|&(j, m)| j == i && m > k)
    }

    fn of(&self, n: NodeId) -> &[(InstanceId, u32)] {
        let (lo, hi) = (self.start[n.index()], self.start[n.index() + 1]);
        &self.at[lo as usize..hi as usize]
    }
}

impl Chains {
    /// Links the users of instance `i` into `memo`'s chains, as the network is now, unless
    /// they are linked for it already (the network's jobs unchanged since).
    pub fn build_for<'m>(
        memo: &'m mut Memo<(InstanceId, Tick), Chains>,
        net: NetView<'_>,
        i: InstanceId,
    ) -> &'m Chains {
        memo.ensure((i, net.jobs_changed()), |c| c.build(net, &net.instances[i]))
    }

    /// Links the users of `inst` into chains, as the network is now.
    pub fn build(&mut self, net: NetView<'_>, inst: &Instance) {
        let users = &inst.users;
        self.begin(users.len());
        if self.local.len() < net.nodes.len() {
            self.local.resize(net.nodes.len(), NONE);
        }
        for (k, &(u, _)) in users.iter().enumerate() {
            if net.nodes[u].alias.is_none() {
                self.local[u] = k as u32;
            }
        }
        for &(a, b, _) in net.meets() {
            let (a, b) = (net.root(a), net.root(b));
            let (ka, kb) = (self.local[a], self.local[b]);
            self.link(users, ka, kb);
        }
        for &(u, _) in users {
            self.local[u] = NONE;
        }
        self.finish(users);
        self.note_links(net.jobs_changed());
    }

    /// Links the users of every instance of `net` into chains, `all[i]` for instance `i`, in
    /// one pass over the `meets` (each found by its two users, through `index`) instead of
    /// one per instance.
    pub fn build_all(net: NetView<'_>, all: &mut IdVec<InstanceId, Chains>, index: &mut UserIndex) {
        all.resize(net.instances.len(), Chains::default());
        index.fill(net);
        for (chains, inst) in all.iter_mut().zip(net.instances) {
            chains.begin(inst.users.len());
        }
        for &(a, b, _) in net.meets() {
            let (a, b) = (net.root(a), net.root(b));
            for &(i, ka) in index.of(a) {
                for &(j, kb) in index.of(b) {
                    // A node used twice by one instance is linked by its last use, as
                    // `build` links it.
                    if i == j && index.last_use(a, i, ka) && index.last_use(b, j, kb) {
                        all[i].link(&net.instances[i].users, ka, kb);
                    }
                }
            }
        }
        for (chains, inst) in all.iter_mut().zip(net.instances) {
            chains.finish(&inst.users);
            chains.note_links(net.jobs_changed());
        }
    }

    /// Starts linking `n` users: none linked yet.
    fn begin(&mut self, n: usize) {
        std::mem::swap(&mut self.next, &mut self.before);
        self.next.clear();
        self.next.resize(n, NONE);
        self.forked.clear();
        self.forked.resize(n, false);
    }

    /// A `meets` from the user at local index `ka` to the one at `kb` (`NONE`: not a user
    /// that stands for itself).
    fn link(&mut self, users: &[(NodeId, i64)], ka: u32, kb: u32) {
        if ka == NONE || kb == NONE || ka == kb || users[ka as usize].1 != users[kb as usize].1 {
            return;
        }
        match self.next[ka as usize] {
            NONE => self.next[ka as usize] = kb,
            j if j == kb => {}
            _ => self.forked[ka as usize] = true,
        }
    }

    /// Cuts the links at forks and numbers the chains, once every `meets` is linked.
    fn finish(&mut self, users: &[(NodeId, i64)]) {
        let n = users.len();
        // A user that meets two others ends its chain; one that two others meet starts one.
        for k in 0..n {
            if self.forked[k] {
                self.next[k] = NONE;
            }
        }
        self.count_preds();
        for k in 0..n {
            let j = self.next[k];
            if j != NONE && self.preds[j as usize] > 1 {
                self.next[k] = NONE;
            }
        }
        self.count_preds();
        // Walk each chain from its head; a user on no chain (or on a cycle of instants that
        // all meet) is a job of its own.
        self.ends.clear();
        self.ends.extend(users.iter().map(|&(u, _)| (u, u)));
        self.job.clear();
        self.job.resize(n, NONE);
        self.place.clear();
        self.place.resize(n, 0);
        self.jobs = 0;
        for head in (0..n).filter(|&k| self.preds[k] == 0 && self.next[k] != NONE) {
            let mut last = head;
            while self.next[last] != NONE {
                last = self.next[last] as usize;
            }
            let ends = (users[head].0, users[last].0);
            let mut at = head;
            let mut place = 0;
            loop {
                self.ends[at] = ends;
                self.job[at] = self.jobs;
                self.place[at] = place;
                place += 1;
                if at == last {
                    break;
                }
                at = self.next[at] as usize;
            }
            self.jobs += 1;
        }
        for job in self.job.iter_mut().filter(|j| **j == NONE) {
            *job = self.jobs;
            self.jobs += 1;
        }
    }

    fn count_preds(&mut self) {
        self.preds.clear();
        self.preds.resize(self.next.len(), 0);
        for &j in &self.next {
            if j != NONE {
                self.preds[j as usize] += 1;
            }
        }
    }

    /// Stamps the links just built with `now` if they differ from those of the build before.
    fn note_links(&mut self, now: Tick) {
        if self.next != self.before {
            self.links_changed = now;
        }
    }

    /// The network's [`NetView::jobs_changed`] when the links last changed: while it and the
    /// instance's users stay the same, so do the jobs (which follow from the users and their
    /// links).
    pub fn links_changed(&self) -> Tick {
        self.links_changed
    }

    /// How many users the jobs were built for (local indices `0..users()`).
    pub fn users(&self) -> usize {
        self.ends.len()
    }

    /// The first and last user of the chain of the user at local index `k`.
    pub fn ends(&self, k: usize) -> (NodeId, NodeId) {
        self.ends[k]
    }

    /// The number of the job of the user at local index `k`: the users of one job share it,
    /// and the numbers run from 0 to [`Chains::jobs`] (excluded).
    pub fn job(&self, k: usize) -> u32 {
        self.job[k]
    }

    /// Where the user at local index `k` comes along its job's chain: 0 for the first.
    pub fn place(&self, k: usize) -> u32 {
        self.place[k]
    }

    /// How many jobs the users make.
    pub fn jobs(&self) -> u32 {
        self.jobs
    }

    /// Adds to `why` the levels on which the job of local user `k` rests: what made each of
    /// its users, each `meets` that links two of them, each unification that maps a linked
    /// node to one of them. (Its users as one continuous use of the resource: what the
    /// resource resolvers' completeness argument needs.)
    pub fn explain_job(
        &self,
        net: NetView<'_>,
        inst: &Instance,
        k: usize,
        members: &mut Vec<NodeId>,
        why: &mut Levels,
    ) {
        let (head, last) = self.ends[k];
        let Some(mut at) = inst.users.iter().position(|&(u, _)| u == head) else {
            return;
        };
        members.clear();
        loop {
            let u = inst.users[at].0;
            members.push(u);
            net.explain_node(u, why);
            if let Some(&c) = inst.user_causes.get(at) {
                net.add_cause(c, why);
            }
            if u == last || self.next[at] == NONE {
                break;
            }
            at = self.next[at] as usize;
        }
        if members.len() < 2 {
            return;
        }
        for &(a, b, cause) in net.meets() {
            let (ra, rb) = (net.root(a), net.root(b));
            if members.contains(&ra) && members.contains(&rb) {
                net.add_cause(cause, why);
                net.explain_root(a, why);
                net.explain_root(b, why);
            }
        }
    }

    /// The job precedence for "the job of local user `a` before the job of local user `b`":
    /// `(before, after)` for [`crate::plan::net::network::Network::precede`].
    pub fn order(&self, a: usize, b: usize) -> (NodeId, NodeId) {
        (self.ends[a].1, self.ends[b].0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::id::IdVec;
    use crate::plan::fixtures::{exp1, holdings};
    use crate::plan::net::network::InstanceId;
    use crate::plan::net::network::NodeKind;
    use crate::plan::{search, Planner};

    #[test]
    fn a_pick_its_holding_and_its_place_are_one_job_of_the_arm() {
        let program = exp1();
        let mut p = Planner::new(&program).unwrap();
        let report = search::run(&mut p);
        assert!(matches!(report.outcome, crate::plan::Outcome::Plan(_)));
        let arm = p
            .net
            .instances
            .iter()
            .find(|i| program.resources[i.resource.ix()].name == "arm")
            .unwrap();
        let mut chains = Chains::default();
        chains.build(p.net.view(), arm);
        let op = |n: NodeId| match &p.net.nodes[n].kind {
            NodeKind::Action { op, args } => {
                Some((program.operators[op.ix()].name.clone(), args[0]))
            }
            NodeKind::Fluent(_) => None,
        };
        let mut jobs = 0;
        for (k, &(u, _)) in arm.users.iter().enumerate() {
            // Users share a job number exactly when they share a job.
            for j in 0..arm.users.len() {
                assert_eq!(
                    chains.job(k) == chains.job(j),
                    chains.ends(k) == chains.ends(j)
                );
            }
            assert!(chains.job(k) < chains.jobs());
            if p.net.nodes[u].alias.is_some() {
                continue;
            }
            let (first, last) = chains.ends(k);
            // Every pick heads the job of its object, which the place of that object ends.
            if let Some((name, obj)) = op(u) {
                if name == "pick" {
                    jobs += 1;
                    assert_eq!(first, u);
                    assert_eq!(op(last), Some(("place".to_string(), obj)));
                }
            }
        }
        assert!(jobs >= 2, "exp1 moves the fork and the knife: {jobs} picks");
    }

    #[test]
    fn jobs_built_for_every_instance_at_once_are_those_built_one_by_one() {
        let program = exp1();
        let mut p = Planner::new(&program).unwrap();
        let report = search::run(&mut p);
        assert!(matches!(report.outcome, crate::plan::Outcome::Plan(_)));
        let (mut all, mut index) = (IdVec::new(), UserIndex::default());
        Chains::build_all(p.net.view(), &mut all, &mut index);
        assert_eq!(all.len(), p.net.instances.len());
        let mut linked = 0;
        for (i, inst) in p.net.instances.enumerate() {
            let mut one = Chains::default();
            one.build(p.net.view(), inst);
            assert_eq!(all[i].jobs(), one.jobs(), "instance {i}");
            for k in 0..inst.users.len() {
                assert_eq!(all[i].ends(k), one.ends(k), "instance {i}, user {k}");
                assert_eq!(all[i].job(k), one.job(k), "instance {i}, user {k}");
                linked += usize::from(one.ends(k).0 != one.ends(k).1);
            }
        }
        assert!(linked > 0, "some job has several users");
    }

    #[test]
    fn a_node_used_twice_is_linked_by_its_last_use_built_either_way() {
        // h0 meets h1 meets h2; h1 uses the arm twice (two uses of one instance).
        let text = holdings(3, [[(0, 50), (10, 90)]; 3]);
        let prog = crate::plan::fixtures::program(&[("p.spl", &text)]);
        let Ok(mut p) = Planner::new(&prog) else {
            panic!("the holdings fit");
        };
        let users: Vec<NodeId> = p.net.instances[InstanceId::new(0)]
            .users
            .iter()
            .map(|u| u.0)
            .collect();
        p.net.add_user(InstanceId::new(0), users[1], 1);
        for (a, b) in [(0, 1), (1, 2)] {
            p.net.note_meets(users[a], users[b]);
        }
        let (mut all, mut index) = (IdVec::new(), UserIndex::default());
        Chains::build_all(p.net.view(), &mut all, &mut index);
        let mut one = Chains::default();
        one.build(p.net.view(), &p.net.instances[InstanceId::new(0)]);
        let n = p.net.instances[InstanceId::new(0)].users.len();
        assert_eq!(n, 4);
        for k in 0..n {
            assert_eq!(all[InstanceId::new(0)].ends(k), one.ends(k), "user {k}");
            assert_eq!(all[InstanceId::new(0)].job(k), one.job(k), "user {k}");
        }
        assert_eq!(
            one.ends(0),
            (users[0], users[2]),
            "linked through h1's last use"
        );
    }
}
