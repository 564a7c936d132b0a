//! The jobs of each resource instance as the pair sets see them: who stands for each job,
//! each job's part that counts, and when an instance is quiet (a refresh would find nothing).

use super::openings::MemberPoints;
use super::{PairSets, SetRef};
use crate::id::{Id, IdVec};
use crate::memo::Memo;
use crate::plan::net::chains::Chains;
use crate::plan::net::ids::{InstanceId, NodeId};
use crate::plan::net::pair_table::PairTable;
use crate::plan::net::view::{AskApart, NetView};
use crate::temporal::moves::{Apart, Tick};
use crate::temporal::sparse::SparseStn;
use crate::temporal::stn::TimePoint;

/// The jobs of the resource instances, kept with the network for its pair sets.
#[derive(Clone, Debug, Default)]
pub struct InstanceJobs {
    /// Per instance: its users' jobs, built for every instance at once
    /// ([`Chains::build_all`]) when what jobs are made of changed.
    pub(super) built: Memo<Tick, IdVec<InstanceId, Chains>>,
    pub(super) index: crate::plan::net::chains::UserIndex,
    pub(super) of: IdVec<InstanceId, JobsOf>,
    /// Within one refresh: whether each pair of jobs asked about may overlap, ...
    pub(super) asked: PairTable<Option<[Apart; 2]>>,
    /// ... and which jobs the entering users' jobs have their pair in the set with.
    pub(super) held: super::held::Held,
}

impl InstanceJobs {
    /// Per instance, its users' jobs as last built (current or not).
    pub(super) fn chains(&self) -> &IdVec<InstanceId, Chains> {
        self.built.value()
    }
}

/// What the evidence of a user's pairs was about at the last refresh: its job's first and
/// last user, the first and last of them that count, and whether it stood for the job (a user
/// that did not has no pairs, and only that is noted: `NO_USER` for the rest).
pub(super) type Seen = ((NodeId, NodeId), (NodeId, NodeId), bool);

/// No user (in [`JobsOf::first`] and [`JobsOf::span`]).
pub(super) const NO_USER: u32 = u32::MAX;

/// No node (in [`Seen`]).
pub(super) const NO_NODE: NodeId = NodeId::new(u32::MAX);

/// One instance's jobs.
#[derive(Clone, Debug, Default)]
pub(super) struct JobsOf {
    /// Per user: whether it stands for its job (its first user, by local index, that counts).
    pub(super) stands: Vec<bool>,
    /// Per user as of the last refresh (what the evidence of its pairs is about, [`Seen`]).
    pub(super) seen: Vec<Seen>,
    /// Per job: its first and last user that counts, along its chain (local indices;
    /// `NO_USER` if none counts): its span as a conflict sees it.
    pub(super) span: Vec<(u32, u32)>,
    /// Per job: the start of its span and the end (`None` if no user counts), the points
    /// whether two jobs may overlap is asked about.
    pub(super) points: Vec<Option<(TimePoint, TimePoint)>>,
    /// Per job: its first user that counts (reused buffer).
    pub(super) first: Vec<u32>,
    /// Users that stand for a job they did not stand for at the last refresh, or whose job
    /// has other ends (reused buffer).
    pub(super) entering: Vec<u32>,
    /// Left by a refresh that found the instance with no open pair: whether each user
    /// counted, for the instance's users and links as they were (its `users_changed` and
    /// [`Chains::links_changed`]). While that holds, every user counts as it did and no
    /// pair is back, the next refresh would find what this one found, and is skipped
    /// ([`PairSets::is_quiet`]).
    pub(super) quiet: Memo<(Tick, Tick), Vec<bool>>,
}

/// What the refresh of a quiet resource set must leave as it was (a debug build's check of
/// [`PairSets::is_quiet`]): how many changes the trail holds, and what the instance's jobs
/// were found to be (who stands for each, what was seen of them, their spans and points).
#[derive(PartialEq)]
pub(super) struct QuietState {
    trail: usize,
    jobs: Option<JobsFound>,
}

/// [`JobsOf`]'s `stands`, `seen`, `span` and `points`.
pub(super) type JobsFound = (
    Vec<bool>,
    Vec<Seen>,
    Vec<(u32, u32)>,
    Vec<Option<(TimePoint, TimePoint)>>,
);

impl PairSets {
    /// What shows that the jobs of local users `a` and `b` of instance `i` may overlap (each
    /// from its first user that counts to its last: a goal still open is no use yet), if they
    /// may.
    pub(super) fn jobs_overlap_shown(
        &self,
        net: NetView<'_>,
        i: InstanceId,
        a: u32,
        b: u32,
    ) -> Option<[Apart; 2]> {
        self.jobs_overlap_by(net, i, a, b, SparseStn::apart)
    }

    /// As [`PairSets::jobs_overlap_shown`], each side asked by `ask`.
    pub(super) fn jobs_overlap_by(
        &self,
        net: NetView<'_>,
        i: InstanceId,
        a: u32,
        b: u32,
        ask: AskApart,
    ) -> Option<[Apart; 2]> {
        let (of, chains) = (&self.jobs.of[i], &self.jobs.chains()[i]);
        let span = |k: u32| *of.points.get(chains.job(k as usize) as usize)?;
        net.spans_overlap_by(span(a)?, span(b)?, ask)
    }

    /// The first and last user that counts of the job of local user `k` of instance `i`, if
    /// one does (as of the last refresh).
    pub(super) fn counting_span(
        &self,
        net: NetView<'_>,
        i: InstanceId,
        k: usize,
    ) -> Option<(NodeId, NodeId)> {
        let of = &self.jobs.of[i];
        let (first, last) = *of.span.get(self.jobs.chains()[i].job(k) as usize)?;
        let users = &net.instances[i].users;
        (first != NO_USER).then(|| (users[first as usize].0, users[last as usize].0))
    }

    /// May the users `users` of instance `i` (all at once, pairwise) still conflict: are
    /// they users that count and may each pair of their jobs overlap, as a refresh asks? The
    /// jobs are those of the last refresh (nothing that changes jobs may come between). Asked
    /// after a constraint is posted, of what it may have settled: a path through it is looked
    /// for first ([`SparseStn::apart_after_newest`]).
    pub fn users_may_conflict(&self, net: NetView<'_>, i: InstanceId, users: &[NodeId]) -> bool {
        let inst = &net.instances[i];
        let Some(jobs) = self.jobs(net, i) else {
            return false;
        };
        let local = |u: NodeId| inst.users.iter().position(|&(v, _)| v == u);
        users.iter().enumerate().all(|(k, &u)| {
            users[k + 1..].iter().all(|&v| {
                let (Some(a), Some(b)) = (local(u), local(v)) else {
                    return false;
                };
                net.counts(u)
                    && net.counts(v)
                    && jobs.job(a) != jobs.job(b)
                    && self
                        .jobs_overlap_by(net, i, a as u32, b as u32, SparseStn::apart_after_newest)
                        .is_some()
            })
        })
    }

    /// Fills `member_moves` for set `r`: when each member's job last moved in a kept
    /// solution (at its ends, or those of its part that counts). A member that is an alias,
    /// that does not stand for its job, or whose job has other ends (or another part that
    /// counts) than at the last refresh counts as always moving: its pairs are asked again
    /// (or go).
    pub(super) fn note_member_moves(&mut self, net: NetView<'_>, r: SetRef) {
        let mut ticks = std::mem::take(&mut self.member_moves);
        ticks.clear();
        if let SetRef::Resource(i) = r {
            let moves = net.stn.moves();
            let of = &self.jobs.of[i];
            let chains = &self.jobs.chains()[i];
            let users = &net.instances[i].users;
            ticks.extend((0..users.len()).map(|k| {
                // (One that stands counts: it is no alias.)
                if !of.stands[k] {
                    return Tick::ALWAYS;
                }
                let (first, last) = chains.ends(k);
                let Some(span) = self.counting_span(net, i, k) else {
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
                    net.nodes[first].start,
                    net.nodes[last].end,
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
    pub(super) fn refresh_jobs(&mut self, net: NetView<'_>, i: InstanceId) {
        if self.jobs.of.len() <= i.index() {
            self.jobs.of.resize(i.index() + 1, JobsOf::default());
        }
        let mut of = std::mem::take(&mut self.jobs.of[i]);
        let chains = &self.jobs.chains()[i];
        let users = &net.instances[i].users;
        of.first.clear();
        of.first.resize(chains.jobs() as usize, NO_USER);
        for (k, &(u, _)) in users.iter().enumerate() {
            let first = &mut of.first[chains.job(k) as usize];
            if *first == NO_USER && net.counts(u) {
                *first = k as u32;
            }
        }
        of.stands.clear();
        of.stands
            .extend((0..users.len()).map(|k| of.first[chains.job(k) as usize] == k as u32));
        of.span.clear();
        of.span.resize(chains.jobs() as usize, (NO_USER, NO_USER));
        for (k, &(u, _)) in users.iter().enumerate() {
            if !net.counts(u) {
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
                let node = |k: u32| &net.nodes[users[k as usize].0];
                (node(first).start, node(last).end)
            })
        }));
        self.jobs.of[i] = of;
        // Who stands anew, or for a job with other ends than at the last refresh.
        let mut entering = std::mem::take(&mut self.jobs.of[i].entering);
        entering.clear();
        for k in 0..net.instances[i].users.len() {
            if !self.jobs.of[i].stands[k] {
                continue;
            }
            let now = self
                .counting_span(net, i, k)
                .map(|span| (self.jobs.chains()[i].ends(k), span, true));
            if now.is_none() || self.jobs.of[i].seen.get(k) != now.as_ref() {
                entering.push(k as u32);
            }
        }
        self.jobs.of[i].entering = entering;
    }

    /// Notes what the evidence of instance `i`'s pairs is now about (for a user that does not
    /// stand for its job, only that: it has no pairs, and standing it will be paired anew).
    pub(super) fn note_job_ends(&mut self, net: NetView<'_>, i: InstanceId) {
        let mut seen = std::mem::take(&mut self.jobs.of[i].seen);
        seen.clear();
        let chains = &self.jobs.chains()[i];
        let stands = &self.jobs.of[i].stands;
        seen.extend((0..net.instances[i].users.len()).map(|k| {
            if !stands[k] {
                return ((NO_NODE, NO_NODE), (NO_NODE, NO_NODE), false);
            }
            let span = self.counting_span(net, i, k).unwrap_or((NO_NODE, NO_NODE));
            (chains.ends(k), span, true)
        }));
        self.jobs.of[i].seen = seen;
    }

    /// Marks, for the users of instance `i` (after [`PairSets::note_member_moves`]), which
    /// answers kept about their pairs the edges posted since `since` may have changed
    /// ([`Openings`]): only users whose points are those of the last refresh keep any.
    pub(super) fn note_openings(&mut self, net: NetView<'_>, i: InstanceId, since: Tick) {
        let (of, chains) = (&self.jobs.of[i], &self.jobs.chains()[i]);
        let nodes = &net.nodes;
        let points = self.member_moves.iter().enumerate().map(|(k, &moved)| {
            if moved == Tick::ALWAYS {
                return None; // not a user whose points are those of the last refresh
            }
            let (span_start, span_end) = (*of.points.get(chains.job(k) as usize)?)?;
            let (first, last) = chains.ends(k);
            Some(MemberPoints {
                span_start,
                job_end: nodes[last].end,
                span_end,
                job_start: nodes[first].start,
            })
        });
        self.openings
            .find(net.stn, since, self.answers_hold, points);
    }

    /// The jobs of instance `i`'s users as the last refresh found them, if nothing that changes
    /// jobs came since.
    pub fn jobs(&self, net: NetView<'_>, i: InstanceId) -> Option<&Chains> {
        self.jobs.built.get(net.jobs_changed())?.get(i)
    }

    /// What a refresh of a quiet resource set must leave as it was (for a debug build's
    /// check).
    pub(super) fn quiet_state(&self, r: SetRef) -> QuietState {
        let of = match r {
            SetRef::Resource(i) => self.jobs.of.get(i),
            SetRef::Spatial(_) => None,
        };
        QuietState {
            trail: self.trail.len(),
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
    pub(super) fn is_quiet(&self, net: NetView<'_>, i: InstanceId) -> bool {
        let (Some(of), inst) = (self.jobs.of.get(i), &net.instances[i]) else {
            return false;
        };
        let Some(counted) = of.quiet.get(self.quiet_key(net, i)) else {
            return false;
        };
        self.resource.get(i).is_none_or(|s| s.pairs.is_empty())
            && counted.len() == inst.users.len()
            && inst
                .users
                .iter()
                .zip(counted)
                .all(|(&(u, _), &counted)| net.counts(u) == counted)
    }

    /// What instance `i`'s jobs follow from, as ticks: its users' and their links' last
    /// changes.
    pub(super) fn quiet_key(&self, net: NetView<'_>, i: InstanceId) -> (Tick, Tick) {
        (
            net.instances[i].users_changed,
            self.jobs.chains()[i].links_changed(),
        )
    }

    /// Leaves what [`PairSets::is_quiet`] needs if instance `i` has no open pair now.
    pub(super) fn note_quiet(&mut self, net: NetView<'_>, i: InstanceId) {
        let no_pair = self.resource.get(i).is_none_or(|s| s.pairs.is_empty());
        if !no_pair {
            self.jobs.of[i].quiet.forget();
            return;
        }
        let key = self.quiet_key(net, i);
        let users = &net.instances[i].users;
        self.jobs.of[i].quiet.set(key, |counted| {
            counted.clear();
            counted.extend(users.iter().map(|&(u, _)| net.counts(u)));
        });
    }
}
