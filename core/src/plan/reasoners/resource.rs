//! Resource feasibility by precedence constraint posting (Section III-A of the paper).
//!
//! A conflict is a minimal critical set: users of one resource instance that may all overlap
//! in time and together use more than its capacity. Its resolvers are precedences between the
//! jobs of two of its members (the whole chain of uses each belongs to, [`crate::plan::net::chains`]: the
//! last part of one before the first part of the other), tried in the order of the temporal
//! room they leave (Cesta, Oddi & Smith: most slack first). Detection reads the network's
//! distances only; it builds nothing. Usage is summed in `i128`, so no set of `i64` amounts can wrap past the capacity
//! (the language bounds both to 2^29, but a program may be built by other means).

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use crate::memo::Memo;
use crate::plan::net::chains::Chains;
use crate::plan::net::job_pairs::{JobPairs, PairScore};
use crate::plan::net::network::{Instance, InstanceId, Network, NodeId};
use crate::plan::net::reason::Levels;
use crate::plan::net::slacks::Slacks;
use crate::plan::search::conflict::Resolver;
use crate::temporal::moves::Tick;

/// Scratch space of conflict detection, reused from node to node.
#[derive(Debug, Default)]
pub struct Scratch {
    /// The set being grown.
    set: Vec<NodeId>,
    /// Its members' local indices.
    local: Vec<u32>,
    /// Forward adjacency of the open pairs (CSR: `start[a]..start[a + 1]` into `next`).
    start: Vec<u32>,
    next: Vec<u32>,
    /// Where each user's list is being filled.
    fill: Vec<u32>,
    /// The open pairs by pair of jobs, scored.
    jobs: JobPairs,
    /// Adjacency bit rows of the pairs added so far, and of the pairs that must overlap.
    adj: Vec<u64>,
    must: Vec<u64>,
    /// Forced triples, as local indices.
    triples: Vec<[u32; 3]>,
    /// Forced pairs, as local indices, with their room.
    forced: Vec<(u32, u32, i64)>,
    /// The groups of open pairs by increasing room, for the least-room triangle.
    by_room: BinaryHeap<Reverse<(i64, u32)>>,
    /// The jobs of the instance being surveyed, when the network's are not current.
    chains: Memo<(InstanceId, Tick), Chains>,
    /// The users of one job, for [`Chains::explain_job`].
    members: Vec<NodeId>,
    /// The room of each job precedence asked about in this survey.
    slacks: Slacks,
    /// The admissible precedences of one set with their room ([`resolvers`]).
    precedences: Vec<(i64, NodeId, NodeId)>,
}

impl Scratch {
    fn adjacent(&self, a: u32, b: u32) -> bool {
        let (lo, hi) = (self.start[a as usize], self.start[a as usize + 1]);
        self.next[lo as usize..hi as usize]
            .binary_search(&b)
            .is_ok()
    }
}

/// Calls `f(instance, users)` for every minimal critical set; stops early when `f` returns
/// `false`. Sets are grown from the open pairs the network keeps ([`Network::refresh`] must
/// have run): a set's members pairwise may overlap.
pub fn for_each_conflict(
    net: &Network,
    scratch: &mut Scratch,
    f: &mut dyn FnMut(InstanceId, &[NodeId]) -> bool,
) {
    for i in net.instances.keys() {
        let mut go_on = true;
        for_each_in(net, i, scratch, &mut |set, _| {
            go_on = f(i, set);
            go_on
        });
        if !go_on {
            return;
        }
    }
}

/// The critical sets of instance `i`, as [`for_each_conflict`].
fn for_each_in(
    net: &Network,
    i: InstanceId,
    scratch: &mut Scratch,
    f: &mut dyn FnMut(&[NodeId], &[u32]) -> bool,
) {
    let inst = &net.instances[i];
    let users = &inst.users;
    let cap = i128::from(inst.capacity);
    for &(u, amount) in users {
        if net.nodes[u].alias.is_none() && i128::from(amount) > cap {
            scratch.set.clear();
            scratch.set.push(u);
            if !f(&scratch.set, &[]) {
                return;
            }
        }
    }
    let pairs = net.pairs().of_instance(i);
    if pairs.is_empty() {
        return;
    }
    // Forward adjacency, sorted: sets come out in the order of the users' indices.
    let n = users.len();
    scratch.start.clear();
    scratch.start.resize(n + 1, 0);
    for &(a, _) in pairs {
        scratch.start[a as usize + 1] += 1;
    }
    for k in 0..n {
        scratch.start[k + 1] += scratch.start[k];
    }
    scratch.next.clear();
    scratch.next.resize(pairs.len(), 0);
    scratch.fill.clear();
    scratch.fill.extend_from_slice(&scratch.start[..n]);
    for &(a, b) in pairs {
        scratch.next[scratch.fill[a as usize] as usize] = b;
        scratch.fill[a as usize] += 1;
    }
    for k in 0..n {
        let (lo, hi) = (scratch.start[k] as usize, scratch.start[k + 1] as usize);
        scratch.next[lo..hi].sort_unstable();
    }
    for (k, &(u, amount)) in users.iter().enumerate() {
        if i128::from(amount) > cap || scratch.start[k] == scratch.start[k + 1] {
            continue;
        }
        scratch.set.clear();
        scratch.local.clear();
        scratch.set.push(u);
        scratch.local.push(k as u32);
        if !extend(users, cap, i128::from(amount), scratch, f) {
            return;
        }
    }
}

/// Grows the set in `scratch` (whose usage is `sum`) with later users adjacent to all of it;
/// reports each set whose usage first exceeds `cap`. Returns `false` when told to stop.
fn extend(
    users: &[(NodeId, i64)],
    cap: i128,
    sum: i128,
    scratch: &mut Scratch,
    f: &mut dyn FnMut(&[NodeId], &[u32]) -> bool,
) -> bool {
    let Some(&last) = scratch.local.last() else {
        return true;
    };
    let (lo, hi) = (
        scratch.start[last as usize] as usize,
        scratch.start[last as usize + 1] as usize,
    );
    for ix in lo..hi {
        let v = scratch.next[ix];
        let depth = scratch.local.len() - 1;
        if !(0..depth).all(|d| scratch.adjacent(scratch.local[d], v)) {
            continue;
        }
        let (node, amount) = users[v as usize];
        scratch.set.push(node);
        scratch.local.push(v);
        let sum = sum + i128::from(amount);
        let go_on = if sum > cap {
            f(&scratch.set, &scratch.local)
        } else {
            extend(users, cap, sum, scratch, f)
        };
        scratch.set.pop();
        scratch.local.pop();
        if !go_on {
            return false;
        }
    }
    true
}

/// What [`for_each_scored`] calls with each critical set: `(instance, users, count, slack)`;
/// returning `false` stops the survey.
pub type ScoredVisitor<'a> = dyn FnMut(InstanceId, &[NodeId], usize, i64) -> bool + 'a;

/// Calls `f(instance, users, count, slack)` with the critical sets that conflict selection can
/// choose from, each with its [`score`]: every set of an instance in general; for an instance
/// whose sets are all triples (equal amounts, room for two users but not three: a robot's
/// two arms), only those selection can pick — a set no precedence resolves, the sets exactly
/// one resolves, and the set whose best precedence leaves the least room — found from the
/// scores of the open pairs ([`JobPairs`]) without listing every triangle; likewise for an
/// instance whose sets are its open pairs (one arm). Stops when `f` returns `false`. The open
/// pairs are one per pair of jobs ([`crate::plan::net::pairs`]), so the sets are one per set of jobs:
/// the first in the users' order of those a listing of every pair of users would give.
///
/// Unless `best` is set, a caller that only needs the sets no precedence or one precedence
/// resolves gets no more of such an instance: the least-room survey (a heap of its pairs of
/// jobs) is skipped, a set no precedence resolves still found.
pub fn for_each_scored(
    net: &Network,
    scratch: &mut Scratch,
    best: bool,
    f: &mut ScoredVisitor<'_>,
) {
    let pairs = net.pairs().resource_pairs();
    scratch.slacks.begin(pairs);
    let mut own = std::mem::take(&mut scratch.chains);
    for (i, inst) in net.instances.enumerate() {
        // (Where the critical sets are pairs or triples, none without an open pair: such an
        // instance needs no jobs.)
        let no_pair = net.pairs().of_instance(i).is_empty();
        let go_on = if triple_sets(inst) {
            no_pair || triangles(net, i, jobs_of(net, i, &mut own), scratch, best, f)
        } else if pair_sets(inst) {
            no_pair || pair_survey(net, i, jobs_of(net, i, &mut own), scratch, best, f)
        } else {
            let chains = jobs_of(net, i, &mut own);
            let mut go_on = true;
            let mut slacks = std::mem::take(&mut scratch.slacks);
            for_each_in(net, i, scratch, &mut |set, local| {
                let (count, slack) = score(chains, local, &mut |b, a| slacks.get(net, b, a));
                go_on = f(i, set, count, slack);
                go_on
            });
            scratch.slacks = slacks;
            go_on
        };
        if !go_on {
            break;
        }
    }
    scratch.chains = own;
}

/// The jobs of instance `i`: the network's, from its last refresh, while they are current;
/// else built in `own`.
fn jobs_of<'a>(
    net: &'a Network,
    i: InstanceId,
    own: &'a mut Memo<(InstanceId, Tick), Chains>,
) -> &'a Chains {
    match net.pairs().jobs(net.view(), i) {
        Some(chains) => chains,
        None => Chains::build_for(own, net.view(), i),
    }
}

/// Whether every user of `inst` uses the same amount `q` and its critical sets are exactly
/// the triples (`2q ≤ capacity < 3q`).
fn triple_sets(inst: &crate::plan::net::network::Instance) -> bool {
    let Some(&(_, q)) = inst.users.first() else {
        return false;
    };
    let (q, cap) = (i128::from(q), i128::from(inst.capacity));
    q > 0 && 2 * q <= cap && cap < 3 * q && inst.users.iter().all(|u| i128::from(u.1) == q)
}

/// Whether the critical sets of `inst` are exactly its open pairs: no user over-uses it
/// alone, any two do (a one-armed robot's arm).
fn pair_sets(inst: &crate::plan::net::network::Instance) -> bool {
    let cap = i128::from(inst.capacity);
    let (mut least, mut next) = (i128::MAX, i128::MAX);
    for &(_, q) in &inst.users {
        let q = i128::from(q);
        if q > cap {
            return false;
        }
        if q < least {
            next = least;
            least = q;
        } else if q < next {
            next = q;
        }
    }
    next != i128::MAX && least + next > cap
}

/// The pair survey of [`for_each_scored`] for instance `i` (whose critical sets are its open
/// pairs): the first pair no order resolves, else the pairs one order resolves, and with
/// `best` the pair with the least room — each as a listing of the sets in the users' order
/// would give it first, without listing them. Returns `false` when told to stop.
fn pair_survey(
    net: &Network,
    i: InstanceId,
    chains: &Chains,
    scratch: &mut Scratch,
    best: bool,
    f: &mut ScoredVisitor<'_>,
) -> bool {
    // One pass: the first pair no order resolves, the pairs one resolves, the least room.
    let (mut dead, mut least) = (None::<(u32, u32)>, None::<PairScore>);
    let forced = &mut scratch.forced;
    forced.clear();
    let on = net.pairs().job_orders(net.view(), i, chains);
    scratch.jobs.survey(&on, |g| {
        match g.count {
            0 => dead = Some(dead.map_or(g.pair, |d| d.min(g.pair))),
            1 => forced.push((g.pair.0, g.pair.1, g.room)),
            _ => {}
        }
        if least.is_none_or(|l| (g.room, g.pair) < (l.room, l.pair)) {
            least = Some(g);
        }
    });
    let users = &net.instances[i].users;
    let set_of = |a: u32, b: u32, out: &mut Vec<NodeId>| {
        out.clear();
        out.extend([users[a as usize].0, users[b as usize].0]);
    };
    if let Some((a, b)) = dead {
        set_of(a, b, &mut scratch.set);
        return f(i, &scratch.set, 0, i64::MIN);
    }
    scratch.forced.sort_unstable();
    for &(a, b, slack) in &scratch.forced {
        set_of(a, b, &mut scratch.set);
        if !f(i, &scratch.set, 1, slack) {
            return false;
        }
    }
    if best {
        // (A least-room pair one order resolves was reported with them.)
        if let Some(g) = least.filter(|g| g.count != 1) {
            set_of(g.pair.0, g.pair.1, &mut scratch.set);
            return f(i, &scratch.set, g.count as usize, g.room);
        }
    }
    true
}

/// The triangle survey of [`for_each_scored`] for instance `i`. Returns `false` when told to
/// stop.
fn triangles(
    net: &Network,
    i: InstanceId,
    chains: &Chains,
    scratch: &mut Scratch,
    best: bool,
    f: &mut ScoredVisitor<'_>,
) -> bool {
    let inst = &net.instances[i];
    let users = &inst.users;
    let n = users.len();
    let words = n.div_ceil(64);
    // Each pair of jobs' admissible precedences and the most room one leaves, asked as far as
    // what follows needs them.
    let on = &net.pairs().job_orders(net.view(), i, chains);
    let jobs = &mut scratch.jobs;
    jobs.begin(on);
    let pairs = net.pairs().of_instance(i);
    let (adj, must) = (&mut scratch.adj, &mut scratch.must);
    adj.clear();
    adj.resize(n * words, 0);
    must.clear();
    must.resize(n * words, 0);
    let bit = |m: &mut Vec<u64>, a: u32, b: u32| {
        m[a as usize * words + b as usize / 64] |= 1 << (b % 64);
        m[b as usize * words + a as usize / 64] |= 1 << (a % 64);
    };
    let common = |m: &[u64], a: u32, b: u32| -> Option<u32> {
        let (ra, rb) = (
            &m[a as usize * words..][..words],
            &m[b as usize * words..][..words],
        );
        ra.iter()
            .zip(rb)
            .enumerate()
            .find(|(_, (x, y))| *x & *y != 0)
            .map(|(w, (x, y))| (w * 64) as u32 + (x & y).trailing_zeros())
    };
    // The least c > floor adjacent to both a and b.
    let common_above = |m: &[u64], a: u32, b: u32, floor: u32| -> Option<u32> {
        let (ra, rb) = (
            &m[a as usize * words..][..words],
            &m[b as usize * words..][..words],
        );
        let first = (floor as usize + 1) / 64;
        (first..words).find_map(|w| {
            let mut x = ra[w] & rb[w];
            if w == first {
                let shift = (floor + 1) % 64;
                x &= u64::MAX << shift;
            }
            (x != 0).then(|| (w * 64) as u32 + x.trailing_zeros())
        })
    };
    let set_of = |a: u32, b: u32, c: u32, out: &mut Vec<NodeId>| {
        let mut ix = [a, b, c];
        ix.sort_unstable();
        out.clear();
        out.extend(ix.iter().map(|&k| users[k as usize].0));
        ix
    };
    // Pairs that must overlap (no order possible): a triangle of them is a dead end.
    let mut musts = 0;
    for (k, &(a, b)) in pairs.iter().enumerate() {
        if jobs.must(on, k) {
            bit(must, a, b);
            musts += 1;
        }
    }
    // Forced: one order possible between a and b, and each c both must overlap. In the order
    // of the users, as a listing of every set would give them.
    scratch.triples.clear();
    // (Each comes once: its other two pairs must overlap, so only this one counts 1.) Only a
    // pair with a neighbour both must overlap needs its count, and there is none unless two
    // pairs must overlap.
    if musts >= 2 {
        for (k, &(a, b)) in pairs.iter().enumerate() {
            let mut next = common(must, a, b);
            // (A pair that must overlap counts 0.)
            if next.is_none() || jobs.score(on, k).count != 1 {
                continue;
            }
            while let Some(c) = next {
                let mut t = [a, b, c];
                t.sort_unstable();
                scratch.triples.push(t);
                next = common_above(must, a, b, c);
            }
        }
    }
    scratch.triples.sort_unstable();
    for t in &scratch.triples {
        let ix = set_of(t[0], t[1], t[2], &mut scratch.set);
        let (_, slack) = score(chains, &ix, &mut |b, a| scratch.slacks.get(net, b, a));
        if !f(i, &scratch.set, 1, slack) {
            return false;
        }
    }
    // The least-room triangle: add pairs by increasing room; the first to close a triangle
    // gives the least largest room `v` (dead when even that is "none"). Every triangle of the
    // pairs with room up to `v` has largest room `v`: of those, the first in the users' order.
    // The pairs are taken in increasing order from a heap: the first triangle usually closes
    // long before the last pair, and sorting them all cost more than the rest of the survey.
    let mut least = None;
    if !best {
        // Only a set no order resolves matters: a triangle of pairs that must overlap, the
        // first in the users' order as below.
        adj.copy_from_slice(must);
        least = Some(i64::MIN);
    }
    // By room alone: which pairs of equal room come first changes neither the room that
    // closes the first triangle nor the pairs taken up to it. A heap of the pairs (made in
    // one pass) gives them in that order for as long as they are needed. A pair goes in by
    // the least room it may have; taken out, its room is asked for and, if more, it goes
    // back in by it: the pairs come out by increasing room, and those the triangle closes
    // before are never asked about.
    let heap = &mut scratch.by_room;
    heap.clear();
    if best {
        heap.extend((0..pairs.len()).map(|k| Reverse((jobs.room_bound(k).0, k as u32))));
    }
    while let Some(Reverse((room, k))) = heap.pop() {
        if least.is_some_and(|v| room > v) {
            break;
        }
        if !jobs.room_bound(k as usize).1 {
            let exact = jobs.score(on, k as usize).room;
            if exact > room {
                heap.push(Reverse((exact, k)));
                continue;
            }
        }
        let (a, b) = pairs[k as usize];
        if least.is_none() && common(adj, a, b).is_some() {
            least = Some(room);
        }
        bit(adj, a, b);
    }
    let Some(v) = least else {
        return true;
    };
    for a in 0..n as u32 {
        let row = &adj[a as usize * words..][..words];
        for (w, &bits) in row.iter().enumerate() {
            let mut rest = bits;
            while rest != 0 {
                let b = (w * 64) as u32 + rest.trailing_zeros();
                rest &= rest - 1;
                if b <= a {
                    continue;
                }
                if let Some(c) = common_above(adj, a, b, b) {
                    let ix = set_of(a, b, c, &mut scratch.set);
                    let (count, slack) = if v == i64::MIN {
                        (0, i64::MIN)
                    } else {
                        score(chains, &ix, &mut |b, a| scratch.slacks.get(net, b, a))
                    };
                    return f(i, &scratch.set, count, slack);
                }
            }
        }
    }
    true
}

/// How many precedences could resolve the set (its users by local index), and the most room
/// one of them leaves, by `slack` ([`Network::precedence_slack`], or a memo of it). The
/// precedences order the users' jobs ([`Chains`]).
pub fn score(
    chains: &Chains,
    local: &[u32],
    slack: &mut dyn FnMut(NodeId, NodeId) -> i64,
) -> (usize, i64) {
    let mut count = 0;
    let mut best = i64::MIN;
    for_each_order(chains, local, |before, after| {
        let slack = slack(before, after);
        if slack >= 0 {
            count += 1;
            best = best.max(slack);
        }
    });
    (count, best)
}

/// Calls `f(before, after)` with the job precedence of every ordered pair of the set.
fn for_each_order(chains: &Chains, local: &[u32], mut f: impl FnMut(NodeId, NodeId)) {
    for &a in local {
        for &b in local {
            if a != b {
                let (before, after) = chains.order(a as usize, b as usize);
                f(before, after);
            }
        }
    }
}

/// The local indices (into `inst.users`) of `users`, into `out`.
fn local_indices(inst: &Instance, users: &[NodeId], out: &mut Vec<u32>) {
    out.clear();
    out.extend(
        users
            .iter()
            .filter_map(|&u| inst.users.iter().position(|&(v, _)| v == u))
            .map(|k| k as u32),
    );
}

/// Adds to `why` the levels on which it rests that the critical set `users` of `inst` has no
/// resolver but the admissible ones: its jobs (what made them one use each) and, for every
/// job precedence that cannot hold, why not. `false` when a reason is not found (the caller
/// must then assume every level).
pub fn explain(
    net: &Network,
    i: InstanceId,
    users: &[NodeId],
    scratch: &mut Scratch,
    why: &mut Levels,
) -> bool {
    let inst = &net.instances[i];
    let chains = Chains::build_for(&mut scratch.chains, net.view(), i);
    let local = &mut scratch.local;
    local_indices(inst, users, local);
    for &k in local.iter() {
        chains.explain_job(net.view(), inst, k as usize, &mut scratch.members, why);
    }
    let mut found = true;
    for_each_order(chains, local, |before, after| {
        if net.precedence_slack(before, after) < 0 {
            found &= net.explain_no_precedence(before, after, why);
        }
    });
    found
}

/// The resolvers of a critical set of instance `i`: every admissible precedence between
/// the jobs of its users, most slack first.
pub fn resolvers(
    net: &Network,
    i: InstanceId,
    users: &[NodeId],
    scratch: &mut Scratch,
    out: &mut Vec<Resolver>,
) {
    let chains = jobs_of(net, i, &mut scratch.chains);
    local_indices(&net.instances[i], users, &mut scratch.local);
    let scored = &mut scratch.precedences;
    scored.clear();
    for_each_order(chains, &scratch.local, |before, after| {
        let slack = net.precedence_slack(before, after);
        if slack >= 0 {
            scored.push((slack, before, after));
        }
    });
    scored.sort_by(|x, y| y.0.cmp(&x.0).then((x.1, x.2).cmp(&(y.1, y.2))));
    out.extend(
        scored
            .iter()
            .map(|&(_, before, after)| Resolver::Precede { before, after }),
    );
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::fixtures::{self, program};
    use crate::plan::net::network::InstanceId;
    use crate::plan::Planner;
    use crate::temporal::allen::Range;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        #[test]
        fn the_pair_and_triangle_surveys_find_what_listing_every_set_would(
            windows in proptest::collection::vec((0i64..60, 0i64..40, 5i64..40, 0i64..20), 3..9),
            arms in 1i64..=2,
            links in proptest::collection::vec(proptest::bool::weighted(0.4), 8),
        ) {
            // Holdings of a one- or two-arm resource, each starting in [lo, lo + slack] and
            // lasting [len, len + spread], some meeting the next (one job, as a pick, its
            // holding and its place are): the survey (one arm: the critical sets are the
            // open pairs; two arms: the triples; both score each pair of jobs once) against
            // every set listed and scored one by one.
            let text = fixtures::holdings(
                arms,
                windows.iter().map(|&(lo, slack, len, spread)| {
                    [(lo, lo + slack), (lo + len, lo + slack + len + spread)]
                }),
            );
            let prog = program(&[("p.spl", &text)]);
            let Ok(mut p) = Planner::new(&prog) else {
                return Ok(());
            };
            let users: Vec<NodeId> = p.net.instances[InstanceId::new(0)].users.iter().map(|u| u.0).collect();
            for (k, pair) in users.windows(2).enumerate() {
                if links[k] {
                    let (a, b) = (p.net.nodes[pair[0]].end, p.net.nodes[pair[1]].start);
                    if p.net.stn.constrain(a, b, Range::exact(0)).is_err() {
                        return Ok(());
                    }
                    p.net.note_meets(pair[0], pair[1]);
                }
            }
            p.net.refresh();
            let mut buf = Scratch::default();
            let mut listed: Vec<(Vec<NodeId>, usize, i64)> = Vec::new();
            let mut chains = Chains::default();
            chains.build(p.net.view(), &p.net.instances[InstanceId::new(0)]);
            for_each_conflict(&p.net, &mut buf, &mut |_, users| {
                let mut local = Vec::new();
                local_indices(&p.net.instances[InstanceId::new(0)], users, &mut local);
                let (count, slack) =
                    score(&chains, &local, &mut |b, a| p.net.precedence_slack(b, a));
                listed.push((users.to_vec(), count, slack));
                true
            });
            let mut surveyed: Vec<(Vec<NodeId>, usize, i64)> = Vec::new();
            for_each_scored(&p.net, &mut buf, true, &mut |_, users, count, slack| {
                surveyed.push((users.to_vec(), count, slack));
                true
            });
            // Every set the survey reports is a critical set, scored as listing scores it.
            for s in &surveyed {
                let found = listed.iter().find(|l| l.0 == s.0);
                prop_assert!(found.is_some(), "{:?} is not a critical set", s.0);
                if let Some(l) = found {
                    if s.1 != 0 || l.1 != 0 {
                        prop_assert_eq!((l.1, l.2), (s.1, s.2), "{:?}", s.0);
                    }
                }
            }
            // A set no order resolves is found whenever one exists.
            let dead = listed.iter().any(|l| l.1 == 0);
            prop_assert_eq!(dead, surveyed.iter().any(|s| s.1 == 0));
            if !dead {
                // Exactly the sets one order resolves, and the least room of all.
                // Each set of jobs one order resolves, by its first set in the users' order.
                let forced = |v: &[(Vec<NodeId>, usize, i64)]| {
                    let mut f: Vec<(Vec<u32>, Vec<u32>)> = v
                        .iter()
                        .filter(|x| x.1 == 1)
                        .map(|x| {
                            let mut local = Vec::new();
                            local_indices(&p.net.instances[InstanceId::new(0)], &x.0, &mut local);
                            let mut jobs: Vec<u32> =
                                local.iter().map(|&k| chains.job(k as usize)).collect();
                            jobs.sort_unstable();
                            (jobs, local)
                        })
                        .collect();
                    f.sort();
                    f.dedup_by(|x, y| x.0 == y.0);
                    f
                };
                let expected = forced(&listed);
                prop_assert_eq!(&expected, &forced(&surveyed));
                // Each set reported is the first of its jobs (a set of jobs may come twice:
                // forced, and as the least room).
                for s in surveyed.iter().filter(|x| x.1 == 1) {
                    let one = forced(std::slice::from_ref(s));
                    prop_assert!(expected.contains(&one[0]), "{:?} is not the first", s.0);
                }
                let least = |v: &[(Vec<NodeId>, usize, i64)]| v.iter().map(|x| x.2).min();
                prop_assert_eq!(least(&listed), least(&surveyed));
                // With nothing forced, the least-room set chosen is the first of the least
                // room in the users' order, as listing them would meet it.
                if forced(&listed).is_empty() {
                    let first = |v: &[(Vec<NodeId>, usize, i64)]| {
                        let m = least(v);
                        v.iter().find(|x| Some(x.2) == m).map(|x| x.0.clone())
                    };
                    prop_assert_eq!(first(&listed), first(&surveyed));
                }
            }
        }
    }

    /// Three holdings of one resource: each `(start lo, start hi)`, ending 50 to 60 after it.
    fn holdings(cap: i64, starts: [(i64, i64); 3]) -> String {
        fixtures::holdings(cap, starts.map(|(lo, hi)| [(lo, hi), (lo + 50, hi + 60)]))
    }

    /// The critical sets, as node numbers.
    fn conflicts(p: &mut Planner) -> Vec<Vec<u32>> {
        p.net.refresh();
        let mut out = Vec::new();
        let mut buf = Scratch::default();
        for_each_conflict(&p.net, &mut buf, &mut |_, users| {
            out.push(users.iter().map(|u| u.raw()).collect());
            true
        });
        out
    }

    #[test]
    fn with_one_arm_every_overlapping_pair_is_a_critical_set() {
        let prog = program(&[("p.spl", &holdings(1, [(0, 10), (0, 10), (150, 160)]))]);
        let mut p = Planner::new(&prog).unwrap();
        assert_eq!(
            conflicts(&mut p),
            vec![vec![0, 1]],
            "the third starts after the others end"
        );
    }

    #[test]
    fn with_two_arms_only_three_at_once_over_use() {
        let prog = program(&[("p.spl", &holdings(2, [(0, 10), (0, 10), (0, 10)]))]);
        let mut p = Planner::new(&prog).unwrap();
        assert_eq!(conflicts(&mut p), vec![vec![0, 1, 2]]);
    }

    #[test]
    fn huge_amounts_do_not_wrap_past_the_capacity() {
        // The fuzzer's find: capacity 2^63 - 2 and two overlapping users of 2^62 each. The
        // language refuses such numbers; a program built otherwise is still summed exactly.
        let mut prog = program(&[("p.spl", &holdings(1, [(0, 10), (0, 10), (150, 160)]))]);
        prog.resources[0].capacity = i64::MAX - 1;
        for f in &mut prog.fluents {
            f.uses[0].amount = 1 << 62;
        }
        let mut p = Planner::new(&prog).unwrap();
        assert_eq!(
            conflicts(&mut p),
            vec![vec![0, 1]],
            "2^62 + 2^62 > 2^63 - 2"
        );
        // And at i64::MAX each, three at once: the sum of two already exceeds any capacity.
        prog.resources[0].capacity = i64::MAX;
        for f in &mut prog.fluents {
            f.uses[0].amount = i64::MAX;
        }
        let mut p = Planner::new(&prog).unwrap();
        assert_eq!(conflicts(&mut p), vec![vec![0, 1]]);
    }

    #[test]
    fn precedences_are_offered_most_slack_first() {
        // h0 may start in [0, 40], h1 in [0, 0]: "h1 before h0" leaves more room.
        let text = "resource arm = 1\nconcept thing\nobject a : thing\nobject b : thing\n\
                    fluent h0: holding(a) [[0,40],[1,100]] uses arm 1\n\
                    fluent h1: holding(b) [[0,0],[1,30]] uses arm 1\n";
        let prog = program(&[("p.spl", text)]);
        let p = Planner::new(&prog).unwrap();
        let mut out = Vec::new();
        resolvers(
            &p.net,
            InstanceId::new(0),
            &[NodeId::new(0), NodeId::new(1)],
            &mut Scratch::default(),
            &mut out,
        );
        assert_eq!(
            out.first(),
            Some(&Resolver::Precede {
                before: NodeId::new(1),
                after: NodeId::new(0)
            })
        );
        let mut chains = Chains::default();
        chains.build(p.net.view(), &p.net.instances[InstanceId::new(0)]);
        let slack = &mut |b, a| p.net.precedence_slack(b, a);
        assert_eq!(score(&chains, &[0, 1], slack).0, out.len());
    }
}
